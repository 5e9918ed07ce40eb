"""
The MAVLink mission protocol, ground-station side: upload, download, clear.

No I/O of its own: it is driven through a :class:`MissionPort` (send a message,
receive one with a timeout) and a clock, so it is tested with a fake link and a
fake clock, as MAVSDK tests its transfer client.

What it does about real vehicles (see ``mavlink-facts.md`` sections 1, 2, 7):

* answers MISSION_REQUEST (40, what ArduPilot sends) and MISSION_REQUEST_INT
  (51) alike, with MISSION_ITEM_INT, by the requested seq, whatever the order
  or repetition;
* re-sends MISSION_COUNT while nothing is requested, and the last requested
  item when the vehicle goes quiet mid-transfer (per-message timeout, retries);
* treats MISSION_ACK INVALID_SEQUENCE and DENIED as recoverable (ArduPilot
  NACKs a duplicate or early item and carries on), and any other error ACK as
  the end, reported by name;
* accepts the final ACCEPTED only after the last item went out (a stale or
  duplicated ACK does not end an upload early);
* an overall deadline bounds every transfer, so a silent vehicle never hangs it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from usvmission.errors import LinkTimeout, MissionRejected
from usvmission.mission.items import MissionItem
from usvmission.mission.mavenums import MissionResult, MissionType


@dataclass(frozen=True)
class MissionCount:
    """MISSION_COUNT."""

    count: int
    mission_type: MissionType


@dataclass(frozen=True)
class MissionRequest:
    """MISSION_REQUEST_INT (``int_variant``) or the deprecated MISSION_REQUEST."""

    seq: int
    mission_type: MissionType
    int_variant: bool = True


@dataclass(frozen=True)
class MissionItemMsg:
    """MISSION_ITEM_INT (or MISSION_ITEM, converted) carrying one item."""

    item: MissionItem


@dataclass(frozen=True)
class MissionAck:
    """MISSION_ACK."""

    result: MissionResult
    mission_type: MissionType


@dataclass(frozen=True)
class MissionRequestList:
    """MISSION_REQUEST_LIST."""

    mission_type: MissionType


@dataclass(frozen=True)
class MissionClearAll:
    """MISSION_CLEAR_ALL."""

    mission_type: MissionType


@dataclass(frozen=True)
class StatusText:
    """STATUSTEXT from the vehicle."""

    severity: int
    text: str


Message = MissionCount | MissionRequest | MissionItemMsg | MissionAck | MissionRequestList | MissionClearAll | StatusText


class MissionPort(Protocol):
    """The link as the protocol sees it."""

    def send(self, msg: Message) -> None:
        """Send one message to the target vehicle."""

    def receive(self, timeout_s: float) -> Message | None:
        """The next mission message from the vehicle, or None when ``timeout_s`` passes without one."""


@dataclass(frozen=True)
class TransferParams:
    """
    Timeouts and retries.

    Parameters
    ----------
    timeout_s
        Per-message timeout (the spec's default is 1.5 s).
    retries
        Re-sends of one message before giving up (spec: 5).
    deadline_s
        Overall limit for one transfer; 0 scales it with the item count.
    window
        Item requests kept outstanding during a download (1: strictly in
        order, which MAVSDK's vehicle side requires; ArduPilot serves any order).
    restarts
        Times an upload starts again from MISSION_COUNT when the vehicle
        abandons it mid-transfer (its own retries ran out).
    """

    timeout_s: float = 1.5
    retries: int = 5
    deadline_s: float = 0.0
    window: int = 1
    restarts: int = 3

    def deadline_for(self, count: int) -> float:
        """Overall deadline of a transfer of ``count`` items."""
        if self.deadline_s > 0:
            return self.deadline_s
        return (self.restarts + 1) * ((self.retries + 1) * self.timeout_s * 2 + 0.5 * count)


RECOVERABLE = (MissionResult.INVALID_SEQUENCE, MissionResult.DENIED)
Clock = Callable[[], float]
Progress = Callable[[int, int], None]


class _Timer:
    def __init__(self, clock: Clock, deadline_s: float, stage: str) -> None:
        self.clock = clock
        self.end = clock() + deadline_s
        self.stage = stage

    def remaining(self, cap: float) -> float:
        left = self.end - self.clock()
        return max(0.0, min(cap, left))

    def expired(self) -> bool:
        return self.clock() >= self.end


def _is_error_ack(msg: Message, mission_type: MissionType) -> bool:
    """An ACK that ends a download: not ACCEPTED (a late duplicate of an upload's ACK) nor recoverable."""
    return (isinstance(msg, MissionAck) and msg.mission_type == mission_type
            and msg.result != MissionResult.ACCEPTED and msg.result not in RECOVERABLE)


def _status_detail(texts: list[str]) -> str:
    return "; ".join(texts[-2:])


def upload(
    port: MissionPort,
    items: tuple[MissionItem, ...],
    mission_type: MissionType,
    params: TransferParams = TransferParams(),
    clock: Clock = time.monotonic,
    progress: Progress | None = None,
) -> bool:
    """
    Upload ``items`` of one mission type.

    Returns True when the vehicle ACCEPTED it, False when every item went out
    and was requested but the final ACK never came (on a lossy link it can be
    lost, and the vehicle does not repeat it): then only a read-back can tell.

    Raises
    ------
    LinkTimeout
        The vehicle stopped answering; ``stage`` names where.
    MissionRejected
        The vehicle NACKed with an unrecoverable result (NO_SPACE, UNSUPPORTED_FRAME, ...).
    """
    n = len(items)
    kind = mission_type.name.lower()
    timer = _Timer(clock, params.deadline_for(n), f"{kind} upload")
    port.send(MissionCount(n, mission_type))
    last_sent = -1
    highest = -1
    retries = 0
    restarts = 0
    texts: list[str] = []
    stage = f"MISSION_COUNT ({kind}, {n} items)"
    while True:
        if timer.expired():
            raise LinkTimeout(f"{stage} (deadline)", retries)
        msg = port.receive(timer.remaining(params.timeout_s))
        if msg is None:
            retries += 1
            if retries > params.retries:
                if n > 0 and highest == n - 1:
                    return False
                if last_sent < 0 or restarts >= params.restarts:
                    raise LinkTimeout(stage, params.retries)
                restarts += 1  # the vehicle gave up on this transfer: start it again
                retries = 0
                last_sent = -1
                highest = -1
                port.send(MissionCount(n, mission_type))
                continue
            if last_sent < 0:
                port.send(MissionCount(n, mission_type))
            else:
                port.send(MissionItemMsg(items[last_sent]))
            continue
        if isinstance(msg, StatusText):
            texts.append(msg.text)
            continue
        if isinstance(msg, MissionRequest) and msg.mission_type == mission_type:
            if not 0 <= msg.seq < n:
                continue
            port.send(MissionItemMsg(items[msg.seq]))
            last_sent = msg.seq
            if msg.seq > highest:
                highest = msg.seq
                if progress:
                    progress(highest + 1, n)
            retries = 0
            stage = f"MISSION_REQUEST seq={msg.seq + 1} ({kind})" if msg.seq + 1 < n else f"MISSION_ACK ({kind})"
            continue
        if isinstance(msg, MissionAck) and msg.mission_type == mission_type:
            if msg.result == MissionResult.ACCEPTED:
                if n == 0 or highest == n - 1:
                    return True
                continue
            if msg.result in RECOVERABLE:
                continue
            raise MissionRejected(msg.result.name, f"{kind} upload", _status_detail(texts))


def download(
    port: MissionPort,
    mission_type: MissionType,
    params: TransferParams = TransferParams(),
    clock: Clock = time.monotonic,
    progress: Progress | None = None,
) -> tuple[MissionItem, ...]:
    """
    Download the vehicle's items of one type.

    Raises
    ------
    LinkTimeout, MissionRejected
    """
    kind = mission_type.name.lower()
    timer = _Timer(clock, params.deadline_for(0), f"{kind} download")
    port.send(MissionRequestList(mission_type))
    retries = 0
    count = -1
    texts: list[str] = []
    while count < 0:
        if timer.expired():
            raise LinkTimeout(f"MISSION_COUNT ({kind}) (deadline)", retries)
        msg = port.receive(timer.remaining(params.timeout_s))
        if msg is None:
            retries += 1
            if retries > params.retries:
                raise LinkTimeout(f"MISSION_COUNT ({kind})", params.retries)
            port.send(MissionRequestList(mission_type))
        elif isinstance(msg, StatusText):
            texts.append(msg.text)
        elif isinstance(msg, MissionCount) and msg.mission_type == mission_type:
            count = msg.count
        elif _is_error_ack(msg, mission_type):
            raise MissionRejected(msg.result.name, f"{kind} download", _status_detail(texts))  # type: ignore[union-attr]
    timer = _Timer(clock, params.deadline_for(count), f"{kind} download")
    got: dict[int, MissionItem] = {}
    window = max(1, params.window)
    retries = 0
    asked: list[int] = []

    def ask() -> None:
        asked.clear()
        for seq in range(count):
            if seq not in got:
                asked.append(seq)
                port.send(MissionRequest(seq, mission_type))
                if len(asked) == window:
                    break

    if count:
        ask()
    while len(got) < count:
        missing = next(seq for seq in range(count) if seq not in got)
        if timer.expired():
            raise LinkTimeout(f"MISSION_ITEM seq={missing} ({kind}) (deadline)", retries)
        msg = port.receive(timer.remaining(params.timeout_s))
        if msg is None:
            retries += 1
            if retries > params.retries:
                raise LinkTimeout(f"MISSION_ITEM seq={missing} ({kind})", params.retries)
            # a vehicle may have dropped the download (MAVSDK's does on an out-of-order
            # request): one request at a time; every third timeout re-open the listing,
            # every sixth also start again from item 0
            window = 1
            if retries % 3 == 0:
                port.send(MissionRequestList(mission_type))
                if retries % 6 == 0:
                    got.clear()
            ask()
        elif isinstance(msg, MissionItemMsg) and msg.item.mission_type == mission_type and 0 <= msg.item.seq < count:
            if msg.item.seq not in got:
                got[msg.item.seq] = msg.item
                retries = 0
                if progress:
                    progress(len(got), count)
                if all(seq in got for seq in asked):
                    ask()
        elif _is_error_ack(msg, mission_type):
            raise MissionRejected(msg.result.name, f"{kind} download seq={missing}")  # type: ignore[union-attr]
    port.send(MissionAck(MissionResult.ACCEPTED, mission_type))
    return tuple(got[seq] for seq in range(count))


def clear(port: MissionPort, mission_type: MissionType, params: TransferParams = TransferParams(),
          clock: Clock = time.monotonic) -> None:
    """Clear one mission type (ArduPilot answers UNSUPPORTED for ALL: clear types one at a time)."""
    timer = _Timer(clock, params.deadline_for(0), "clear")
    port.send(MissionClearAll(mission_type))
    retries = 0
    while True:
        if timer.expired():
            raise LinkTimeout(f"MISSION_ACK to MISSION_CLEAR_ALL ({mission_type.name.lower()})", retries)
        msg = port.receive(timer.remaining(params.timeout_s))
        if msg is None:
            retries += 1
            if retries > params.retries:
                raise LinkTimeout(f"MISSION_ACK to MISSION_CLEAR_ALL ({mission_type.name.lower()})", params.retries)
            port.send(MissionClearAll(mission_type))
        elif isinstance(msg, MissionAck) and msg.mission_type == mission_type:
            if msg.result == MissionResult.ACCEPTED:
                return
            raise MissionRejected(msg.result.name, f"clear {mission_type.name.lower()}")
