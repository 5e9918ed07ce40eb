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

from .errors import LinkTimeout, MissionRejected
from .mavenums import MissionResult, MissionType
from .mission import MissionItem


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
    """

    timeout_s: float = 1.5
    retries: int = 5
    deadline_s: float = 0.0

    def deadline_for(self, count: int) -> float:
        """Overall deadline of a transfer of ``count`` items."""
        if self.deadline_s > 0:
            return self.deadline_s
        return (self.retries + 1) * self.timeout_s * 2 + 0.5 * count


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


def _status_detail(texts: list[str]) -> str:
    return "; ".join(texts[-2:])


def upload(
    port: MissionPort,
    items: tuple[MissionItem, ...],
    mission_type: MissionType,
    params: TransferParams = TransferParams(),
    clock: Clock = time.monotonic,
    progress: Progress | None = None,
) -> None:
    """
    Upload ``items`` of one mission type.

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
    texts: list[str] = []
    stage = f"MISSION_COUNT ({kind}, {n} items)"
    while True:
        if timer.expired():
            raise LinkTimeout(f"{stage} (deadline)", retries)
        msg = port.receive(timer.remaining(params.timeout_s))
        if msg is None:
            retries += 1
            if retries > params.retries:
                raise LinkTimeout(stage, params.retries)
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
                    return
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
        elif isinstance(msg, MissionAck) and msg.mission_type == mission_type and msg.result not in RECOVERABLE:
            raise MissionRejected(msg.result.name, f"{kind} download", _status_detail(texts))
    timer = _Timer(clock, params.deadline_for(count), f"{kind} download")
    got: list[MissionItem] = []
    for seq in range(count):
        port.send(MissionRequest(seq, mission_type))
        retries = 0
        while True:
            if timer.expired():
                raise LinkTimeout(f"MISSION_ITEM seq={seq} ({kind}) (deadline)", retries)
            msg = port.receive(timer.remaining(params.timeout_s))
            if msg is None:
                retries += 1
                if retries > params.retries:
                    raise LinkTimeout(f"MISSION_ITEM seq={seq} ({kind})", params.retries)
                port.send(MissionRequest(seq, mission_type))
            elif isinstance(msg, MissionItemMsg) and msg.item.seq == seq and msg.item.mission_type == mission_type:
                got.append(msg.item)
                if progress:
                    progress(seq + 1, count)
                break
            elif isinstance(msg, MissionAck) and msg.mission_type == mission_type and msg.result not in RECOVERABLE:
                raise MissionRejected(msg.result.name, f"{kind} download seq={seq}")
    port.send(MissionAck(MissionResult.ACCEPTED, mission_type))
    return tuple(got)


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
