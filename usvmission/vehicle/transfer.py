"""
Mission transfer: check a mission, upload it (fence, mission, rally), read it back and compare.

ArduPilot truncates its stored mission as soon as an upload starts, so a failed
or mismatched upload is reported as such and says the stored mission may now be
partial.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Protocol

from usvmission.errors import (
    LinkError,
    LinkLost,
    LinkTimeout,
    MissionRejected,
    MissionVerifyError,
    VehicleSilent,
)
from usvmission.mission.items import Mission, MissionItem
from usvmission.mission.mavenums import MissionType
from usvmission.vehicle.preflight import VehicleLimits, preflight
from usvmission.vehicle.protocol import (
    MissionPort,
    RoundTrip,
    TransferParams,
    download,
    upload,
)
from usvmission.vehicle.verify import compare

Progress = Callable[[str, int, int], None]


@dataclass(frozen=True)
class UploadReport:
    """What went up and what came back, and the round trip measured on the way."""

    counts: dict[str, int]
    verified: bool
    acked: dict[str, bool]
    rtt_s: float | None = None


def _partial(exc: LinkError, kind: str) -> LinkError:
    note = " - the vehicle's stored mission may now be partial" if kind == "mission" else ""
    if isinstance(exc, LinkTimeout):
        err: LinkError = LinkTimeout(exc.stage + note, exc.retries)
    elif isinstance(exc, MissionRejected):
        err = MissionRejected(exc.result, exc.stage + note, exc.detail)
    else:
        err = LinkError(str(exc) + note)
    return err


class Readiness(Protocol):
    """How the transfer learns whether the vehicle has finished starting up (a link's heartbeat state)."""

    def wait_ready(self, timeout_s: float = 30.0) -> bool:
        """Wait until the heartbeat leaves BOOT/CALIBRATING; True if it had to wait."""

    def not_ready_since(self, t_s: float) -> bool:
        """Whether the vehicle said it was not ready at or after monotonic time ``t_s``."""

    def silent_for_s(self) -> float:
        """Seconds since anything at all was heard from the vehicle."""

    def last_text(self) -> str:
        """The vehicle's latest STATUSTEXT."""


#: A vehicle that sent nothing at all (not even a heartbeat, normally 1 Hz) for this long has gone.
SILENT_AFTER_S = 3.0


def _timed_out(exc: LinkTimeout, kind: str, what: str, readiness: Readiness | None) -> LinkError:
    """A timeout, told apart from a vehicle that went silent altogether (rebooted or died)."""
    if readiness is not None and (silent := readiness.silent_for_s()) >= SILENT_AFTER_S:
        note = " - the vehicle's stored mission may now be partial" if kind == "mission" else ""
        if kind == "fence":
            note = " - ArduPilot stores a fence only when complete, so it holds its old fence or none"
        return VehicleSilent(f"the {kind} {what}{note}", silent, readiness.last_text())
    return _partial(exc, kind)


def upload_and_verify(
    port: MissionPort,
    mission: Mission,
    fence: bool = True,
    rally: bool = True,
    params: TransferParams = TransferParams(),
    progress: Progress | None = None,
    limits: VehicleLimits = VehicleLimits(),
    readiness: Readiness | None = None,
    ready_timeout_s: float = 30.0,
) -> UploadReport:
    """
    Check, upload fence, mission and rally, then download each and compare item by item.

    Nothing is sent unless every item passes the pre-flight checks and every list fits
    ``limits``, so a refused mission leaves the vehicle's mission as it was. The fence
    goes first: ArduPilot stores a fence only when it is complete, so a fence the vehicle
    has no room for is refused before the (non-atomic) mission upload begins. Before the
    first message the transfer waits (bounded) until the vehicle is ready, and a NO_SPACE
    that came while the vehicle still said BOOT/CALIBRATING is retried once it is ready.

    Raises
    ------
    InvalidItemError, MissionLimitError
        Refused before sending anything.
    LinkTimeout, MissionRejected
        The transfer failed (the stored mission may be partial).
    MissionVerifyError
        The read-back differs beyond the vehicle's documented normalisation.
    """
    preflight(mission, limits, fence, rally)
    if readiness is not None:
        readiness.wait_ready(ready_timeout_s)
    parts = _parts(mission, fence, rally)
    rtt = RoundTrip(params)
    counts: dict[str, int] = {}
    acked: dict[str, bool] = {}
    sent = [0]  # items of the current list the vehicle has asked for so far

    def counted(kind: str, done: int, total: int) -> None:
        sent[0] = done
        if progress:
            progress(f"upload {kind}", done, total)

    for mtype, items in parts:
        kind = mtype.name.lower()
        sent[0] = 0
        for attempt in (0, 1):
            started = time.monotonic()
            try:
                acked[kind] = upload(port, items, mtype, params, progress=functools.partial(counted, kind), rtt=rtt)
                break
            except LinkLost as exc:
                raise exc.during(f"during the {kind} upload, after {sent[0]} of {len(items)} items were sent"
                                 f"{_lost_note(kind, counts)}") from None
            except MissionRejected as exc:
                booting = readiness is not None and readiness.not_ready_since(started - 2.0)
                if exc.result == "NO_SPACE" and booting and attempt == 0:
                    readiness.wait_ready(ready_timeout_s)  # type: ignore[union-attr]
                    continue
                raise _refused(exc, kind, mtype, len(items), limits, counts) from None
            except LinkTimeout as exc:
                raise _timed_out(exc, kind, "upload", readiness) from None
        _read_back(port, mission, mtype, items, params, rtt, readiness)
        counts[kind] = len(items)
    return UploadReport(counts, True, acked, rtt.srtt_s)


def _parts(mission: Mission, fence: bool, rally: bool) -> list[tuple[MissionType, tuple[MissionItem, ...]]]:
    """The lists to send, fence first (ArduPilot stores it atomically), then mission, then rally."""
    parts: list[tuple[MissionType, tuple[MissionItem, ...]]] = []
    if fence:
        parts.append((MissionType.FENCE, mission.fence))
    parts.append((MissionType.MISSION, mission.items))
    if rally:
        parts.append((MissionType.RALLY, mission.rally))
    return parts


def _read_back(port: MissionPort, mission: Mission, mtype: MissionType, items: tuple[MissionItem, ...],
               params: TransferParams, rtt: RoundTrip, readiness: Readiness | None = None) -> None:
    kind = mtype.name.lower()
    try:
        got = download(port, mtype, params, rtt=rtt)
    except LinkLost as exc:
        raise exc.during(f"while reading the {kind} back after uploading it") from None
    except LinkTimeout as exc:
        raise _timed_out(exc, kind, "read-back", readiness) from None
    except MissionRejected as exc:
        raise _partial(exc, kind) from None
    diffs = compare(items, got, mtype, home_at_zero=mission.dialect == "ardupilot")
    if diffs:
        more = f" (+{len(diffs) - 1} more)" if len(diffs) > 1 else ""
        note = "; the vehicle's stored mission may now be partial" if kind == "mission" else ""
        raise MissionVerifyError(f"{kind} read-back differs: {diffs[0]}{more}{note}")


def verify_stored(port: MissionPort, mission: Mission, fence: bool = True, rally: bool = True,
                  params: TransferParams = TransferParams()) -> UploadReport:
    """
    Read the vehicle's lists back and compare them with ``mission`` (after an upload by another tool).

    Raises
    ------
    LinkTimeout, MissionRejected, MissionVerifyError
    """
    rtt = RoundTrip(params)
    counts: dict[str, int] = {}
    for mtype, items in _parts(mission, fence, rally):
        _read_back(port, mission, mtype, items, params, rtt)
        counts[mtype.name.lower()] = len(items)
    return UploadReport(counts, True, {}, rtt.srtt_s)


def _lost_note(kind: str, done: dict[str, int]) -> str:
    """What the vehicle now holds after a transfer of ``kind`` broke off (``done``: the lists already sent)."""
    if kind == "mission":
        return " (its stored mission is now partial: upload it again)"
    if kind == "fence":
        return " (ArduPilot stores a fence only when complete: it keeps its old fence, and its mission was not touched)"
    return ""


def _refused(exc: MissionRejected, kind: str, mtype: MissionType, n: int, limits: VehicleLimits,
             done: dict[str, int]) -> LinkError:
    """A NACK, with the limit the vehicle stated (if it did) and what it now holds."""
    learned = limits.learned(mtype, exc.detail.split("; ") if exc.detail else [])
    stage = exc.stage
    if learned != limits:
        stage += f" (this vehicle stores at most {learned.of(mtype)} {kind} items, {n} were sent)"
    if kind == "mission":
        stage += " - the vehicle's stored mission may now be partial"
    elif not done:
        stage += " - nothing else was sent, the vehicle keeps its current mission"
    return MissionRejected(exc.result, stage, exc.detail)


def mission_from_download(mission: tuple[MissionItem, ...], fence: tuple[MissionItem, ...],
                          rally: tuple[MissionItem, ...]) -> Mission:
    """A Mission from downloaded items (ArduPilot: item 0 is home)."""
    lat, lon = (mission[0].lat_deg, mission[0].lon_deg) if mission else (0.0, 0.0)
    items = tuple(replace(it, seq=k) for k, it in enumerate(mission))
    return Mission(lat, lon, items, fence, rally)
