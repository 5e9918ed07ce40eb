"""Where a simulated boat physically floats: the chart's water deeper than its draft, off land and hazards."""

from __future__ import annotations

from typing import Any


def grounding_area(charts: list[str], draft_m: float) -> tuple[Any, Any]:
    """Where the boat physically floats: water deeper than the draft, off land and off hazards."""
    from usvmission.charts.navigable import navigable_area
    from usvmission.charts.reader import read_chart
    from usvmission.geo import LocalFrame
    from usvmission.vessel import VesselProfile

    chart = read_chart(charts)
    w, s, e, n = chart.bbox()
    frame = LocalFrame((w + e) / 2, (s + n) / 2, "tmerc")
    area = navigable_area(chart, VesselProfile(draft_m=draft_m, under_keel_m=0.0, hazard_clearance_m=0.0), frame)
    return area.water, frame
