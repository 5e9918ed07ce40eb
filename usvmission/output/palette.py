"""
One colour scheme for every picture: each colour means one thing wherever it appears.

The water's colours follow a chart plotter's (IHO S-52's four depth shades): the shallower the darker blue,
drying areas green-grey, deep water near white; land buff. A thing drawn in a picture takes its colour and its
legend text from here, so a route, check, survey and grid picture never disagree about what a colour means.
"""

from __future__ import annotations

RGBA = tuple[float, float, float, float]

#: Depth areas by charted depth (DRVAL1) against the vessel's safety depth (draft + under-keel clearance).
DRYING: RGBA = (0.58, 0.70, 0.52, 1.0)
SHALLOW: RGBA = (0.38, 0.58, 0.86, 1.0)
MEDIUM: RGBA = (0.66, 0.80, 0.95, 1.0)
DEEP: RGBA = (0.93, 0.96, 1.0, 1.0)
LAND: RGBA = (0.85, 0.75, 0.55, 1.0)
LAND_EDGE: RGBA = (0.40, 0.30, 0.20, 1.0)
NO_CHART: RGBA = (0.80, 0.80, 0.80, 1.0)
NO_DEPTH: RGBA = (0.90, 0.88, 0.80, 1.0)
OBSTACLE: RGBA = (0.80, 0.10, 0.10, 0.60)
OBSTACLE_EDGE: RGBA = (0.80, 0.10, 0.10, 1.0)
#: The limit of the water the vessel may use (every danger the hazard clearance away): what routes are judged by.
CLEARANCE_LIMIT: RGBA = (0.85, 0.0, 0.55, 1.0)
SOUNDING: RGBA = (0.25, 0.30, 0.40, 1.0)

ROUTE: RGBA = (0.85, 0.10, 0.10, 1.0)
ROUTE_POINTS: RGBA = (0.50, 0.0, 0.0, 1.0)
SAILED: RGBA = (0.15, 0.15, 0.15, 1.0)
RAW_PATH: RGBA = (0.10, 0.50, 0.10, 1.0)
FENCE_IN: RGBA = (0.10, 0.60, 0.10, 1.0)
FENCE_OUT: RGBA = (0.90, 0.45, 0.0, 1.0)
ITEMS: RGBA = (0.10, 0.10, 0.60, 1.0)
ALARM: RGBA = (1.0, 0.55, 0.0, 1.0)
LANE: RGBA = (0.50, 0.10, 0.60, 1.0)
SURVEY_AREA: RGBA = (0.45, 0.0, 0.55, 1.0)
SURVEY_LINE: RGBA = (0.05, 0.25, 0.75, 1.0)
TRANSIT: RGBA = (0.45, 0.45, 0.45, 1.0)
#: A fleet's boats, one colour each (in turn; none of them a route's red or a survey line's blue).
BOATS: tuple[RGBA, ...] = ((0.90, 0.45, 0.0, 1.0), (0.10, 0.60, 0.10, 1.0), (0.55, 0.15, 0.65, 1.0),
                           (0.0, 0.60, 0.70, 1.0), (0.65, 0.45, 0.20, 1.0), (0.85, 0.20, 0.55, 1.0))
NEAREST: RGBA = (0.05, 0.05, 0.05, 1.0)

#: Hex cells (grid pictures only): navigable light blue, darker by eq. (2) weight; unnavigable by why.
CELL_NAVIGABLE: RGBA = (0.82, 0.90, 1.0, 1.0)
CELL_CLEARANCE: RGBA = (0.60, 0.60, 0.64, 1.0)
OUTSIDE_BOX: RGBA = (1.0, 1.0, 1.0, 0.0)


def depth_legend(safety_m: float, deep_m: float) -> dict[str, str]:
    """
    The legend text of each depth shade for a vessel whose safety depth is ``safety_m``: a depth area is shaded
    by its least depth (S-57 DRVAL1), as a chart plotter shades it.
    """
    return {
        "drying": "drying (least depth below 0 m)",
        "shallow": f"least depth under {safety_m:g} m: shallower than the vessel's safety depth (draft + under-keel)",
        "medium": f"least depth {safety_m:g}-{deep_m:g} m",
        "deep": f"least depth {deep_m:g} m or more",
    }
