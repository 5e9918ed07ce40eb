"""The path as sailed through waypoints: reaches each, turns no tighter than the turn radius, swings out of U-turns."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from usvmission.routing.sailed import SailParams, sailed_path
from usvmission.sim.boat import BoatParams, BoatState, line_target, step, wrap


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-400, 400), st.floats(-400, 400)), min_size=2, max_size=6),
       st.floats(2, 30), st.floats(1, 15))
def test_every_waypoint_is_reached_in_order_and_no_turn_is_tighter_than_the_radius(pts, radius_m, arrived_m) -> None:  # type: ignore[no-untyped-def]
    xy = np.asarray(pts, dtype=float)
    keep = np.r_[True, np.hypot(*np.diff(xy, axis=0).T) > 3 * radius_m]  # legs long enough to settle on
    xy = xy[keep]
    if len(xy) < 2:
        return
    p = SailParams(2.0, radius_m, arrived_m)
    track, legs = sailed_path(xy, p)
    assert (np.diff(legs) >= 0).all() and legs[0] == 1 and legs[-1] == len(xy) - 1
    for k in range(1, len(xy)):  # the boat comes within the arrived radius of each waypoint (or passes it)
        d = np.hypot(*(track[legs <= k] - xy[k]).T).min()
        assert d <= arrived_m + 2 * radius_m + 1.0, (k, d)
    steps = np.diff(track, axis=0)
    moved = np.hypot(*steps.T)
    heading = np.arctan2(steps[:, 1], steps[:, 0])
    turn = np.abs((np.diff(heading) + math.pi) % (2 * math.pi) - math.pi)
    small = (moved[1:] > 0.05) & (moved[:-1] > 0.05) & (moved[1:] < 5) & (moved[:-1] < 5)
    curvature = turn[small] / (0.5 * (moved[1:] + moved[:-1])[small])
    if curvature.size:  # no tighter than the radius (turn rate bounded by speed / radius), step error allowed
        assert curvature.max() <= 1.0 / radius_m * 1.2 + 1e-9


def test_a_u_turn_between_close_lines_swings_out_past_the_next_line() -> None:
    """Lines 30 m apart, a 20 m turn radius: the turn must go beyond the line end and beyond the next line."""
    xy = np.array([(0.0, 0.0), (0.0, 300.0), (30.0, 300.0), (30.0, 0.0)])
    track, _ = sailed_path(xy, SailParams(2.0, 20.0, 10.0))
    assert track[:, 1].max() > 300.0 + 5.0  # overshoots the line end
    assert track[:, 0].max() > 30.0 + 5.0  # and the next line
    tight, _ = sailed_path(xy, SailParams(2.0, 2.0, 2.0))
    assert shapely.distance(shapely.linestrings(xy), shapely.points(tight)).max() < 6.0  # a nimble boat keeps to it


def test_long_straight_legs_cost_no_more_steps_than_their_turns() -> None:
    xy = np.array([(0.0, 0.0), (0.0, 50_000.0), (50_000.0, 50_000.0)])
    track, _ = sailed_path(xy, SailParams(2.5, 20.0, 10.0))
    assert len(track) < 2_000
    assert abs(track[-1, 0] - 50_000.0) <= 10.0 + 1e-6


@pytest.mark.parametrize("field", ["speed_mps", "arrived_radius_m", "step_s"])
def test_bad_parameters_are_refused(field: str) -> None:
    with pytest.raises(ValueError, match=field):
        SailParams(**{field: 0.0})
    with pytest.raises(ValueError, match="turn_radius_m"):
        SailParams(turn_radius_m=-1.0)


def test_a_boat_that_turns_on_the_spot_keeps_to_the_polyline() -> None:
    """A turn radius of 0 (allowed for a vessel) sails the corners from the waypoint without swinging out."""
    xy = np.array([(0.0, 0.0), (0.0, 100.0), (10.0, 100.0), (10.0, 0.0)])
    track, _ = sailed_path(xy, SailParams(2.0, 0.0, 0.5))
    assert shapely.distance(shapely.linestrings(xy), shapely.points(track)).max() < 1.5


def _reference(xy: np.ndarray, p: SailParams) -> tuple[np.ndarray, np.ndarray]:
    """The sailed track flown step by step with the simulated boat's own ``step`` and ``line_target``: what the
    compiled kernel must reproduce (it was this loop before it was compiled)."""
    boat = BoatParams(min_turn_radius_m=p.turn_radius_m, min_turn_rate_dps=0.0, max_speed_mps=p.speed_mps)
    state = BoatState(xy[0, 0], xy[0, 1], math.atan2(xy[1, 1] - xy[0, 1], xy[1, 0] - xy[0, 0]), p.speed_mps)
    out, legs, leg = [(state.x_m, state.y_m)], [1], 1
    lookahead = max(2.0 * p.speed_mps, p.arrived_radius_m, 5.0)
    while True:
        (ax, ay), (bx, by) = xy[leg - 1], xy[leg]
        px, py = state.x_m, state.y_m
        if math.hypot(bx - px, by - py) <= p.arrived_radius_m or (px - bx) * (bx - ax) + (py - by) * (by - ay) >= 0 \
                or (bx, by) == (ax, ay):
            if leg == len(xy) - 1:
                break
            leg += 1
            continue
        length = math.hypot(bx - ax, by - ay)
        cross = ((px - ax) * (by - ay) - (py - ay) * (bx - ax)) / length
        if abs(state.speed_mps - p.speed_mps) <= 1e-6 and abs(cross) <= 0.05 and \
                abs(wrap(math.atan2(by - ay, bx - ax) - state.heading_rad)) <= math.radians(0.3):
            ahead = math.hypot(bx - px, by - py) - (p.arrived_radius_m + 2 * lookahead + 3 * p.turn_radius_m)
            if ahead > 1.0:
                state = BoatState(px + (bx - ax) / length * ahead, py + (by - ay) / length * ahead,
                                  state.heading_rad, state.speed_mps)
                out.append((state.x_m, state.y_m))
                legs.append(leg)
                continue
        tx, ty = line_target(px, py, ax, ay, bx, by, lookahead)
        want = math.atan2(ty - py, tx - px)
        err = abs(wrap(want - state.heading_rad))
        state = step(state, p.step_s, want, p.speed_mps * max(0.25, math.cos(min(err, math.pi / 2))), boat)
        out.append((state.x_m, state.y_m))
        legs.append(leg)
    return np.asarray(out), np.asarray(legs)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-300, 300), st.floats(-300, 300)), min_size=2, max_size=7),
       st.floats(0, 30), st.floats(0.5, 15), st.floats(0.5, 5))
def test_the_compiled_track_is_the_simulated_boat_s_step_for_step(pts, radius_m, arrived_m, speed_mps) -> None:  # type: ignore[no-untyped-def]
    xy = np.asarray(pts, dtype=float)
    if np.hypot(*(xy[1] - xy[0])) == 0:
        return
    p = SailParams(speed_mps, radius_m, arrived_m)
    track, legs = sailed_path(xy, p)
    want, want_legs = _reference(xy, p)
    assert track.shape == want.shape and (legs == want_legs).all()
    assert np.abs(track - want).max() < 1e-6
