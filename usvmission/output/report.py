"""The plan's report (JSON) and its GeoJSON and pictures."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from usvmission.atomic import write_text
from usvmission.mission.export import survey_spans
from usvmission.output.route_geojson import route_features
from usvmission.planner import PlanResult, hazards_near
from usvmission.routing.passage import passage


def plan_report(result: PlanResult) -> dict[str, Any]:
    """JSON-ready summary: order, distance, legs, matrix, solver, timings."""
    net = result.network
    names = net.names
    # a survey's turns are laid as the boat sails them and judged so (routing.survey): not the paper's arcs
    laid = {k for first, last in survey_spans(result.route.lines) for k in range(first, last + 1)}
    legs = []
    for leg in result.route.legs:
        legs.append({"from": leg.start_name, "to": leg.goal_name, **leg.metrics.as_dict(), "corridor": leg.corridor,
                     "berth_m": round(leg.berth_m, 1),
                     "waypoints": [[round(a, 8), round(b, 8)] for a, b in leg.waypoints_latlon]})
    return {
        "name": result.spec.name,
        "order": result.order_names,
        "distance_nmi": round(result.route.distance_nmi, 4),
        "tour_length": result.tour.length,
        "solver": result.tour.solver,
        "aco_length": result.aco.length if result.aco else None,
        "cost": result.spec.cost,
        "strategy": net.strategy,
        "cells": result.model.grid.size,
        "waypoint_count": len(result.route.lonlat),
        "potential_hazards": hazards_near(result),
        "turns": [t.as_dict() for t in result.route.turns],
        "passage": passage(result.model, result.route.xy, tuple(t for t in result.route.turns
                                                                if t.waypoint_index not in laid)).as_dict(),
        "check": result.check.as_dict() if result.check is not None else None,
        "legs": legs,
        "matrix": {"names": names, "distance_nmi": _matrix(net.distance_nmi), "sailing_cost": _matrix(net.sailing_cost)},
        "timings_s": {**result.timings_s, **{f"network.{k}": v for k, v in net.timings_s.items()}},
        "survey": [sv.as_dict() for sv in result.surveys],
        "tide": result.tide if result.tide is not None else {
            "station": None, "note": "depths as charted, at the chart's sounding datum: no tide source"},
        "duration_s": round(mission_duration_s(result), 1),
        "current": _current(result),
        "eta": _eta(result),
    }


def _current(result: PlanResult) -> dict[str, Any]:
    """The current the times are over the ground in, and the mission's time in still water beside it."""
    current = result.spec.current
    if current is None:
        return {"name": None, "note": "times through still water: no current given"}
    still = replace(result, spec=replace(result.spec, current=None))
    return {"name": current.name, "duration_s": round(result.duration_s, 1),
            "still_water_duration_s": round(still.duration_s, 1)}


def _eta(result: PlanResult) -> list[dict[str, Any]]:
    """When the boat reaches each waypoint: seconds after departure (and the time, with a departure)."""
    from usvmission.units import iso_utc

    depart = result.spec.depart_s
    times = result.leg_times_s()
    t0 = times[0][0] if times else 0.0
    out = []
    for k, ((lat, lon), (_, end)) in enumerate(zip(result.route.waypoints_latlon[1:], times), 1):
        entry: dict[str, Any] = {"waypoint": k, "lat": round(lat, 7), "lon": round(lon, 7), "after_s": round(end - t0, 1)}
        if depart is not None:
            entry["at"] = iso_utc(end)
        out.append(entry)
    return out


def mission_duration_s(result: PlanResult) -> float:
    """The whole mission's time at the cruise speed (:attr:`~usvmission.planner.PlanResult.duration_s`)."""
    return result.duration_s


def _matrix(m: np.ndarray) -> list[list[float | None]]:
    return [[None if not np.isfinite(v) else round(float(v), 4) for v in row] for row in m]


def plan_features(result: PlanResult) -> list[dict[str, Any]]:
    """GeoJSON features: the joined route, the legs' waypoints and turns, the points in visiting order."""
    feats: list[dict[str, Any]] = [{
        "type": "Feature", "properties": {"kind": "mission_route", "distance_nmi": result.route.distance_nmi},
        "geometry": {"type": "LineString", "coordinates": np.round(result.route.lonlat, 8).tolist()},
    }]
    for k, leg in enumerate(result.route.legs):
        feats.extend(f for f in route_features(result.model, leg, k) if f["properties"]["kind"] != "raw_path")
    for visit, idx in enumerate(result.tour.order):
        p = result.network.points[idx]
        feats.append({"type": "Feature",
                      "properties": {"kind": "point", "name": p.name, "visit": visit, "dwell_s": p.dwell_s},
                      "geometry": {"type": "Point", "coordinates": [p.lon_deg, p.lat_deg]}})
    return feats


def write_plan_outputs(result: PlanResult, out_dir: str | Path, extra_features: list[dict[str, Any]] | None = None) -> dict[str, Path]:
    """
    Write NAME.json, NAME.geojson, NAME.png (Fig. 14), NAME_aco.png (Fig. 15) and each survey's picture
    (NAME_survey.png, or NAME_survey1.png ... for several) into ``out_dir``.
    """
    from usvmission.output.plot import (
        convergence_picture,
        route_picture,
        survey_picture,
    )

    out = Path(out_dir)
    name = result.spec.name
    files = {k: out / f"{name}{suffix}" for k, suffix in
             (("report", ".json"), ("geojson", ".geojson"), ("png", ".png"), ("aco_png", "_aco.png"))}
    write_text(files["report"], json.dumps(plan_report(result), indent=1))
    feats = plan_features(result) + list(extra_features or [])
    write_text(files["geojson"], json.dumps({"type": "FeatureCollection", "features": feats}, indent=1))
    model = result.model
    labels = []
    for visit, idx in enumerate(result.tour.order):
        p = result.network.points[idx]
        x, y = model.frame.to_xy(p.lon_deg, p.lat_deg)
        last = visit == len(result.tour.order) - 1
        text = "start" if visit == 0 else ("goal" if last and result.spec.goal is not None else f"visit {visit}: {p.name}")
        labels.append((text, float(x), float(y)))
    fences = []
    items = [f["geometry"]["coordinates"] for f in extra_features or [] if f["properties"].get("kind") == "mission_item"]
    items_xy = None
    if items:
        ll = np.asarray(items, dtype=float)
        items_xy = np.column_stack(model.frame.to_xy(ll[:, 0], ll[:, 1]))
    for f in extra_features or []:
        if f["properties"].get("kind") == "fence":
            ring = np.asarray(f["geometry"]["coordinates"][0], dtype=float)
            fx, fy = model.frame.to_xy(ring[:, 0], ring[:, 1])
            fences.append((np.column_stack([fx, fy]), bool(f["properties"]["inclusion"])))
    route_picture(model, files["png"], [result.route.xy], [leg.raw_xy for leg in result.route.legs], labels,
                  f"{name}: {' > '.join(result.order_names)}  ({result.route.distance_nmi:.2f} nmi, {result.tour.solver})",
                  fences, items_xy)
    if result.aco and result.aco.history:
        flown = result.tour.solver != "aco"  # then the colony ran beside it, for comparison (the paper's Fig. 15)
        title = (f"the paper's improved ACO (eq. 20-25), best {result.aco.length:.2f}: for comparison only, the tour "
                 f"flown is the {result.tour.solver} solver's ({result.tour.length:.2f})" if flown else
                 f"improved ACO (paper eq. 20-25), best {result.aco.length:.2f}: the tour flown")
        convergence_picture(files["aco_png"], result.aco.history, title, result.aco.rho,
                            unit="nmi" if result.spec.cost == "distance" else "sailing cost, eq. 16",
                            iteration_best=result.aco.iteration_best, iteration_mean=result.aco.iteration_mean,
                            flown=(result.tour.solver, result.tour.length) if flown else None)
    else:
        files.pop("aco_png")
    for k, (sv, spec_sv) in enumerate(zip(result.surveys, result.spec.surveys)):  # each survey's own picture
        from usvmission.routing.survey import area_polygon

        tag = "survey" if len(result.surveys) == 1 else f"survey{k + 1}"
        files[f"{tag}_png"] = out / f"{name}_{tag}.png"
        survey_picture(model, files[f"{tag}_png"], area_polygon(model, sv.name, spec_sv.area_latlon),
                       (*sv.lines, *sv.cross_lines), result.route.xy, sv.uncovered_parts,
                       f"{sv.name}: {len(sv.lines)} lines, {sv.coverage:.1%} of the navigable water covered")
    return files
