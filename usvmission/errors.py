"""
Exceptions raised by usvmission.

Every error the library raises on purpose derives from :class:`UsvMissionError`;
the command line catches only that root and prints one line.

::

    UsvMissionError
    ├── ChartError
    │   ├── ChartReadError          a file is missing, unreadable or not a chart
    │   ├── ChartContentError       the chart lacks the object classes we need
    │   └── OutsideChartError       a point or box is outside the chart coverage
    ├── GridError                   a hex side that is zero, negative or absurd
    ├── PlanningError
    │   ├── BlockedPointError       start/goal/task is on land, shallow or near a hazard
    │   └── NoPathError             no navigable path joins two points
    ├── TourError                   a cost matrix that cannot be toured
    ├── SpecError                   a malformed mission spec (TOML)
    ├── TideError
    │   ├── TideFileError           a tide file that is missing, malformed or not a station's harmonics
    │   ├── TideDatumError          the chart's sounding datum is not among the station's datums
    │   └── CurrentError            a current the boat cannot sail, or a place or time a current file lacks
    ├── TrafficError
    │   ├── AisFileError            a recorded AIVDM file that is unreadable, corrupt or holds no position
    │   └── AisFeedError            a live AIS source (--ais) that is malformed or cannot be opened
    ├── MissionError
    │   ├── MissionLimitError       more items than the vehicle accepts
    │   ├── InvalidItemError        an item out of range or unknown to the dialect
    │   ├── ResumeError             a mission that cannot be resumed (where it stopped unknown, another aboard)
    │   └── PlanFormatError         a malformed .plan or .waypoints file
    └── LinkError
        ├── LinkTimeout             the vehicle went silent
        ├── MissionRejected         the vehicle NACKed a transfer
        ├── MissionVerifyError      the read-back differs from what was sent
        ├── VehicleRefused          a command (mode, arm, start) was refused
        └── MonitorError            the mission stopped: timeout, disarm, mode change
"""

from __future__ import annotations


class UsvMissionError(Exception):
    """Root of every error usvmission raises on purpose."""


class InputError(UsvMissionError):
    """A command-line value that is not what the option takes (named with the option and why)."""


class ChartError(UsvMissionError):
    """A chart could not be used."""


class ChartReadError(ChartError, OSError):
    """A chart file is missing, unreadable, truncated or not a vector source."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"cannot read chart {path}: {reason}")


class ChartContentError(ChartError, ValueError):
    """A chart has none of the object classes the environment model needs."""


class OutsideChartError(ChartError, ValueError):
    """A point or a box lies outside the chart's coverage."""


class GridError(UsvMissionError, ValueError):
    """A hex grid that cannot be built (bad side length, too many cells)."""


class PlanningError(UsvMissionError):
    """A path could not be planned."""


class BlockedPointError(PlanningError, ValueError):
    """A point of the mission lies in unnavigable water."""

    def __init__(self, name: str, lat: float, lon: float, reason: str) -> None:
        self.name = name
        self.lat = lat
        self.lon = lon
        self.reason = reason
        super().__init__(f"{name} ({lat:.6f}, {lon:.6f}) is not navigable: {reason}")


class NoPathError(PlanningError):
    """No navigable path joins two points."""

    def __init__(self, start: str, goal: str, reason: str = "no navigable path") -> None:
        self.start = start
        self.goal = goal
        super().__init__(f"{goal} is unreachable from {start}: {reason}")


class TourError(UsvMissionError, ValueError):
    """A cost matrix that cannot be toured."""


class SpecError(UsvMissionError, ValueError):
    """A malformed mission spec."""


class TideError(UsvMissionError, ValueError):
    """A tide prediction that cannot be made (a departure outside the prediction's span, say)."""


class TideFileError(TideError):
    """A tide file that is missing, unreadable or malformed (named with the file and what is wrong)."""


class TideDatumError(TideError):
    """The chart's sounding datum is not among the tide station's datums (both named)."""


class CurrentError(TideError):
    """A current stronger than the boat across or against a leg, or a place or time its file does not cover."""


class TrafficError(UsvMissionError, ValueError):
    """AIS traffic that cannot be read or judged."""


class AisFileError(TrafficError):
    """A recorded AIVDM file that cannot be read, holds no position, or has a corrupt line."""


class AisFeedError(TrafficError, OSError):
    """A live AIS source that cannot be opened (``--ais``)."""


class MissionError(UsvMissionError):
    """A mission that cannot be built or read."""


class ResumeError(MissionError):
    """A mission that cannot be resumed: nothing tells where it stopped, another mission aboard, a boat out of reach."""


class AmendError(MissionError):
    """A running mission that cannot be changed as asked: an item already passed, a point on land or in a no-go
    area, a rest that the chart finds unsafe."""


class MissionLimitError(MissionError, ValueError):
    """The mission has more items than the vehicle accepts."""


class FenceError(MissionError, ValueError):
    """No geofence within the vehicle's storage keeps the charted land out of the area it allows."""


class InvalidItemError(MissionError, ValueError):
    """A mission item no vehicle should be sent: a position out of range, a frame or command the dialect lacks."""

    def __init__(self, kind: str, seq: int, reason: str) -> None:
        self.kind = kind
        self.seq = seq
        self.reason = reason
        super().__init__(f"{kind} item {seq}: {reason}")


#: A ``found`` value meaning "the key is not there".
MISSING = object()


def describe_value(found: object) -> str:
    """A value found in a file, in a reader's words (JSON spelling, short)."""
    if found is MISSING:
        return "missing"
    if found is None:
        return "null"
    if isinstance(found, bool):
        return "true" if found else "false"
    if isinstance(found, str):
        return repr(found[:60])
    if isinstance(found, (int, float)):
        return f"{found:g}" if isinstance(found, float) else str(found)
    if isinstance(found, dict):
        return "an object"
    if isinstance(found, (list, tuple)):
        inner = ", ".join(describe_value(v) for v in list(found)[:4])
        return f"[{inner}{', ...' if len(found) > 4 else ''}]"
    return str(found)[:60]


class PlanFormatError(MissionError, ValueError):
    """A malformed .plan, .waypoints or .param file."""

    def __init__(self, path: str, key: str, found: object, supported: str) -> None:
        self.path = path
        self.key = key
        self.found = found
        self.supported = supported
        super().__init__(f"{path}: {key} is {describe_value(found)}; expected {supported}")


class LinkError(UsvMissionError, OSError):
    """Talking to the vehicle failed."""


class LinkTimeout(LinkError, TimeoutError):
    """The vehicle did not answer in time."""

    def __init__(self, stage: str, retries: int) -> None:
        self.stage = stage
        self.retries = retries
        tries = "with no retry" if retries == 0 else f"after {retries} {'retry' if retries == 1 else 'retries'}"
        super().__init__(f"no answer from the vehicle at {stage} {tries}")


class VehicleSilent(LinkTimeout):
    """The vehicle stopped sending anything at all (not even heartbeats): it rebooted, crashed or lost power."""

    def __init__(self, stage: str, silent_s: float, last_text: str = "") -> None:
        self.stage = stage
        self.retries = 0
        self.silent_s = silent_s
        self.last_text = last_text
        said = f"; its last message: {last_text!r}" if last_text else ""
        LinkError.__init__(self, f"the vehicle stopped answering during {stage}: nothing heard from it for "
                                 f"{silent_s:.0f} s, not even a heartbeat (it rebooted, crashed or lost power){said}")


class LinkLost(LinkError):
    """
    The connection itself broke: the vehicle closed or reset it (its process died or rebooted), or the device
    went away. ``reason`` says how, ``stage`` what was under way (``during the mission upload, after 312 of
    655 items were sent``).
    """

    def __init__(self, url: str, reason: str, stage: str = "") -> None:
        self.url = url
        self.reason = reason
        self.stage = stage
        during = f" {stage}" if stage else ""
        super().__init__(f"the link to {url} was lost{during}: {reason}")

    def during(self, stage: str) -> LinkLost:
        """The same loss, saying what was under way (kept if already said)."""
        return self if self.stage else LinkLost(self.url, self.reason, stage)


class VehicleAmbiguous(LinkError):
    """More than one vehicle answers on the link and none was named: which one a command reached is not known."""

    def __init__(self, url: str, systems: list[int], reached: int, stage: str = "") -> None:
        self.url = url
        self.systems = systems
        self.reached = reached
        ids = ", ".join(str(s) for s in systems)
        done = f" ({stage} went to system {reached})" if stage else ""
        super().__init__(f"vehicles of system ids {ids} all answer on {url}{done}: name the one meant with "
                         f"--sysid (its SYSID_THISMAV)")


class MissionRejected(LinkError):
    """The vehicle NACKed a mission transfer."""

    def __init__(self, result: str, stage: str, detail: str = "") -> None:
        self.result = result
        self.detail = detail
        self.stage = stage
        extra = f" ({detail})" if detail else ""
        super().__init__(f"vehicle rejected {stage}: {result}{extra}")


class MissionVerifyError(LinkError):
    """The mission read back from the vehicle differs from the one uploaded."""


class VehicleRefused(LinkError):
    """The vehicle refused a command; carries its COMMAND_ACK result and STATUSTEXT."""

    def __init__(self, command: str, result: str, texts: list[str]) -> None:
        self.command = command
        self.result = result
        self.texts = texts
        said = f": {texts[-1]}" if texts else ""
        super().__init__(f"vehicle refused {command} ({result}){said}")


class StartRefused(LinkError):
    """``start`` would not send the boat: no mission, another mission, or an unchecked leg from where it is."""


class MonitorError(LinkError):
    """
    The mission did not complete: not progressing, aground, disarmed, out of AUTO, rebooted, silent. ``fault``
    names which (a :class:`usvmission.vehicle.watch.Fault`, or None where no watch judged it).
    """

    def __init__(self, message: str, fault: object = None) -> None:
        self.fault = fault
        super().__init__(message)
