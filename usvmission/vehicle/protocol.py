"""
The MAVLink mission protocol, ground-station side: upload, download, clear.

No I/O of its own: it is driven through a :class:`MissionPort` (send a message,
receive one with a timeout) and a clock, so it is tested with a fake link and a
fake clock, as MAVSDK tests its transfer client.

What it does about real vehicles (see ``mavlink-facts.md`` sections 1, 2, 7):

* answers MISSION_REQUEST (40, what ArduPilot sends) and MISSION_REQUEST_INT
  (51) alike, with MISSION_ITEM_INT, by the requested seq, whatever the order
  or repetition;
* every retry timer runs from the message sent and is stopped only by the reply
  it waits for (right message, mission type and seq): unrelated traffic
  (MISSION_CURRENT, STATUSTEXT, telemetry, duplicates, late replies to earlier
  requests) never extends it, so a lost request is always re-sent in time
  (``mavlink-facts.md`` 7.1: ArduPilot's streams kept a lost request unsent for 40 s);
* the per-message timeout adapts to the measured round trip (as TCP's: smoothed
  RTT + 4 x its deviation, Karn's rule, bounded) and backs off on each retry, so
  one default serves a clean loopback and a 20 % lossy radio;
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
        Per-message timeout; 0 (the default) adapts it to the measured round
        trip between ``min_timeout_s`` (0.1 s) and ``max_timeout_s`` (2 s), backing off by
        ``backoff`` on each retry of one message. A fixed value is used as given.
    retries
        Re-sends of one message before giving up.
    deadline_s
        Overall limit for one transfer; 0 scales it with the item count.
    window
        Item requests kept outstanding during a download (1: strictly in
        order, which MAVSDK's vehicle side requires; ArduPilot serves any order).
    restarts
        Times an upload starts again from MISSION_COUNT when the vehicle
        abandons it mid-transfer (its own retries ran out).
    listing_timeout_s
        Least wait for MISSION_COUNT after MISSION_REQUEST_LIST: each listing
        request opens a new transfer on MAVSDK's vehicle side (one at a time,
        queued), which re-sends its count every 0.5 s by itself.
    reopen_after_s
        Time without progress before a stalled download is opened again:
        longer than MAVSDK's vehicle side keeps an idle transfer (~2.5 s).
    reason_wait_s
        How long to keep listening after an error ACK for the STATUSTEXT that
        gives the vehicle's reason (ArduPilot sends it just after the ACK).
    """

    timeout_s: float = 0.0
    retries: int = 10
    deadline_s: float = 0.0
    window: int = 1
    restarts: int = 3
    min_timeout_s: float = 0.1
    max_timeout_s: float = 2.0
    initial_timeout_s: float = 1.0
    backoff: float = 1.5
    listing_timeout_s: float = 1.0
    reopen_after_s: float = 3.0
    reason_wait_s: float = 0.3

    def __post_init__(self) -> None:
        if self.timeout_s < 0 or self.retries < 0 or self.deadline_s < 0 or self.window < 1 or self.restarts < 0:
            raise ValueError("timeouts, retries and restarts must be >= 0 and the window >= 1")

    def deadline_for(self, count: int) -> float:
        """Overall deadline of a transfer of ``count`` items."""
        if self.deadline_s > 0:
            return self.deadline_s
        per_message = self.timeout_s or self.max_timeout_s
        return (self.restarts + 1) * (self.retries + 1) * per_message + 1.0 * count + 10.0


class RoundTrip:
    """
    The per-message timeout, adapted to the round trips measured on one link (RFC 6298's estimator).

    Only replies to messages sent once are sampled (Karn's rule), so a retry never
    shortens the timeout by matching a reply to the wrong send.
    """

    def __init__(self, params: TransferParams) -> None:
        self.params = params
        self.srtt_s: float | None = None
        self.rttvar_s = 0.0
        self.samples = 0

    def sample(self, rtt_s: float) -> None:
        """One measured round trip."""
        self.samples += 1
        if self.srtt_s is None:
            self.srtt_s, self.rttvar_s = rtt_s, rtt_s / 2
        else:
            self.rttvar_s = 0.75 * self.rttvar_s + 0.25 * abs(self.srtt_s - rtt_s)
            self.srtt_s = 0.875 * self.srtt_s + 0.125 * rtt_s

    def timeout(self, tries: int = 0) -> float:
        """Timeout of a message already re-sent ``tries`` times."""
        p = self.params
        if p.timeout_s > 0:
            return p.timeout_s
        base = p.initial_timeout_s if self.srtt_s is None else self.srtt_s + 4 * self.rttvar_s
        return min(p.max_timeout_s, max(p.min_timeout_s, base) * p.backoff ** tries)


RECOVERABLE = (MissionResult.INVALID_SEQUENCE, MissionResult.DENIED)
#: ERROR ACKs a download passes over: ArduPilot answers every item that arrives when no upload is open (a late
#: duplicate of the upload just finished, on a lossy link) with ERROR, and it reaches the read-back that follows.
STRAY_ERRORS = 3
Clock = Callable[[], float]
Progress = Callable[[int, int], None]


class _Awaiting:
    """The retry timer of one message: started when it is sent, stopped only by its reply."""

    def __init__(self, clock: Clock, rtt: RoundTrip) -> None:
        self.clock = clock
        self.rtt = rtt
        self.sent_at = clock()
        self.tries = 0
        self.floor_s = 0.0  # a wait no shorter than this, whatever the round trip

    def sent(self, retry: bool) -> None:
        """The awaited message went out (again, when ``retry``)."""
        self.tries = self.tries + 1 if retry else 0
        self.sent_at = self.clock()

    def answered(self) -> None:
        """Its reply came: sample the round trip if it was sent only once."""
        if self.tries == 0:
            self.rtt.sample(self.clock() - self.sent_at)

    def due(self) -> float:
        """When it must be re-sent."""
        return self.sent_at + max(self.floor_s, self.rtt.timeout(self.tries))


def _receive(port: MissionPort, clock: Clock, wait: _Awaiting, end: float) -> tuple[Message | None, bool]:
    """The next message before the retry timer or the deadline runs out; (msg, timer expired)."""
    now = clock()
    until = min(wait.due(), end)
    if now >= until:
        return None, True
    return port.receive(until - now), False


def _is_error_ack(msg: Message, mission_type: MissionType) -> bool:
    """An ACK that ends a download: not ACCEPTED (a late duplicate of an upload's ACK) nor recoverable."""
    return (isinstance(msg, MissionAck) and msg.mission_type == mission_type
            and msg.result != MissionResult.ACCEPTED and msg.result not in RECOVERABLE)


#: STATUSTEXT severities that can carry a vehicle's reason for refusing (EMERGENCY .. WARNING).
REASON_SEVERITY = 4


def _status_detail(texts: list[StatusText]) -> str:
    """
    The vehicle's reason among its texts: warnings and worse only (its INFO chatter is unrelated), and not the
    periodic arming checks ("PreArm: ...").
    """
    reasons = [t.text for t in texts if t.severity <= REASON_SEVERITY and not t.text.startswith("PreArm")]
    return "; ".join(dict.fromkeys(reasons[-3:]))


def _reason_after_ack(port: MissionPort, clock: Clock, before: list[StatusText], wait_s: float) -> str:
    """
    The vehicle's reason for a failed ACK: ArduPilot sends it about 2 ms *after* the ACK ("Fence exceeds
    storage size"), so listen ``wait_s`` more; texts that came before the ACK count only when none came after.
    """
    after: list[StatusText] = []
    end = clock() + wait_s
    while (left := end - clock()) > 0:
        msg = port.receive(left)
        if isinstance(msg, StatusText):
            after.append(msg)
    return _status_detail(after) or _status_detail(before[-5:])


def upload(
    port: MissionPort,
    items: tuple[MissionItem, ...],
    mission_type: MissionType,
    params: TransferParams = TransferParams(),
    clock: Clock = time.monotonic,
    progress: Progress | None = None,
    rtt: RoundTrip | None = None,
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
    rtt = rtt or RoundTrip(params)
    end = clock() + params.deadline_for(n)
    port.send(MissionCount(n, mission_type))
    wait = _Awaiting(clock, rtt)
    last_sent = -1  # the item answering the vehicle's newest request; -1: waiting for the first request
    last_req = -1
    highest = -1
    restarts = 0
    texts: list[StatusText] = []
    stage = f"MISSION_COUNT ({kind}, {n} items)"
    while True:
        if clock() >= end:
            raise LinkTimeout(f"{stage} (deadline)", wait.tries)
        msg, expired = _receive(port, clock, wait, end)
        if expired:
            if clock() >= end:
                continue
            if wait.tries >= params.retries:
                if n > 0 and highest == n - 1:
                    return False
                if last_sent < 0 or restarts >= params.restarts:
                    raise LinkTimeout(stage, params.retries)
                restarts += 1  # the vehicle gave up on this transfer: start it again
                last_sent = last_req = highest = -1
                port.send(MissionCount(n, mission_type))
                wait.sent(retry=False)
                stage = f"MISSION_COUNT ({kind}, {n} items)"
                continue
            port.send(MissionCount(n, mission_type) if last_sent < 0 else MissionItemMsg(items[last_sent]))
            wait.sent(retry=True)
            continue
        if msg is None:
            continue
        if isinstance(msg, StatusText):
            texts.append(msg)
        elif isinstance(msg, MissionRequest) and msg.mission_type == mission_type:
            seq = msg.seq
            if not 0 <= seq < n:
                continue
            port.send(MissionItemMsg(items[seq]))
            fresh = seq > highest or seq == last_req + 1
            last_req = seq
            if not fresh:
                continue  # a duplicate or late request: answered, but it is not the reply we wait for
            wait.answered()
            wait.sent(retry=False)
            last_sent = seq
            if seq > highest:
                highest = seq
                if progress:
                    progress(highest + 1, n)
            stage = f"MISSION_REQUEST seq={seq + 1} ({kind})" if seq + 1 < n else f"MISSION_ACK ({kind})"
        elif isinstance(msg, MissionAck) and msg.mission_type == mission_type:
            if msg.result == MissionResult.ACCEPTED:
                if n == 0 or highest == n - 1:
                    if n == 0:
                        wait.answered()
                    return True
            elif msg.result == MissionResult.OPERATION_CANCELLED and highest < n - 1 and restarts < params.restarts:
                restarts += 1  # the vehicle ended the transfer midway (seen on a lossy link): start it again
                last_sent = last_req = highest = -1
                port.send(MissionCount(n, mission_type))
                wait.sent(retry=False)
                stage = f"MISSION_COUNT ({kind}, {n} items)"
            elif msg.result not in RECOVERABLE:
                reason = _reason_after_ack(port, clock, texts, params.reason_wait_s)
                if msg.result == MissionResult.ERROR and n > 0 and highest == n - 1 and not reason:
                    # ArduPilot answers an item that arrives when no upload is open (a re-send of the last item
                    # whose ACCEPTED was lost, or a duplicate) with ERROR: only the read-back can tell
                    return False
                raise MissionRejected(msg.result.name, f"{kind} upload", reason)


def download(
    port: MissionPort,
    mission_type: MissionType,
    params: TransferParams = TransferParams(),
    clock: Clock = time.monotonic,
    progress: Progress | None = None,
    rtt: RoundTrip | None = None,
) -> tuple[MissionItem, ...]:
    """
    Download the vehicle's items of one type.

    Items are asked for in order, ``params.window`` at a time, from a cursor.
    A download that stalls (three timeouts in a row, and ``reopen_after_s``
    without progress) is opened again from
    MISSION_REQUEST_LIST, its MISSION_COUNT awaited, and the cursor set back
    to 0: MAVSDK's vehicle side ignores a request that skips ahead of its next
    item and drops a download left idle for about 2.5 s; ArduPilot serves any
    order, so the restart costs it only the repeated items.

    Raises
    ------
    LinkTimeout, MissionRejected
    """
    kind = mission_type.name.lower()
    rtt = rtt or RoundTrip(params)
    end = clock() + params.deadline_for(0)
    port.send(MissionRequestList(mission_type))
    wait = _Awaiting(clock, rtt)
    wait.floor_s = params.listing_timeout_s
    progress_at = clock()
    count = -1
    listing = True  # waiting for MISSION_COUNT
    got: dict[int, MissionItem] = {}
    cursor = 0  # the next item to ask for, in order
    asked: list[int] = []
    texts: list[StatusText] = []
    timeouts = 0
    stray_errors = 0

    def ask() -> None:
        asked.clear()
        for seq in range(cursor, min(count, cursor + max(1, params.window))):
            asked.append(seq)
            port.send(MissionRequest(seq, mission_type))

    def stage() -> str:
        if listing:
            return f"MISSION_COUNT ({kind})"
        return f"MISSION_ITEM seq={cursor} ({kind})"

    while listing or len(got) < count:
        if clock() >= end:
            raise LinkTimeout(f"{stage()} (deadline)", wait.tries)
        msg, expired = _receive(port, clock, wait, end)
        if expired:
            if clock() >= end:
                continue
            if wait.tries >= params.retries:
                raise LinkTimeout(stage(), params.retries)
            timeouts += 1
            if not listing and timeouts >= 3 and clock() - progress_at >= params.reopen_after_s:
                listing = True  # open the listing again
                timeouts = 0
                wait.floor_s = params.listing_timeout_s
            if listing:
                port.send(MissionRequestList(mission_type))
            else:
                ask()
            wait.sent(retry=True)
        elif isinstance(msg, StatusText):
            texts.append(msg)
        elif listing and isinstance(msg, MissionCount) and msg.mission_type == mission_type:
            wait.answered()
            wait.floor_s = 0.0
            progress_at = clock()
            if msg.count != count:
                got.clear()
                count = msg.count
                end = max(end, clock() + params.deadline_for(count))
            listing = False
            cursor = 0
            if count:
                ask()
            wait.sent(retry=False)
        elif (not listing and isinstance(msg, MissionItemMsg) and msg.item.mission_type == mission_type
              and 0 <= msg.item.seq < count):
            seq = msg.item.seq
            got.setdefault(seq, msg.item)
            if progress:
                progress(len(got), count)
            if seq in asked and all(s in got for s in asked) and asked[-1] + 1 > cursor:
                cursor = asked[-1] + 1
                wait.answered()
                timeouts = 0
                progress_at = clock()
                if cursor < count and len(got) < count:
                    ask()
                wait.sent(retry=False)
        elif (isinstance(msg, MissionAck) and msg.result == MissionResult.ERROR and msg.mission_type == mission_type
              and stray_errors < STRAY_ERRORS):
            stray_errors += 1  # ArduPilot's answer to a late duplicate of an uploaded item: the timer re-asks
        elif msg is not None and _is_error_ack(msg, mission_type):
            where = f"{kind} download" if listing else f"{kind} download seq={cursor}"
            reason = _reason_after_ack(port, clock, texts, params.reason_wait_s)
            raise MissionRejected(msg.result.name, where, reason)  # type: ignore[union-attr]
    port.send(MissionAck(MissionResult.ACCEPTED, mission_type))
    return tuple(got[seq] for seq in range(count))


def clear(port: MissionPort, mission_type: MissionType, params: TransferParams = TransferParams(),
          clock: Clock = time.monotonic, rtt: RoundTrip | None = None) -> None:
    """Clear one mission type (ArduPilot answers UNSUPPORTED for ALL: clear types one at a time)."""
    rtt = rtt or RoundTrip(params)
    stage = f"MISSION_ACK to MISSION_CLEAR_ALL ({mission_type.name.lower()})"
    end = clock() + params.deadline_for(0)
    port.send(MissionClearAll(mission_type))
    wait = _Awaiting(clock, rtt)
    while True:
        if clock() >= end:
            raise LinkTimeout(stage, wait.tries)
        msg, expired = _receive(port, clock, wait, end)
        if expired:
            if clock() >= end:
                continue
            if wait.tries >= params.retries:
                raise LinkTimeout(stage, params.retries)
            port.send(MissionClearAll(mission_type))
            wait.sent(retry=True)
        elif isinstance(msg, MissionAck) and msg.mission_type == mission_type:
            if msg.result == MissionResult.ACCEPTED:
                return
            raise MissionRejected(msg.result.name, f"clear {mission_type.name.lower()}")
