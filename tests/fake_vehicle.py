"""A scripted vehicle-side MissionPort with a fake clock, for protocol tests without sockets."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable

from usvmission.mission.mavenums import MissionResult, MissionType
from usvmission.vehicle.protocol import (
    Message,
    MissionAck,
    MissionCount,
    MissionItemMsg,
    MissionRequest,
    MissionRequestList,
    StatusText,
)


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


class FakeVehicle:
    """
    Answers uploads like ArduPilot (MISSION_REQUEST 40, INVALID_SEQUENCE on a wrong seq) unless told otherwise.

    ``drop(msg) -> bool`` loses GCS->vehicle messages; ``script`` hooks may inject replies.
    """

    def __init__(self, clock: FakeClock, limit: int = 655, silent: bool = False,
                 drop: Callable[[Message], bool] | None = None, request_int: bool = False,
                 chatter_s: float = 0.0, chatter: Callable[[], Message] | None = None) -> None:
        self.clock = clock
        self.limit = limit
        self.silent = silent
        self.drop = drop or (lambda m: False)
        self.request_int = request_int
        self.inbox: deque[Message] = deque()
        self.sent: list[Message] = []
        self.stored: list = []
        self.expected = -1
        self.count = 0
        self.mtype = MissionType.MISSION
        self.extra: dict[int, list[Message]] = {}
        # unsolicited traffic every ``chatter_s`` while idle (ArduPilot's STATUSTEXT / MISSION_CURRENT streams)
        self.chatter_s = chatter_s
        self.chatter = chatter or (lambda: StatusText(6, "Field Elevation Set: 0m"))
        self.send_times: list[tuple[float, Message]] = []

    def send(self, msg: Message) -> None:  # GCS -> vehicle
        self.sent.append(msg)
        self.send_times.append((self.clock.t, msg))
        if self.silent or self.drop(msg):
            return
        if isinstance(msg, MissionCount):
            if msg.count > self.limit:
                self.inbox.append(StatusText(3, f"Only {self.limit} items are supported"))
                self.inbox.append(MissionAck(MissionResult.NO_SPACE, msg.mission_type))
                return
            self.count, self.mtype, self.expected, self.stored = msg.count, msg.mission_type, 0, []
            self._request(0)
        elif isinstance(msg, MissionItemMsg):
            if msg.item.seq != self.expected:
                self.inbox.append(MissionAck(MissionResult.INVALID_SEQUENCE, self.mtype))
                self._request(self.expected)
                return
            self.stored.append(msg.item)
            self.expected += 1
            for extra in self.extra.pop(self.expected, []):
                self.inbox.append(extra)
            if self.expected < self.count:
                self._request(self.expected)
            else:
                self.inbox.append(MissionAck(MissionResult.ACCEPTED, self.mtype))
        elif isinstance(msg, MissionRequestList):
            self.inbox.append(MissionCount(len(self.stored), msg.mission_type))
        elif isinstance(msg, MissionRequest):
            if 0 <= msg.seq < len(self.stored):
                self.inbox.append(MissionItemMsg(self.stored[msg.seq]))

    def _request(self, seq: int) -> None:
        self.inbox.append(MissionRequest(seq, self.mtype, int_variant=self.request_int))

    def receive(self, timeout_s: float) -> Message | None:  # vehicle -> GCS
        if self.inbox:
            self.clock.t += 0.001
            return self.inbox.popleft()
        if 0 < self.chatter_s <= timeout_s:
            self.clock.t += self.chatter_s
            return self.chatter()
        self.clock.t += timeout_s
        return None
