"""Mission specs: every table checked against its known keys, typos caught with a suggestion, every error names the file."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.conftest import ROOT
from usvmission.errors import SpecError
from usvmission.spec import load_spec

BASE = (ROOT / "missions" / "paper.toml").read_text().replace('"../charts/demo"', f'"{ROOT / "charts" / "demo"}"')
PYTHON_WORDS = ("__init__", "keyword argument", "Traceback", "NoneType", "invalid literal", "TypeError", "KeyError")


def edited(tmp_path: Path, old: str, new: str) -> Path:
    assert old in BASE, old
    path = tmp_path / "s.toml"
    path.write_text(BASE.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old, new, table, key, hint", [
    ('hex_side = "50 m"', 'hexside = "50 m"', "[grid]", "hexside", "hex_side"),
    ("seed = 0", "sed = 0", "[tour]", "sed", "seed"),
    ("dwell_s = 30", "dwel_s = 30", "[task 3]", "dwel_s", "dwell_s"),
    ("draft_m = 1.2", "drat_m = 1.2", "[vessel]", "drat_m", "draft_m"),
    ("[tour]", "[tours]", "", "tours", "tour"),
])
def test_unknown_keys_are_named_with_the_nearest_known_key(tmp_path: Path, old: str, new: str, table: str, key: str,
                                                           hint: str) -> None:
    path = edited(tmp_path, old, new)
    with pytest.raises(SpecError) as info:
        load_spec(path)
    text = str(info.value)
    assert text.startswith(str(path)) and table in text and f"`{key}`" in text and f"did you mean `{hint}`?" in text
    assert not any(w in text for w in PYTHON_WORDS)


@pytest.mark.parametrize("old, new, needle", [
    ("[goal]\nlat = 21.925600\nlon = 112.821800\n", "", "[goal] is missing"),
    ("draft_m = 1.2", 'draft_m = "deep"', "[vessel] `draft_m` must be a number, got 'deep'"),
    ("draft_m = 1.2", "draft_m = -1", "[vessel] draft_m must be a finite length >= 0"),
    ("seed = 0", 'seed = "x"', "[tour] `seed` must be a whole number >= 0"),
    ('hex_side = "50 m"', 'hex_side = "fifty"', "[grid] `hex_side`"),
    ("lat = 21.714490", "lat = 121.714490", "[task 1] position (121.71449, 112.573625) is not a latitude"),
    ("dwell_s = 30", "dwell_s = -5", "[task 3] `dwell_s` must be >= 0"),
    ("[tour]", "[mission]\nitem_limt = 100\n[tour]", "[mission] unknown key `item_limt` (did you mean `item_limit`?)"),
    ("[tour]", "[mission]\nitem_limit = 1\n[tour]", "[mission] item_limit must be at least 3"),
    ("[tour]", "[areas]\nentry_restricted = \"shut\"\n[tour]", "[areas] area policy entry_restricted must be one of"),
    ("[tour]", "[areas]\nmilitery = \"closed\"\n[tour]", "[areas] unknown area policy key `militery` (did you mean 'military'?)"),
    ("[tour]", "[areas]\navoid_factor = 0.5\n[tour]", "[areas] area policy avoid_factor must be a number >= 1"),
    ("draft_m = 1.2", "draft_m = 1.2\nair_draft_m = -3", "[vessel] air_draft_m must be a finite length >= 0"),
    ("draft_m = 1.2", "draft_m = 1.2\nzoc = 1", "[vessel] `zoc` must be true or false"),
])
def test_bad_values_name_the_file_table_and_key(tmp_path: Path, old: str, new: str, needle: str) -> None:
    path = edited(tmp_path, old, new)
    with pytest.raises(SpecError) as info:
        load_spec(path)
    text = str(info.value)
    assert str(path) in text and needle in text, text
    assert not any(w in text for w in PYTHON_WORDS)


def test_the_committed_spec_loads_with_its_dwell() -> None:
    spec = load_spec(ROOT / "missions" / "paper.toml")
    assert [t.dwell_s for t in spec.tasks if t.name in ("3", "8")] == [30.0, 30.0] and spec.seed == 0


def test_areas_and_new_vessel_keys_load(tmp_path: Path) -> None:
    path = edited(tmp_path, "cruise_speed_mps = 2.5",
                  'cruise_speed_mps = 2.5\nair_draft_m = 4.5\nzoc = true\n[areas]\nmilitary = "closed"\ncaution_factor = 3')
    spec = load_spec(path)
    assert spec.vessel.air_draft_m == 4.5 and spec.vessel.zoc is True
    assert spec.areas.military == "closed" and spec.areas.caution_factor == 3.0
    assert spec.areas.entry_prohibited == "closed"  # the rest keep their defaults


FLEET = (ROOT / "missions" / "fleet.toml").read_text().replace('"../charts/demo"', f'"{ROOT / "charts" / "demo"}"') \
    .replace('"survey-demo.geojson"', f'"{ROOT / "missions" / "survey-demo.geojson"}"')


def test_the_fleet_spec_loads_each_boat_with_its_own_vessel_keys() -> None:
    spec = load_spec(ROOT / "missions" / "fleet.toml")
    assert [b.name for b in spec.boats] == ["alpha", "bravo", "charlie"] and [b.sysid for b in spec.boats] == [1, 2, 3]
    assert [b.vessel.cruise_speed_mps for b in spec.boats] == [2.5, 2.5, 3.0]
    assert all(b.vessel.draft_m == 1.2 for b in spec.boats) and spec.separation_m == 30.0 and spec.slack_s == 30.0 and spec.track_error_m == 3.0
    assert spec.goal is None and (spec.start.lat_deg, spec.start.lon_deg) == (21.83, 112.663)


@pytest.mark.parametrize("old, new, needle", [
    ("sysid = 2", "sysid = 1", "boats 'alpha' and 'bravo' both have sysid 1: each boat on one link needs its own"),
    ('name = "bravo"', 'name = "alpha"', "boat names must be unique"),
    ("sysid = 3", "sysid = 300", "[boat 'charlie'] `sysid` must be a whole number in 1..255"),
    ("cruise_speed_mps = 3.0", "cruise_sped_mps = 3.0", "unknown key `cruise_sped_mps` (did you mean `cruise_speed_mps`?)"),
    ("cruise_speed_mps = 3.0", "draft_m = -2", "[boat 'charlie'] draft_m must be a finite length >= 0"),
    ("[fleet]", "[start]\nlat = 21.83\nlon = 112.663\n[fleet]", "leave out [start] and [goal]"),
    ("separation_m = 30", "separation_m = -1", "[fleet] `separation_m` must be >= 0"),
    ("separation_m = 30", "separation_m = 30\nslack_s = 900", "[fleet] `slack_s` must be 0 to 600 s, got 900"),
    ("separation_m = 30", "separation_m = 30\ntrack_error_m = -1", "[fleet] `track_error_m` must be 0 to 100 m"),
    ('lat = 21.8262', 'lat = 121.8262', "[boat 'bravo'] position (121.8262, 112.662) is not a latitude"),
])
def test_bad_fleet_tables_name_the_boat_and_key(tmp_path: Path, old: str, new: str, needle: str) -> None:
    assert old in FLEET, old
    path = tmp_path / "f.toml"
    path.write_text(FLEET.replace(old, new, 1))
    with pytest.raises(SpecError) as info:
        load_spec(path)
    text = str(info.value)
    assert str(path) in text and needle in text, text
    assert not any(w in text for w in PYTHON_WORDS)


def test_a_fleet_table_without_boats_is_refused(tmp_path: Path) -> None:
    path = edited(tmp_path, "[tour]", "[fleet]\nseparation_m = 30\n[tour]")
    with pytest.raises(SpecError, match=r"\[fleet\] is for a fleet: give the boats as \[\[boat\]\] tables"):
        load_spec(path)
