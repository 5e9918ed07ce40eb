"""
Decoding AIVDM: pyais's own recorded sample files (tests/data/ais, MIT) read in full, every line accounted for, and
every position the same as pyais's own stream decoder gives; corrupt lines named by number.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from usvmission.errors import AisFileError
from usvmission.traffic.aivdm import (
    AivdmDecoder,
    decode_lines,
    encode_position,
    encode_static,
    read_ais_file,
)
from usvmission.traffic.targets import PositionReport, StaticData

AIS = Path(__file__).resolve().parents[1] / "data" / "ais"
SAMPLES = sorted(p for p in AIS.iterdir() if p.name not in ("LICENSE", "README.md"))


def _pyais_positions(path: Path) -> tuple[list[tuple[int, float, float]], int]:
    """(mmsi, lat, lon) of every position pyais's own (lenient) file stream decodes, and how many messages it decoded
    from sentences whose checksum is wrong or missing."""
    from pyais.stream import FileReaderStream

    out, unchecked = [], 0
    for msg in FileReaderStream(str(path)):
        try:
            d = msg.decode()
        except Exception:
            continue
        if not msg.is_valid:
            unchecked += 1
            continue
        if d.msg_type in (1, 2, 3, 18, 19, 27) and abs(d.lat) <= 90 and abs(d.lon) <= 180:
            out.append((d.mmsi, d.lat, d.lon))
    return out, unchecked


@pytest.mark.parametrize("path", SAMPLES, ids=lambda p: p.name)
def test_every_sample_file_decodes_as_pyais_does_and_every_refused_line_is_invalid(path: Path) -> None:
    from pyais.messages import NMEASentenceFactory

    ours = decode_lines(path.read_bytes().splitlines())
    theirs, unchecked = _pyais_positions(path)
    assert [(r.mmsi, r.lat_deg, r.lon_deg) for r in ours.reports] == theirs
    lines = path.read_bytes().splitlines()
    for number, why in ours.problems:  # each refused line is one pyais cannot trust either
        raw = lines[number - 1].strip()
        try:
            valid = NMEASentenceFactory.produce(raw).is_valid
        except Exception:
            valid = False
        assert not valid, (number, why, raw)
    assert sum("checksum" in why for _, why in ours.problems) >= unchecked


def test_the_real_recording_is_read_without_a_single_problem() -> None:
    rec = read_ais_file(AIS / "nmea_data_sample.txt")
    assert rec.problems == []
    assert rec.sentences == 898  # every line of the file is an AIVDM sentence
    # each is a message decoded, an empty payload, or the first part of a message whose second part is not there
    assert rec.messages + rec.empty + rec.incomplete == rec.sentences
    assert rec.empty == 100 and rec.incomplete == 20
    assert len({r.mmsi for r in rec.reports}) == 163
    assert not rec.timed


def test_receiver_times_from_tag_blocks_gatehouse_wrappers_and_line_prefixes() -> None:
    line = "!AIVDM,1,1,,A,13HOI:0P0000VOHLCnHQKwvL05Ip,0*23"
    dec = AivdmDecoder()
    (a,) = dec.feed("\\s:2573535,c:1671620143*0B\\" + line)
    (b,) = dec.feed("1671620150.5 " + line)
    (c,) = dec.feed("2022-12-21T11:00:00Z " + line)
    assert isinstance(a, PositionReport) and a.t_s == 1671620143
    assert isinstance(b, PositionReport) and b.t_s == 1671620150.5
    assert isinstance(c, PositionReport) and c.t_s == 1671620400
    gh = read_ais_file(AIS / "gatehouse.nmea", strict=False)
    assert gh.timed and gh.reports[0].t_s == pytest.approx(1210291200.01)  # $PGHP 2008-05-09 00:00:00.010


def test_our_own_encoding_round_trips() -> None:
    rep = PositionReport(366123456, None, 47.27, -122.45, 5.0, 90.0, 90.0)
    static = StaticData(366123456, "TEST SHIP", 70, 120.0, None, "WX1234")
    dec = AivdmDecoder()
    got = [e for line in encode_position(rep) + encode_static(static) for e in dec.feed(line)]
    pos, st = got
    assert isinstance(pos, PositionReport) and isinstance(st, StaticData)
    assert pos.lat_deg == pytest.approx(47.27, abs=1e-5) and pos.lon_deg == pytest.approx(-122.45, abs=1e-5)
    assert pos.sog_mps == pytest.approx(5.0, abs=0.06) and pos.cog_deg == pytest.approx(90.0)
    assert st.name == "TEST SHIP" and st.length_m == 120 and st.ship_type == 70


def test_a_corrupt_line_is_refused_with_its_number_and_a_file_without_positions_too(tmp_path: Path) -> None:
    good = (AIS / "nmea_data_sample.txt").read_text().splitlines()
    bad = list(good[:10])
    bad[6] = bad[6][:-2] + ("00" if not bad[6].endswith("00") else "11")  # its checksum broken
    f = tmp_path / "corrupt.nmea"
    f.write_text("\n".join(bad) + "\n")
    with pytest.raises(AisFileError, match=r"corrupt.nmea line 7: bad checksum"):
        read_ais_file(f)
    assert len(read_ais_file(f, strict=False).reports) >= 5
    empty = tmp_path / "empty.nmea"
    empty.write_text("!AIVDM,1,1,,B,,0*25\n$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\n")
    with pytest.raises(AisFileError, match="no AIS position reports"):
        read_ais_file(empty)
    binary = tmp_path / "image.nmea"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(200))
    with pytest.raises(AisFileError):
        read_ais_file(binary)
    with pytest.raises(AisFileError, match="cannot read"):
        read_ais_file(tmp_path / "missing.nmea")


def test_our_own_transponders_aivdo_is_not_a_target() -> None:
    from pyais.encode import encode_dict

    dec = AivdmDecoder()
    own = encode_dict({"type": 1, "mmsi": 412000009, "lat": 21.8, "lon": 112.6, "speed": 5.0, "course": 10.0},
                      talker_id="AI", sentence_type="VDO")
    assert [e for line in own for e in dec.feed(line)] == [] and dec.out.own == 1
