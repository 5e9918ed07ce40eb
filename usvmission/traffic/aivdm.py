"""
AIVDM/AIVDO sentences (NMEA 0183) to position reports and static data, decoded with ``pyais``.

The only module that imports ``pyais``. A line is one of: an AIS sentence (or a fragment of one), a
sentence with an empty payload (receivers log them; nothing to decode), another NMEA sentence (ignored), a
Gatehouse ``$PGHP`` time wrapper, our own transponder's report (``!AIVDO``, counted, not a target), a comment
or blank, or a problem (bad checksum, truncated, undecodable),
each problem kept with its line number and cause. Receiver times come from a tag block's ``c:`` field, a
``$PGHP`` wrapper, or a leading POSIX or ISO 8601 time on the line; without one a report's time is None.
"""

from __future__ import annotations

import calendar
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

from usvmission.errors import AisFileError
from usvmission.traffic.targets import PositionReport, StaticData

KNOT_MPS = 1852.0 / 3600.0
#: Message types that carry a ship's position (27: long-range, low resolution).
POSITION_TYPES = frozenset({1, 2, 3, 18, 19, 27})
STATIC_TYPES = frozenset({5, 19, 24})
#: A fragment waits this many lines for the rest of its message before it is dropped.
FRAGMENT_LINES = 20
_LEAD_TIME = re.compile(r"^\s*(?:(\d{9,10}(?:\.\d+)?)|(\d{4}-\d\d-\d\dT?\s?\d\d:\d\d:\d\d(?:\.\d+)?Z?))[\s,;]+(?=[!$\\])")


@dataclass
class Decoded:
    """What a run of lines held."""

    reports: list[PositionReport] = field(default_factory=list)
    statics: list[StaticData] = field(default_factory=list)
    sentences: int = 0
    messages: int = 0
    empty: int = 0
    other_nmea: int = 0
    other_ais: int = 0
    incomplete: int = 0
    bad_wrappers: int = 0
    own: int = 0
    problems: list[tuple[int, str]] = field(default_factory=list)

    @property
    def timed(self) -> bool:
        """Whether the reports carry receiver times."""
        return any(r.t_s is not None for r in self.reports)


def _lead_time_s(line: str) -> tuple[float | None, str]:
    m = _LEAD_TIME.match(line)
    if not m:
        return None, line
    rest = line[m.end():]
    if m.group(1):
        return float(m.group(1)), rest
    text = m.group(2).replace(" ", "T").rstrip("Z")
    date, _, clock = text.partition("T")
    y, mo, d = (int(v) for v in date.split("-"))
    hh, mm, ss = clock.split(":")
    return calendar.timegm((y, mo, d, int(hh), int(mm), 0)) + float(ss), rest


class AivdmDecoder:
    """
    Decode AIS sentences one line at a time, joining multi-sentence messages.

    Every call returns what that line completed; problems accumulate in :attr:`problems`.
    """

    def __init__(self) -> None:
        self.out = Decoded()
        self._fragments: dict[tuple[int, str], tuple[int, list[Any]]] = {}
        self._wrapper_s: float | None = None
        self._line = 0

    @property
    def problems(self) -> list[tuple[int, str]]:
        """(line number, cause) of every line that could not be read."""
        return self.out.problems

    def feed(self, raw: str | bytes, heard_s: float | None = None) -> list[PositionReport | StaticData]:
        """
        Take one line.

        Parameters
        ----------
        raw
            The line as received.
        heard_s
            Its time when the caller knows it (a live feed); a time on the line itself wins.
        """
        from pyais.exceptions import (
            InvalidNMEAMessageException,
            UnknownMessageException,
        )
        from pyais.messages import AISSentence, GatehouseSentence, NMEASentenceFactory

        self._line += 1
        line = raw.decode("ascii", "replace") if isinstance(raw, bytes) else raw
        line = line.strip().strip("\x00")
        if not line or line.startswith("#"):
            return []
        lead_s, line = _lead_time_s(line)
        if line[0] not in "!$\\":
            self.out.problems.append((self._line, f"not an NMEA sentence: {line[:40]!r}"))
            return []
        try:
            sentence = NMEASentenceFactory.produce(line.encode("ascii", "replace"))
        except UnknownMessageException:
            self.out.other_nmea += 1
            return []
        except (InvalidNMEAMessageException, ValueError, IndexError) as exc:
            self.out.problems.append((self._line, f"malformed sentence ({str(exc)[:60] or type(exc).__name__})"))
            return []
        if not sentence.is_valid and sentence.TYPE != AISSentence.TYPE:
            self.out.bad_wrappers += 1  # a time wrapper or other sentence we would only have used for its time
            self._wrapper_s = None
            return []
        if not sentence.is_valid:
            self.out.problems.append((self._line, f"bad checksum: {line[:60]}"))
            return []
        if sentence.TYPE == GatehouseSentence.TYPE:
            ts = getattr(sentence, "timestamp", None)
            self._wrapper_s = calendar.timegm(ts.utctimetuple()) + ts.microsecond / 1e6 if ts else None
            return []
        if sentence.TYPE != AISSentence.TYPE:
            self.out.other_nmea += 1
            return []
        return self._ais(cast(AISSentence, sentence), lead_s, heard_s)

    def _ais(self, sentence: Any, lead_s: float | None, heard_s: float | None) -> list[PositionReport | StaticData]:
        from pyais.messages import NMEAMessage

        self.out.sentences += 1
        t_s = self._time_of(sentence, lead_s, heard_s)
        if not sentence.is_single:
            key = (sentence.seq_id if sentence.seq_id is not None else -1, str(sentence.channel))
            start, parts = self._fragments.get(key, (self._line, [None] * sentence.fragment_count))
            if len(parts) != sentence.fragment_count or not 1 <= sentence.frag_num <= len(parts):
                start, parts = self._line, [None] * max(sentence.fragment_count, sentence.frag_num, 1)
            parts[sentence.frag_num - 1] = sentence
            self._fragments[key] = (start, parts)
            self._expire_fragments()
            if any(p is None for p in parts):
                return []
            del self._fragments[key]
            sentence = NMEAMessage.assemble_from_iterable([p for p in parts if p is not None])
        if not sentence.payload:
            self.out.empty += 1
            return []
        if str(getattr(sentence, "type", "")).upper() == "VDO":  # our own transponder's report, not another ship
            self.out.own += 1
            return []
        try:
            msg = sentence.decode()
        except Exception as exc:  # pyais raises its own and plain errors for a payload it cannot read
            self.out.problems.append((self._line, f"undecodable AIS payload ({str(exc)[:60] or type(exc).__name__})"))
            return []
        self.out.messages += 1
        return self._events(msg, t_s)

    def _time_of(self, sentence: object, lead_s: float | None, heard_s: float | None) -> float | None:
        tb = getattr(sentence, "tag_block", None)
        if tb is not None:
            try:
                tb.init()
                c = tb.receiver_timestamp
            except Exception:  # a tag block pyais cannot read carries no time we trust
                c = None
            if c:
                c = float(c)
                return c / 1000.0 if c > 1e11 else c  # some receivers write milliseconds
        if self._wrapper_s is not None:
            t, self._wrapper_s = self._wrapper_s, None
            return t
        return lead_s if lead_s is not None else heard_s

    def pending(self) -> list[int]:
        """The first line of every multi-sentence message still waiting for its other parts."""
        return [start for start, _ in self._fragments.values()]

    def _expire_fragments(self) -> None:
        for key, (start, _) in list(self._fragments.items()):
            if self._line - start > FRAGMENT_LINES:
                del self._fragments[key]
                self.out.incomplete += 1  # its other parts were never received: lost on the air, not corrupt

    def _events(self, msg: object, t_s: float | None) -> list[PositionReport | StaticData]:
        kind = int(getattr(msg, "msg_type", 0))
        mmsi = int(getattr(msg, "mmsi", 0))
        out: list[PositionReport | StaticData] = []
        if kind in POSITION_TYPES:
            lat, lon = getattr(msg, "lat", None), getattr(msg, "lon", None)
            if lat is not None and lon is not None and abs(lat) <= 90 and abs(lon) <= 180:
                speed = getattr(msg, "speed", None)
                course = getattr(msg, "course", None)
                heading = getattr(msg, "heading", None)
                na_speed = 63 if kind == 27 else 102.3
                report = PositionReport(
                    mmsi, t_s, float(lat), float(lon),
                    None if speed is None or float(speed) >= na_speed else float(speed) * KNOT_MPS,
                    None if course is None or not 0 <= float(course) < 360 else float(course),
                    None if heading is None or not 0 <= float(heading) < 360 else float(heading), kind)
                out.append(report)
                self.out.reports.append(report)
        if kind in STATIC_TYPES:
            static = _static(msg, mmsi)
            if static is not None:
                out.append(static)
                self.out.statics.append(static)
        if not out:
            self.out.other_ais += 1
        return out


def _static(msg: object, mmsi: int) -> StaticData | None:
    name = str(getattr(msg, "shipname", "") or "").replace("@", "").strip()
    ship_type = getattr(msg, "ship_type", None)
    bow, stern = getattr(msg, "to_bow", None), getattr(msg, "to_stern", None)
    port, starboard = getattr(msg, "to_port", None), getattr(msg, "to_starboard", None)
    length = float(bow + stern) if bow is not None and stern is not None and bow + stern > 0 else None
    beam = float(port + starboard) if port is not None and starboard is not None and port + starboard > 0 else None
    callsign = str(getattr(msg, "callsign", "") or "").replace("@", "").strip()
    if not (name or ship_type or length or callsign):
        return None
    return StaticData(mmsi, name, int(ship_type) if ship_type else None, length, beam, callsign)


def decode_lines(lines: Iterable[str | bytes]) -> Decoded:
    """Decode every line; problems are collected, never raised."""
    dec = AivdmDecoder()
    for line in lines:
        dec.feed(line)
    dec.out.incomplete += len(dec.pending())
    return dec.out


def read_ais_file(path: str | Path, strict: bool = True) -> Decoded:
    """
    A recorded AIVDM log.

    Parameters
    ----------
    strict
        Refuse a file with a line that is not readable (a corrupt sentence) rather than skip it.

    Raises
    ------
    AisFileError
        The file cannot be read, holds no AIS position at all, or (``strict``) has a corrupt line.
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise AisFileError(f"{p}: cannot read the AIS file ({exc.strerror or exc})") from None
    if b"\x00" in data[:4096] and not data.strip(b"\x00").startswith((b"!", b"$", b"\\")):
        raise AisFileError(f"{p}: not a text file of AIVDM sentences")
    out = decode_lines(data.splitlines())
    if strict and out.problems:
        line, why = out.problems[0]
        more = f" (and {len(out.problems) - 1} more lines)" if len(out.problems) > 1 else ""
        raise AisFileError(f"{p} line {line}: {why}{more}")
    if not out.reports:
        raise AisFileError(f"{p}: no AIS position reports in {out.sentences} AIS sentences "
                           f"({out.empty} empty, {out.other_nmea} other NMEA)")
    return out


def encode_position(report: PositionReport, channel: str = "A") -> list[str]:
    """AIVDM sentences of a Class A position report (type 1), as a transponder sends them (for tests and demos)."""
    from pyais.encode import encode_dict

    data: dict[str, Any] = {"type": 1, "mmsi": report.mmsi, "lat": report.lat_deg, "lon": report.lon_deg,
            "speed": (report.sog_mps or 0.0) / KNOT_MPS, "course": report.cog_deg if report.cog_deg is not None else 360.0,
            "heading": round(report.heading_deg) if report.heading_deg is not None else 511, "status": 0}
    return list(encode_dict(data, talker_id="AI", sentence_type="VDM", radio_channel=channel))


def encode_static(static: StaticData, channel: str = "A") -> list[str]:
    """AIVDM sentences of a type 5 static and voyage report (two sentences)."""
    from pyais.encode import encode_dict

    length = int(static.length_m or 0)
    data: dict[str, Any] = {"type": 5, "mmsi": static.mmsi, "shipname": static.name, "ship_type": static.ship_type or 0,
            "to_bow": length // 2, "to_stern": length - length // 2, "callsign": static.callsign}
    return list(encode_dict(data, talker_id="AI", sentence_type="VDM", radio_channel=channel))
