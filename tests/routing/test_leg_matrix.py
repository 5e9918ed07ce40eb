"""Sailing distances between many points: the straight leg where it is safe, else the way through the water."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.routing.test_exact import SERPENT, _tacoma
from usvmission.routing.exact import corridor_path
from usvmission.routing.leg_matrix import leg_distances_m, straight_ok

points = st.lists(st.tuples(st.floats(25, 975), st.floats(25, 975)), min_size=2, max_size=7)


@settings(max_examples=30, deadline=None)
@given(points)
def test_every_pair_is_judged_as_leg_ok_judges_it(pts) -> None:  # type: ignore[no-untyped-def]
    xy = np.array([p for p in pts if SERPENT.point_ok(np.array(p))])
    if len(xy) < 2:
        return
    ok = straight_ok(SERPENT, xy)
    assert np.array_equal(ok, ok.T) and ok.diagonal().all()
    for a in range(len(xy)):
        for b in range(a + 1, len(xy)):
            assert ok[a, b] == SERPENT.leg_ok(xy[a], xy[b])


def test_between_piers_a_pair_is_straight_where_safe_else_a_little_longer_than_the_exact_way() -> None:
    """Thirty points of Commencement Bay's waterways (US5WA22M, between piers): straight where the leg keeps the
    clearance; else the grid's way (or the corridor where the cells do not connect), within 50 % of the pairwise
    corridor and 10 % on average."""
    _, model = _tacoma()
    water = model.exact
    rng = np.random.default_rng(5)
    x0, y0, x1, y1 = shapely.bounds(water.area.water)
    pts: list[np.ndarray] = []
    while len(pts) < 30:
        p = rng.uniform((x0, y0), (x1, y1))
        if water.point_ok(p) and water.part_of(p) == 0:
            pts.append(p)
    xy = np.array(pts)
    d = leg_distances_m(model, xy)
    ok = straight_ok(water, xy)
    straight = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1))
    assert np.array_equal(d, d.T) and np.all(np.diag(d) == 0)
    assert np.array_equal(d[ok], straight[ok])
    routed = list(zip(*np.nonzero(np.triu(~ok, 1))))
    assert len(routed) > 20
    ratios = []
    for a, b in routed:
        exact = corridor_path(water, xy[a], xy[b])
        assert exact is not None
        length = float(np.hypot(*np.diff(exact, axis=0).T).sum())
        ratios.append(d[a, b] / length)
    print(f"\n{len(routed)} pairs routed: grid / exact {min(ratios):.3f}-{max(ratios):.3f}, mean {np.mean(ratios):.3f}")
    # measured: 219 pairs, 0.952-1.463, mean 1.054 (the worst short legs beside piers, the cells' centres off them;
    # under 1 where one search over the triangles found a shorter channel than the pairwise A*)
    assert np.all(d >= straight - 1e-6)  # a real way is never shorter than the straight line
    assert max(ratios) <= 1.5 and np.mean(ratios) <= 1.10, (min(ratios), max(ratios))
