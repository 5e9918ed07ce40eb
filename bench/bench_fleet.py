"""
Fleet split (issue 33 part 3): one real survey shared among three boats, against the same survey on one boat.

The survey is laid by our planner on a real cell (Commencement Bay, Tacoma, US5WA22M) at a spacing that gives
about 200 lines; the matrix is the sailing distance between every two line ends and the boats' starts (straight
where that keeps the clearance, else the shortest way through the water). The split is OR-Tools' routing solver
(min-max) started from the route-first cut (:mod:`usvmission.tour.route_first`); the baseline, in the same process,
is one boat sailing every line in the planner's own order. Then the three boats' tracks in space and time: the
nearest approach of each pair, and the waits at the start that keep them 50 m apart.

Printed: lines, matrix time, split time (the solver's limit and what it took), makespan of three boats against one
(the ideal is 1/3), per-boat times, nearest approaches and waits; three runs, mean and worst.
"""

from __future__ import annotations

import time

import numpy as np
from common import cell, cpu_note

from usvmission.charts.reader import read_chart
from usvmission.grid.model import build_model, points_box
from usvmission.routing.deconflict import TimedTrack, deconflict, nearest_approach
from usvmission.routing.leg_matrix import leg_distances_m
from usvmission.routing.survey import SurveyParams, plan_survey
from usvmission.spec import DEFAULT_SLACK_S, DEFAULT_TRACK_ERROR_M
from usvmission.tour.jobs import Job, boat_time_s
from usvmission.tour.route_first import directions
from usvmission.tour.vrp import SplitParams, split_jobs
from usvmission.units import parse_hex_side
from usvmission.vessel import VesselProfile

VESSEL = VesselProfile(draft_m=1.0, under_keel_m=0.5, hazard_clearance_m=15.0)
RING = [(47.262, -122.437), (47.262, -122.415), (47.280, -122.415), (47.280, -122.437), (47.262, -122.437)]
SPACING_M = 12.0
SPEED_MPS = 2.0
SEPARATION_M = 50.0
TIME_LIMITS_S = (2.0, 10.0)


def main() -> None:
    print(f"== fleet split of a real survey: three boats against one, {cpu_note()} ==")
    chart = read_chart([cell("US5WA22M.000")])
    model = build_model(chart, VESSEL, parse_hex_side("50 m"), points_box(RING, 620.0))
    survey = plan_survey(model, "Commencement Bay", RING, SurveyParams(SPACING_M))
    lines = [ln for ln in survey.lines if len(ln) >= 2]
    ends = np.array([p for ln in lines for p in (ln[0], ln[-1])])
    starts_xy = np.array([lines[0][0], lines[len(lines) // 2][0], lines[-1][-1]])
    xy = np.vstack([starts_xy, ends])
    t0 = time.perf_counter()
    d = leg_distances_m(model, xy)
    matrix_s = time.perf_counter() - t0
    routed = int(np.sum(~np.isclose(d, np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1))))) // 2
    # lines in water the starts do not connect to at the clearance (a waterway closed off by its piers) are left out
    reach = np.isfinite(d[0])
    kept = [k for k in range(len(lines)) if reach[3 + 2 * k] and reach[4 + 2 * k]]
    print(f"{len(lines) - len(kept)} of {len(lines)} lines lie in water the boats' starts do not reach: left out")
    jobs = [Job(f"line {k + 1}", (3 + 2 * k, 4 + 2 * k), float(np.hypot(*np.diff(lines[k], axis=0).T).sum()))
            for k in kept]
    lines = [lines[k] for k in kept]
    laid = list(range(len(jobs)))
    one_s, _ = boat_time_s(d, 0, directions(d, 0, jobs, laid), jobs, SPEED_MPS)
    print(f"{len(jobs)} lines of {sum(j.length_m for j in jobs) / 1000:.1f} km at {SPACING_M:g} m spacing; matrix of "
          f"{len(xy)} points in {matrix_s:.1f} s ({routed} of {len(xy) * (len(xy) - 1) // 2} pairs routed round "
          f"something); one boat in the laid order: {one_s / 3600:.2f} h")
    lower = sum(j.length_m for j in jobs) / SPEED_MPS / 3
    for limit in TIME_LIMITS_S:
        ratios, times = [], []
        for run in range(3):
            split = split_jobs(d, [0, 1, 2], [SPEED_MPS] * 3, jobs, SplitParams(limit), order=laid)
            ratios.append(split.makespan_s / one_s)
            times.append(split.time_s)
        print(f"solver limit {limit:>4.0f} s: took {np.mean(times):.1f} s mean, {max(times):.1f} s worst; makespan "
              f"{split.makespan_s / 3600:.2f} h = {np.mean(ratios):.3f} x one boat mean, {max(ratios):.3f} worst "
              f"(ideal 0.333; the lines alone a boat: {lower / one_s:.3f}); boats "
              + ", ".join(f"{t / 3600:.2f} h" for t in split.duration_s))
    tracks = []
    for b, visits in enumerate(split.visits):
        pts = [xy[b]]
        for v in visits:
            ln = lines[v.job]
            pts.extend(ln if v.entry == 0 else ln[::-1])
        tracks.append(TimedTrack.sailed(f"boat {b + 1}", np.array(pts), SPEED_MPS))
    before = [nearest_approach(tracks[i], tracks[j]) for i in range(3) for j in range(i + 1, 3)]
    print("nearest approach as split: " + ", ".join(f"{p.a}-{p.b} {p.distance_m:.0f} m at {p.t_s / 60:.0f} min"
                                                   for p in before))
    for slack, off in ((0.0, 0.0), (DEFAULT_SLACK_S, DEFAULT_TRACK_ERROR_M)):
        t0 = time.perf_counter()
        parted = deconflict(tracks, SEPARATION_M + 2 * off, slack_s=slack)
        took = time.perf_counter() - t0
        print(f"slack {slack:g} s, track error {off:g} m: waits {[round(w) for w in parted.waits_s]} s (found in "
              f"{took:.2f} s): " + ", ".join(f"{p.a}-{p.b} {p.distance_m:.0f} m" for p in parted.pairs)
              + f"; makespan {max(t.end_s + w for t, w in zip(tracks, parted.waits_s)) / 3600:.2f} h (the tracks drawn "
              "straight from line to line, not round the piers); "
              f"{len(parted.conflicts)} pairs under {SEPARATION_M + 2 * off:g} m")


if __name__ == "__main__":
    main()
