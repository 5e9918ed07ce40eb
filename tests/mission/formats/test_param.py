"""`.param` files (Mission Planner / MAVProxy): round trip, both separators, errors naming file and line."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from usvmission.errors import PlanFormatError
from usvmission.mission.formats.param import read_params, write_params

NAMES = st.from_regex(r"[A-Z][A-Z0-9_]{0,15}", fullmatch=True)


@given(st.dictionaries(NAMES, st.floats(-1e6, 1e6, allow_nan=False), max_size=20))
def test_round_trip(tmp_path_factory, params: dict[str, float]) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path_factory.mktemp("p") / "m.param"
    write_params(params, path, "a note")
    back = read_params(path)
    assert back.keys() == params.keys()
    for k, v in params.items():
        assert back[k] == pytest.approx(v, rel=1e-6, abs=1e-6)


def test_reads_mavproxy_and_mission_planner_lines(tmp_path: Path) -> None:
    path = tmp_path / "x.param"
    path.write_text("# comment\nWP_RADIUS,10\nWP_SPEED 2.5   # trailing\n\nTURN_RADIUS\t9\n")
    assert read_params(path) == {"WP_RADIUS": 10.0, "WP_SPEED": 2.5, "TURN_RADIUS": 9.0}


@pytest.mark.parametrize("line, key", [("WP_RADIUS", "line 2"), ("wp_radius,3", "line 2 name"),
                                       ("WP_RADIUS,ten", "line 2 value of WP_RADIUS"), ("WP_RADIUS,nan", "line 2 value of WP_RADIUS")])
def test_bad_lines_name_the_file_and_line(tmp_path: Path, line: str, key: str) -> None:
    path = tmp_path / "bad.param"
    path.write_text(f"WP_SPEED,2\n{line}\n")
    with pytest.raises(PlanFormatError, match=f"bad.param: {key}"):
        read_params(path)
