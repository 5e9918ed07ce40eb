"""The vessel profile: what water the boat can use and how it turns."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class VesselProfile:
    """
    Dimensions and margins of the boat.

    Parameters
    ----------
    draft_m
        Draft; a depth area is unnavigable where DRVAL1 < draft_m + under_keel_m.
    under_keel_m
        Under-keel clearance kept above the charted depth.
    hazard_clearance_m
        Distance kept from every unsafe boundary: land, the safety contour, structures,
        dangers, shoal soundings, closed areas and overhead obstructions too low to pass.
    arrived_radius_m
        Distance at which a waypoint counts as reached (the paper's arrived radius).
    min_turn_radius_m
        Smallest turning radius the boat can hold.
    cruise_speed_mps
        Speed through the water on the legs.
    air_draft_m
        Height of the boat above the waterline; bridges, overhead cables and pipes are
        passed only where their charted clearance is at least this plus ``air_draft_margin_m``.
    air_draft_margin_m
        Margin kept under overhead clearances.
    buoy_clearance_m
        Distance kept from floating marks (buoys); None (the default) keeps the hazard clearance from them too: a
        moored buoy swings round its sinker by its chain's scope, and the boat's own track has an error. Give
        less only where a buoyed channel needs it (:attr:`buoy_keep_m` is what is kept).
    zoc
        Add each zone of confidence's depth uncertainty (``M_QUAL`` ``CATZOC``) to the
        under-keel allowance.
    berth_clearance_m
        A smaller clearance the first and last legs may keep near their point, to leave and reach a berth
        alongside a pier or inside the clearance band; None keeps the full clearance everywhere.
    berth_distance_m
        How far from its point a leg may keep only the berth clearance.
    """

    draft_m: float = 1.2
    under_keel_m: float = 0.5
    hazard_clearance_m: float = 30.0
    arrived_radius_m: float = 10.0
    min_turn_radius_m: float = 20.0
    cruise_speed_mps: float = 2.5
    air_draft_m: float = 2.0
    air_draft_margin_m: float = 1.0
    buoy_clearance_m: float | None = None
    zoc: bool = False
    berth_clearance_m: float | None = None
    berth_distance_m: float = 150.0
    #: The height of the water above the chart's sounding datum where and when the boat sails (a predicted
    #: tide, negative below the datum: it makes the water shallower), and how far it stands above the chart's
    #: clearance datum (where positive, every overhead clearance is that much less). Set from a tide source
    #: (:mod:`usvmission.tide`), never by hand: 0 is the chart as charted.
    tide_m: float = 0.0
    tide_above_clearance_datum_m: float = 0.0

    @property
    def buoy_keep_m(self) -> float:
        """The distance kept from floating marks: ``buoy_clearance_m``, else the hazard clearance."""
        return self.hazard_clearance_m if self.buoy_clearance_m is None else self.buoy_clearance_m

    def __post_init__(self) -> None:
        for name in ("draft_m", "under_keel_m", "hazard_clearance_m", "arrived_radius_m", "min_turn_radius_m",
                     "air_draft_m", "air_draft_margin_m", "buoy_clearance_m"):
            value = getattr(self, name)
            if value is None and name == "buoy_clearance_m":
                continue
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite length >= 0, got {value}")
        if self.berth_clearance_m is not None and not (
                math.isfinite(self.berth_clearance_m) and 0 < self.berth_clearance_m <= self.hazard_clearance_m):
            raise ValueError(f"berth_clearance_m must be > 0 and at most hazard_clearance_m ({self.hazard_clearance_m:g}),"
                             f" got {self.berth_clearance_m}")
        if not (math.isfinite(self.berth_distance_m) and self.berth_distance_m > 0):
            raise ValueError(f"berth_distance_m must be > 0, got {self.berth_distance_m}")
        if not (math.isfinite(self.tide_m) and math.isfinite(self.tide_above_clearance_datum_m)):
            raise ValueError(f"tide_m must be finite, got {self.tide_m}")
        if not (math.isfinite(self.cruise_speed_mps) and self.cruise_speed_mps > 0):
            raise ValueError(f"cruise_speed_mps must be > 0, got {self.cruise_speed_mps}")

    @property
    def required_depth_m(self) -> float:
        """Least charted depth the boat may enter: draft and under-keel clearance, less the tide above the datum."""
        return self.draft_m + self.under_keel_m - self.tide_m

    @property
    def required_clearance_m(self) -> float:
        """Least charted overhead clearance the boat may pass under: air draft, margin and any water above its datum."""
        return self.air_draft_m + self.air_draft_margin_m + max(0.0, self.tide_above_clearance_datum_m)
