"""The disk cache of charts and models: warm runs load, any change rebuilds, corrupt entries are never trusted."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import shared_cell
from usvmission.cache import DiskCache, contents_key
from usvmission.cli.main import main

ROUTE = ["--from", "38.935,-76.445", "--to", "38.955,-76.440", "--draft-m", "2", "--hazard-clearance-m", "20",
         "--json"]


def _route(capsys, chart: Path, cache: Path, *extra: str) -> tuple[dict, str]:  # type: ignore[no-untyped-def, type-arg]
    code = main(["route", str(chart), *ROUTE, "--cache-dir", str(cache), *extra])
    out = capsys.readouterr()
    assert code == 0, out.err
    return json.loads(out.out), out.err


@pytest.fixture()
def annapolis(tmp_path: Path) -> Path:
    cell = tmp_path / "charts" / "US5MD1MC.000"
    cell.parent.mkdir()
    shutil.copy(shared_cell("US5MD1MC.000"), cell)
    return cell


def test_a_second_run_loads_the_chart_and_the_model_and_answers_the_same(capsys, annapolis: Path,  # type: ignore[no-untyped-def]
                                                                          tmp_path: Path) -> None:
    cache = tmp_path / "cache"
    first, err_first = _route(capsys, annapolis, cache)
    second, err_second = _route(capsys, annapolis, cache)  # the same route: the answer itself is kept
    assert first["timings_s"]["cached"] == [] and second["timings_s"]["cached"] == ["route"]
    assert {k: v for k, v in second.items() if k != "timings_s"} == {k: v for k, v in first.items() if k != "timings_s"}
    assert "check for a newer edition" in err_first and "check for a newer edition" in err_second  # notes again
    fresh, _ = _route(capsys, annapolis, cache, "--no-cache")
    assert fresh["waypoints"] == second["waypoints"]
    # another route on the same grid: the chart and the model from the cache, a new search
    other, _ = _route(capsys, annapolis, cache, "--method", "improved")
    assert other["timings_s"]["cached"] == ["chart", "model"] and other["method"] == "improved"
    # another vessel, hex side or policy: the same chart, a new model
    for extra in (["--hazard-clearance-m", "25"], ["--hex-side", "40 m"], ["--area", "caution=allow"]):
        data, _ = _route(capsys, annapolis, cache, *extra)
        assert data["timings_s"]["cached"] == ["chart"], extra


def test_new_chart_bytes_rebuild_everything(capsys, annapolis: Path, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    cache = tmp_path / "cache"
    _route(capsys, annapolis, cache)
    before = contents_key([annapolis])
    shutil.copy(shared_cell("US4MD81M.000"), annapolis)  # same name, another cell's contents
    assert contents_key([annapolis]) != before
    data, _ = _route(capsys, annapolis, cache)
    assert data["timings_s"]["cached"] == []


def test_a_corrupt_entry_is_rebuilt_with_a_notice(capsys, annapolis: Path, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    cache = tmp_path / "cache"
    first, _ = _route(capsys, annapolis, cache)
    for entry in [*cache.glob("model-*.pkl"), *cache.glob("route-*.pkl")]:
        data = bytearray(entry.read_bytes())
        data[-100 if entry.name.startswith("model") else -10] ^= 0xFF  # one flipped byte in the payload
        entry.write_bytes(bytes(data))
    for entry in cache.glob("chart-*.pkl"):
        entry.write_bytes(entry.read_bytes()[:1000])  # truncated
    again, err = _route(capsys, annapolis, cache)
    assert "model-" in err and "is corrupt (its checksum does not match): rebuilt" in err
    assert "chart-" in err and "route-" in err
    assert again["timings_s"]["cached"] == [] and again["waypoints"] == first["waypoints"]
    third, err = _route(capsys, annapolis, cache)
    assert third["timings_s"]["cached"] == ["route"] and "corrupt" not in err
    fourth, err = _route(capsys, annapolis, cache, "--no-smooth")
    assert fourth["timings_s"]["cached"] == ["chart", "model"] and "corrupt" not in err


def test_an_unwritable_cache_folder_is_a_warning_and_the_route_still_answers(capsys, annapolis: Path,  # type: ignore[no-untyped-def]
                                                                              tmp_path: Path) -> None:
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("a file where the cache folder should be")
    data, err = _route(capsys, annapolis, blocker)
    assert data["waypoints"] and "is not writable" in err and "going on without the cache" in err


def test_no_cache_writes_nothing(capsys, annapolis: Path, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    cache = tmp_path / "cache"
    _route(capsys, annapolis, cache, "--no-cache")
    assert not cache.exists()


def test_the_folder_is_kept_under_its_bound(tmp_path: Path) -> None:
    cache = DiskCache(tmp_path / "c", max_bytes=250_000)
    for k in range(10):
        cache.get_or_make("blob", (k,), lambda: os.urandom(100_000))
    assert cache.size_bytes() <= 250_000
    assert len(list((tmp_path / "c").glob("*.pkl"))) == 2  # the two most recent
    assert cache.get_or_make("blob", (9,), lambda: b"made again") != b"made again"  # the newest is still there


def test_two_processes_sharing_a_folder_both_answer_and_leave_whole_entries(annapolis: Path, tmp_path: Path) -> None:
    cache = tmp_path / "shared-cache"
    cmd = [sys.executable, "-m", "usvmission", "route", str(annapolis), *ROUTE, "--cache-dir", str(cache)]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1] for o in outs]
    assert json.loads(outs[0][0])["waypoints"] == json.loads(outs[1][0])["waypoints"]
    third = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert third.returncode == 0 and "corrupt" not in third.stderr
    assert json.loads(third.stdout)["timings_s"]["cached"] == ["route"]
