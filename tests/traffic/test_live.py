"""The live watch: targets kept and dropped, each encounter warned once (again when it closes), a silent feed said."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from usvmission.geo import metric_frame
from usvmission.traffic.aivdm import AivdmDecoder, encode_position, encode_static
from usvmission.traffic.encounter import OwnShip
from usvmission.traffic.live import AisWatch
from usvmission.traffic.targets import PositionReport, StaticData

HOME = (47.27, -122.45)


def at(dx_m: float, dy_m: float) -> tuple[float, float]:
    lon, lat = metric_frame(HOME[1], HOME[0]).to_lonlat([dx_m], [dy_m])
    return float(lat[0]), float(lon[0])


def watch() -> AisWatch:
    return AisWatch(AivdmDecoder().feed, cpa_m=200.0, tcpa_s=600.0, stale_s=300.0, silent_s=60.0)


def send(w: AisWatch, report: PositionReport, now: float) -> None:
    for line in encode_position(report):
        w.feed(line, now)


def test_a_head_on_ship_is_warned_once_and_again_when_it_closes_by_half() -> None:
    w = watch()
    for line in encode_static(StaticData(366000001, "FERRY ONE", 60, 90.0)):
        w.feed(line, 0.0)
    own = OwnShip(*HOME, 3.0, 0.0, 0.0)  # east at 3 m/s
    send(w, PositionReport(366000001, None, *at(2000, 150), 5.0, 270.0), 0.0)  # west at 5 m/s, 150 m to the north
    (e,) = w.judge(own)
    assert e.label == "FERRY ONE (366000001)" and e.short().startswith("AIS FERRY ONE CPA 15")
    assert abs(e.cpa_m - 150) < 3 and abs(e.tcpa_s - 250) < 3  # 2000 m closed at 8 m/s
    assert len(e.short()) <= 50
    assert w.judge(own) == []  # said once
    send(w, PositionReport(366000001, None, *at(1500, 40), 5.0, 270.0), 1.0)
    (again,) = w.judge(OwnShip(*HOME, 3.0, 0.0, 1.0))
    assert again.cpa_m < 75


def test_a_ship_that_passes_wide_or_after_the_horizon_is_not_warned() -> None:
    w = watch()
    own = OwnShip(*HOME, 3.0, 0.0, 0.0)
    send(w, PositionReport(366000002, None, *at(2000, 600), 5.0, 270.0), 0.0)  # 600 m abeam
    send(w, PositionReport(366000003, None, *at(9000, 0), 5.0, 270.0), 0.0)  # head on, but in 1125 s
    send(w, PositionReport(366000004, None, *at(-500, 0), 5.0, 270.0), 0.0)  # astern and drawing away
    assert w.judge(own) == []
    assert len(w.table) == 3


def test_the_route_still_to_sail_is_judged_not_only_the_course() -> None:
    """Our boat turns north ahead; a ship crossing the northern leg is a danger the straight course misses."""
    w = watch()
    own = OwnShip(*HOME, 3.0, 0.0, 0.0)
    route = [at(300, 0), at(300, 1500)]  # 100 s east, then north
    # west along y = 900 m: at x = 300 m at 400 s, when our boat gets there (100 s east, 300 s north)
    send(w, PositionReport(366000005, None, *at(1900, 900), 4.0, 270.0), 0.0)
    (e,) = w.judge(own, route)
    assert e.basis == "route" and e.cpa_m < 200
    course_only = watch()
    send(course_only, PositionReport(366000005, None, *at(1900, 900), 4.0, 270.0), 0.0)
    assert course_only.judge(own) == []  # on the straight course it passes 900 m off


def test_stale_targets_are_dropped_and_a_silent_feed_is_said_once() -> None:
    w = watch()
    send(w, PositionReport(366000006, None, *at(500, 500), 1.0, 0.0), 0.0)
    assert w.tick(10.0) == [] and len(w.table) == 1
    assert w.tick(301.0) == ["AIS feed silent for 301s"] and len(w.table) == 0
    assert w.tick(400.0) == []  # once
    send(w, PositionReport(366000006, None, *at(500, 500), 1.0, 0.0), 401.0)
    assert w.tick(402.0) == [] and not w.silent


@given(st.one_of(st.text(max_size=120), st.binary(max_size=120).map(lambda b: b.decode("latin-1"))))
def test_no_line_stops_the_watch(line: str) -> None:
    w = watch()
    w.feed(line, 0.0)
    w.feed("!AIVDM,2,1,3,A,55P5TL01VIaAL@7WKO@mBplU@<PDhh000000001S;AJ::4A80?4i@E53,0*3E" + line, 0.0)
    assert w.judge(OwnShip(*HOME, 0.0, 0.0, 0.0)) == []


def test_a_tag_block_time_from_another_clock_does_not_throw_the_ship_across_the_sea() -> None:
    """Receivers stamp lines with POSIX time (tag block c:); the watch runs on its own clock: the ship is where it was
    heard, not dead-reckoned over the decades between the two clocks."""
    from functools import reduce

    w = watch()
    for line in encode_position(PositionReport(366000007, None, *at(2000, 150), 5.0, 270.0)):
        body = "c:1766300000"
        w.feed(f"\\{body}*{reduce(lambda a, ch: a ^ ord(ch), body, 0):02X}\\{line}", 10.0)
    (e,) = w.judge(OwnShip(*HOME, 3.0, 0.0, 10.0))
    assert abs(e.cpa_m - 150) < 3 and abs(e.tcpa_s - 250) < 3
