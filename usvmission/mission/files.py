"""A mission from a plan result or a file, and the mission files written for it (``.plan``, ``.waypoints``, GeoJSON)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from usvmission.errors import UsvMissionError


def mission_params(spec: Any) -> Any:
    """MissionParams from a spec's [mission] table."""
    from usvmission.mission.items import MissionParams

    try:
        return MissionParams(**spec.mission)
    except (TypeError, ValueError) as exc:
        raise UsvMissionError(f"[mission] in {spec.source}: {exc}") from None


def build_mission(result: Any) -> Any:
    """The mission (and fences) of a plan result."""
    from usvmission.mission.export import mission_from_plan

    return mission_from_plan(result, mission_params(result.spec))


def build_missions(result: Any) -> Any:
    """The missions (more than one where the vehicle's item limit splits it) and fences of a plan result."""
    from usvmission.mission.export import missions_from_plan

    return missions_from_plan(result, mission_params(result.spec))


def mission_summary(mission: Any, fences: Any) -> dict[str, Any]:
    """What the exporter made: counts, task items and the vehicle parameters to set."""
    return {
        "items": len(mission.items), "waypoints": len(mission.waypoints()), "fence_items": len(mission.fence),
        "fence_polygons": (len(fences.inclusion) + len(fences.exclusion)) if fences else 0,
        "fence_polygons_dropped": fences.dropped if fences else 0,
        "fence_bytes": fences.storage_bytes if fences else 0,
        "fence_margin_m": fences.margin_m if fences else 0.0,
        "fence_left_out": [{"distance_m": round(o.distance_m, 1), "area_m2": round(o.area_m2, 1), "reason": o.reason,
                            "lat": round(o.lat_deg, 7), "lon": round(o.lon_deg, 7), "land_m2": round(o.land_m2, 1)}
                           for o in fences.left_out] if fences else [],
        "rally_items": len(mission.rally), "task_items": mission.task_items, "vehicle_params": mission.vehicle_params,
    }


def fence_report(result: Any, mission: Any, fences: Any) -> dict[str, Any]:
    """
    What a plan's fence lets the boat reach, from the chart's own features (``fence_allowed_unsafe_m2`` per S-57
    class, and each feature with its name, position, area inside and distance from the route); empty without a
    fence.
    """
    if not fences or not fences.inclusion:
        return {"fence_allowed_unsafe_m2": {}, "fence_unsafe_inside": []}
    import numpy as np

    from usvmission.mission.fence import fence_allowed_unsafe, fence_frame

    route = np.array([[mission.home_lon_deg, mission.home_lat_deg]] +
                     [[it.lon_deg, it.lat_deg] for it in mission.waypoints()], dtype=float)
    vessel = result.spec.vessel
    by_class, found = fence_allowed_unsafe(result.model.chart, fences, fence_frame(result.model, route), route,
                                           vessel.required_depth_m, vessel.hazard_clearance_m)
    return {"fence_allowed_unsafe_m2": {k: round(v, 1) for k, v in by_class.items()},
            "fence_unsafe_inside": [{"class": f.object_class, "name": f.name, "lat": round(f.lat_deg, 7),
                                     "lon": round(f.lon_deg, 7), "area_m2": round(f.area_m2, 1),
                                     "distance_m": round(f.distance_m, 1)} for f in found]}


def write_mission_files(mission: Any, stem: Path, formats: tuple[str, ...], track_latlon: Any = (),
                        xtd_m: float | None = None, fence_storage_bytes: int = 672) -> dict[str, Path]:
    """
    Write NAME.plan / .waypoints / .geojson / .gpx / .rtz as asked, and NAME.param beside a .plan or .waypoints.

    ``track_latlon`` (the planned path, when known) becomes the GPX ``<trk>``; ``xtd_m`` the RTZ legs'
    cross-track distances (default: the default vessel's hazard clearance).

    Raises
    ------
    InvalidItemError
        An item no vehicle should be sent (nothing is written then).
    MissionLimitError
        A fence that would not fit a vehicle with ``fence_storage_bytes`` of fence storage.
    """
    from usvmission.atomic import write_text
    from usvmission.mission.fencestore import FenceStorage
    from usvmission.mission.formats.geojson import mission_features
    from usvmission.mission.formats.param import write_params
    from usvmission.mission.formats.qgc_plan import write_plan
    from usvmission.mission.formats.wpl import write_waypoints
    from usvmission.mission.routepoints import route_points
    from usvmission.mission.validate import check_fence_storage, check_mission

    check_mission(mission)
    if "plan" in formats:
        check_fence_storage(mission, FenceStorage(fence_storage_bytes))
    out: dict[str, Path] = {}
    for fmt in formats:
        if fmt == "plan":
            out["plan"] = stem.with_suffix(".plan")
            write_plan(mission, out["plan"])
        elif fmt == "waypoints":
            out["waypoints"] = stem.with_suffix(".waypoints")
            write_waypoints(mission, out["waypoints"])
        elif fmt == "geojson":
            out["geojson"] = stem.with_suffix(".geojson")
            write_text(out["geojson"], json.dumps({"type": "FeatureCollection", "features": mission_features(mission)}, indent=1))
        elif fmt == "gpx":
            from usvmission.mission.formats.gpx import write_gpx

            out["gpx"] = stem.with_suffix(".gpx")
            write_gpx(route_points(mission), out["gpx"], stem.name, list(track_latlon))
        elif fmt == "rtz":
            from usvmission.mission.formats.rtz import write_rtz
            from usvmission.vessel import VesselProfile

            out["rtz"] = stem.with_suffix(".rtz")
            write_rtz(route_points(mission), out["rtz"], stem.name,
                      VesselProfile().hazard_clearance_m if xtd_m is None else xtd_m, mission.depart_s)
    if mission.vehicle_params and {"plan", "waypoints"} & set(formats):
        out["param"] = stem.with_suffix(".param")
        write_params(mission.vehicle_params, out["param"],
                     "ArduPilot Rover parameters this mission expects (usvmission); load with Mission Planner or MAVProxy")
    return out


def param_file_of(path: str | Path) -> Path:
    """Where the parameter file of a mission file lives: NAME.param beside NAME.plan or NAME.waypoints."""
    return Path(path).with_suffix(".param")


def read_mission_file(path: str) -> Any:
    """
    A mission from SPEC.toml (planned), NAME.plan or NAME.waypoints (with NAME.param beside it, if there is
    one), a chart plotter's route: NAME.gpx (its first route, else track) or NAME.rtz (RTZ 1.0-1.2), or our own
    NAME.geojson (from ``plan`` or ``route``).

    Raises
    ------
    PlanFormatError, InvalidItemError, SpecError, ...
    """
    from dataclasses import replace

    from usvmission.mission.formats.param import read_params
    from usvmission.mission.validate import check_mission

    suffix = Path(path).suffix.lower()
    if suffix in (".plan", ".waypoints", ".txt"):
        if suffix == ".plan":
            from usvmission.mission.formats.qgc_plan import read_plan

            mission = read_plan(path)
        else:
            from usvmission.mission.formats.wpl import read_waypoints

            mission = read_waypoints(path)
        check_mission(mission)
        params = param_file_of(path)
        if params.exists():
            mission = replace(mission, vehicle_params=read_params(params))
        return mission
    if suffix in (".gpx", ".rtz", ".geojson"):
        from usvmission.mission.routepoints import mission_from_points

        if suffix == ".geojson":
            from usvmission.mission.formats.geojson import read_geojson_route

            points = read_geojson_route(path)
        elif suffix == ".gpx":
            from usvmission.mission.formats.gpx import read_gpx

            points = read_gpx(path)
        else:
            from usvmission.mission.formats.rtz import read_rtz

            points = read_rtz(path)
        try:
            mission = mission_from_points(points)
        except ValueError as exc:
            raise UsvMissionError(f"{path}: {exc}") from None
        check_mission(mission)
        return mission
    if suffix == ".toml":
        from usvmission.planner import plan
        from usvmission.spec import load_spec

        return build_mission(plan(load_spec(path)))[0]
    raise UsvMissionError(f"{path}: expected a .toml spec, a .plan, .waypoints, .gpx, .rtz or our own .geojson file")


