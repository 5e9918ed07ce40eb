"""
Watching a mission: a state machine over the vehicle's events, with no I/O and an injectable clock.

``monitor_mission`` (:mod:`usvmission.vehicle.operations`) reads the link and feeds each message here as an
event (:class:`Heartbeat`, :class:`Position`, :class:`Current`, :class:`Reached`, :class:`Text`) and what
happens to the link itself (:class:`Lost`, :class:`Back`, :class:`Quiet`). The watch moves between a few
phases (waiting for the mission to start, running, rebooted, complete) and every fault is a named transition
ending in a :class:`~usvmission.errors.MonitorError` carrying its :class:`Fault`: so each
fault has a test of its own against a scripted event stream, and the real-SITL tests confirm the same
transitions. Things to say once and go on (a reboot, a link lost and back) come out of :meth:`MissionWatch.feed`
as notes.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum

from usvmission.errors import MonitorError
from usvmission.mission.mavenums import MissionState, RoverMode

#: Least wall time before a mission counts as not started: at a high SITL speed-up (2000x) the vehicle's states
#: arrive about every 200 of its seconds, so its clock alone would call a running mission not started.
NOT_STARTED_WALL_S = 3.0
_LOITER = re.compile(r"Loiter for (\d+) seconds")
_AGROUND = re.compile(r"aground", re.IGNORECASE)
_LATLON = re.compile(r"(-?\d+\.\d+)\s*,\s*(-?\d+\.\d+)")


class Fault(Enum):
    """Why a watched mission ended without completing."""

    NOT_STARTED = "not started"
    NOT_ARMED = "not armed"
    STALE_COMPLETE = "previous mission still complete"
    STALLED = "not progressing"
    SLOW_LEG = "leg too slow"
    FENCE = "held at the fence"
    AGROUND = "aground"
    DISARMED = "disarmed"
    LEFT_AUTO = "left AUTO"
    REBOOTED = "rebooted"
    SILENT = "silent"
    LINK_LOST = "link lost"


def verdict(fault: Fault, message: str) -> MonitorError:
    """The mission ended without completing, ``fault`` the way it did."""
    return MonitorError(message, fault)


# ------------------------------------------------------------------ events
@dataclass(frozen=True)
class Heartbeat:
    """The autopilot's HEARTBEAT: armed, its custom mode, and whether it says it is starting up."""

    armed: bool
    mode: int
    booting: bool


@dataclass(frozen=True)
class Position:
    """GLOBAL_POSITION_INT: the vehicle's clock since boot, where it is, and its speed over the ground (NaN: not
    said)."""

    t_s: float
    lat_deg: float
    lon_deg: float
    sog_mps: float = math.nan


@dataclass(frozen=True)
class Current:
    """MISSION_CURRENT."""

    seq: int
    state: int


@dataclass(frozen=True)
class Reached:
    """MISSION_ITEM_REACHED."""

    seq: int


#: How the bridge's AIS warnings begin (:meth:`usvmission.traffic.encounter.Encounter.short`).
TRAFFIC_PREFIX = "AIS "


@dataclass(frozen=True)
class Text:
    """STATUSTEXT."""

    text: str


@dataclass(frozen=True)
class Lost:
    """The connection broke (``reason``)."""

    reason: str


@dataclass(frozen=True)
class Back:
    """The connection is open again and the vehicle's heartbeat was heard."""


@dataclass(frozen=True)
class Quiet:
    """Nothing at all heard from the vehicle for ``silent_s`` wall seconds."""

    silent_s: float
    last_text: str = ""


Event = Heartbeat | Position | Current | Reached | Text | Lost | Back | Quiet


@dataclass(frozen=True)
class Legs:
    """The mission's positional items as the watch follows them: target and start of each leg, holds, speed."""

    targets: dict[int, tuple[float, float]]  # seq -> (lat, lon)
    starts: dict[int, tuple[float, float]]  # seq -> where its leg starts
    holds_s: dict[int, float]
    speed_mps: float

    def expected_s(self, seq: int) -> float:
        """Time the leg ending at ``seq`` needs at the mission speed, with its hold."""
        if seq not in self.targets:
            return 0.0
        return distance_m(self.starts[seq], self.targets[seq]) / self.speed_mps + self.holds_s.get(seq, 0.0)


@dataclass(frozen=True)
class WatchParams:
    """
    The watch's rules.

    Parameters
    ----------
    stall_s
        Vehicle seconds without a new item and without coming 2 m nearer the current waypoint after which the
        mission counts as not progressing (a hold extends it).
    leg_factor
        A leg taking more than this times its length over the mission speed (plus ``stall_s`` and its hold)
        counts as not progressing, even while the boat moves.
    silent_s
        Wall seconds without any message after which the vehicle counts as gone (once a reconnection failed).
    reboot_grace_s
        Wall seconds a rebooted vehicle, up again, may stay disarmed before the watch says the mission cannot
        go on by itself (an operator may re-arm it from another ground station meanwhile).
    fence_near_m
        A stalled boat this near its fence's edge, with its next waypoint outside the fence, is held there.
    """

    stall_s: float = 60.0
    leg_factor: float = 3.0
    silent_s: float = 15.0
    reboot_grace_s: float = 10.0
    fence_near_m: float = 10.0


#: Where the vehicle's fence lets it go: (lat, lon) -> (inside, metres to the fence's nearest edge).
FenceTest = Callable[[float, float], tuple[bool, float]]


@dataclass
class WatchState:
    """What the watch has seen so far (read by the monitor's summary)."""

    reached: set[int] = field(default_factory=set)
    track: list[tuple[float, float, float]] = field(default_factory=list)
    texts: list[str] = field(default_factory=list)
    completed: bool = False
    last_t_s: float = 0.0
    mission_s: float = 0.0  # vehicle seconds of the mission itself, summed over reboots
    transitions: list[str] = field(default_factory=list)


class MissionWatch:
    """
    The monitor's rules as a state machine (module docstring).

    Parameters
    ----------
    legs
        The mission's legs.
    params
        The rules' thresholds.
    clock
        Wall-clock seconds (``time.monotonic`` by default in the monitor; a fake in tests).
    fence
        The vehicle's fence, to name a boat held at its edge.
    depth_at
        The charted depth at a position in words, for a grounding report.
    """

    def __init__(self, legs: Legs, params: WatchParams, clock: Callable[[], float],
                 fence: FenceTest | None = None, depth_at: Callable[[float, float], str] | None = None) -> None:
        self.legs = legs
        self.depth_at = depth_at
        self.p = params
        self.clock = clock
        self.fence = fence
        self.state = WatchState()
        self.phase = "waiting"  # waiting | running | rebooted | complete
        self.t0 = clock()
        self.seq = -1
        self.best_d = math.inf
        self.samples = 0
        self.progress_t = -1.0
        self.leg_t = -1.0
        self.first_t = -1.0
        self.confirm_t = -1.0
        self.allowance = params.stall_s
        self.stale_complete_seq: int | None = None
        self.was_armed = False
        self.armed: bool | None = None
        self.mode: int | None = None
        self.seen_auto = False
        self.pos: tuple[float, float] | None = None
        self.lost_reason = ""
        self.rebooted_at: tuple[int, int] = (0, 0)
        self.up_since = -1.0  # wall time a rebooted vehicle was first heard up again
        self.run_from_t = -1.0  # vehicle time the mission's current stretch (since start or reboot) began

    # ------------------------------------------------------------------ helpers
    @property
    def waypoints(self) -> int:
        """The mission's waypoints (what is counted)."""
        return len(self.legs.targets)

    @property
    def running(self) -> bool:
        """Whether the mission has been seen running in this watch."""
        return self.phase in ("running", "complete")

    def _fail(self, fault: Fault, what: str) -> MonitorError:
        self.state.transitions.append(fault.name)
        return verdict(fault, f"{what} after reaching {len(self.state.reached)} of {self.waypoints} waypoints")

    def _to(self, phase: str) -> None:
        if phase != self.phase:
            self.state.transitions.append(phase)
            self.phase = phase

    def _mark(self, done: set[int]) -> bool:
        new = {k for k in done if k in self.legs.targets} - self.state.reached
        self.state.reached |= new
        return bool(new)

    def _complete(self) -> None:
        self._mark(set(self.legs.targets))
        self.state.completed = True
        self._close_stretch()
        self._to("complete")

    def _close_stretch(self) -> None:
        if self.run_from_t >= 0:
            self.state.mission_s += max(0.0, self.state.last_t_s - self.run_from_t)
            self.run_from_t = -1.0

    def _mode_name(self) -> str:
        try:
            return RoverMode(self.mode).name if self.mode is not None else "an unknown mode"
        except ValueError:
            return f"mode {self.mode}"

    def _reset_leg(self) -> None:
        self.progress_t, self.leg_t, self.samples, self.best_d = self.state.last_t_s, -1.0, 0, math.inf
        self.allowance = self.p.stall_s + self.legs.holds_s.get(self.seq, 0.0)

    def _rebooted(self, how: str) -> list[str]:
        """The vehicle restarted: note it once, then watch what it does when it is up."""
        if self.phase == "rebooted":
            return []
        item = max(self.seq, 0)
        self.rebooted_at = (item, self.waypoints)
        self._close_stretch()
        self._to("rebooted")
        self.up_since = -1.0
        self._new_clock()
        return [f"the vehicle rebooted ({how}) at item {item}, after reaching {len(self.state.reached)} of "
                f"{self.waypoints} waypoints; watching what it does now"]

    def _new_clock(self) -> None:
        """A new vehicle clock starts (after a reboot)."""
        self.first_t = self.progress_t = self.leg_t = self.confirm_t = -1.0
        self.samples = 0
        self.best_d = math.inf

    def amended(self, legs: Legs) -> None:
        """
        The vehicle's mission changed under way (``amend``, or another ground station): follow ``legs`` from now on.
        The waypoints reached stay reached where the new mission keeps them (its items before the current one are
        the old ones); the leg being sailed starts again.
        """
        self.legs = legs
        self.state.reached = {k for k in self.state.reached if k in legs.targets and k < max(self.seq, 0)}
        self._reset_leg()

    # ------------------------------------------------------------------ the transitions
    def feed(self, event: Event) -> list[str]:
        """
        Take one event; the notes to say once (may be empty).

        Raises
        ------
        MonitorError
            The mission ended without completing (its ``fault`` says how).
        """
        if isinstance(event, Position):
            return self._position(event)
        if isinstance(event, Reached):
            return self._reached(event)
        if isinstance(event, Current):
            return self._current(event)
        if isinstance(event, Text):
            return self._text(event)
        if isinstance(event, Heartbeat):
            return self._heartbeat(event)
        if isinstance(event, Lost):
            self.lost_reason = event.reason
            self.state.transitions.append("lost")
            return [f"the link was lost ({event.reason}) at item {max(self.seq, 0)}: reconnecting"]
        if isinstance(event, Back):
            self.state.transitions.append("back")
            return ["the link is back"]
        if isinstance(event, Quiet):
            last = f"; its last message: {event.last_text!r}" if event.last_text else ""
            if self.phase == "rebooted":
                raise self._fail(Fault.REBOOTED, f"the vehicle rebooted at item {self.rebooted_at[0]} of "
                                                 f"{self.rebooted_at[1]} and has not been heard since")
            raise self._fail(Fault.SILENT, f"nothing heard from the vehicle for {event.silent_s:.0f} s (it rebooted, "
                                           f"crashed or the link dropped){last}")
        return []

    def _position(self, e: Position) -> list[str]:
        st = self.state
        notes: list[str] = []
        if st.last_t_s > 0 and e.t_s < st.last_t_s - 1.0 and self.phase != "rebooted":
            notes += self._rebooted(f"its clock went back from {st.last_t_s:.0f} s to {e.t_s:.0f} s")
        st.last_t_s = e.t_s
        self.pos = (e.lat_deg, e.lon_deg)
        st.track.append((e.t_s, e.lat_deg, e.lon_deg))
        if self.phase == "rebooted":
            return notes
        if self.progress_t < 0:
            self.progress_t = self.first_t = e.t_s
        if self.running and self.run_from_t < 0:
            self.run_from_t = e.t_s
        if self.leg_t < 0 and self.running:
            self.leg_t = e.t_s  # the leg's clock starts at the first position after it began
        if (not self.running and self.stale_complete_seq is None and e.t_s - self.first_t > self.p.stall_s
                and self.samples >= 3 and self.clock() - self.t0 > NOT_STARTED_WALL_S):
            if self.armed is False:
                self.state.transitions.append(Fault.NOT_ARMED.name)
                raise verdict(Fault.NOT_ARMED, f"the vehicle is not armed (it is in {self._mode_name()}): its mission "
                                               f"has not started after {e.t_s - self.first_t:.0f} s of vehicle time "
                                               "(run `usvmission start`)")
            self.state.transitions.append(Fault.NOT_STARTED.name)
            raise verdict(Fault.NOT_STARTED, f"the mission has not started after {e.t_s - self.first_t:.0f} s of "
                                                  "vehicle time (run `usvmission start`)")
        target = self.legs.targets.get(self.seq)
        d = distance_m(self.pos, target) if target else 0.0
        self.samples += 1
        if target is None:
            if self.running:
                self.progress_t, self.samples = e.t_s, 0  # at a DO_ item: nothing to approach
        elif d < self.best_d - 2.0:
            self.best_d, self.progress_t, self.samples = d, e.t_s, 0
        counting = self.running or self.stale_complete_seq is not None
        # judged only once the vehicle itself has said, since, that it is still on this item: on a lossy link a
        # lost MISSION_CURRENT would otherwise leave us timing a leg it has already finished
        if counting and self.confirm_t - self.progress_t > self.allowance and self.samples >= 3:
            if self.stale_complete_seq is not None and not self.running:
                self.state.transitions.append(Fault.STALE_COMPLETE.name)
                raise verdict(Fault.STALE_COMPLETE, "the mission is not progressing: the vehicle still reports its "
                                                         f"previous mission complete at item {self.stale_complete_seq} "
                                                         "(run `usvmission start` to fly the new one)")
            held = self._held_at_fence(target)
            if held:
                raise self._fail(Fault.FENCE, held)
            raise self._fail(Fault.STALLED, f"the mission is not progressing: {e.t_s - self.progress_t:.0f} s without "
                                            f"coming nearer item {self.seq} ({d:.0f} m away)")
        need = self.legs.expected_s(self.seq)
        if self.running and self.leg_t >= 0 and need > 0 and self.confirm_t - self.leg_t > self.p.leg_factor * need + self.p.stall_s:
            held = self._held_at_fence(target)
            if held:
                raise self._fail(Fault.FENCE, held)
            raise self._fail(Fault.SLOW_LEG, f"the mission is not progressing: the leg to item {self.seq} has taken "
                                             f"{self.confirm_t - self.leg_t:.0f} s, more than {self.p.leg_factor:g} x the "
                                             f"{need:.0f} s it needs at {self.legs.speed_mps:g} m/s")
        return notes

    def _held_at_fence(self, target: tuple[float, float] | None) -> str:
        """Why a stalled boat is where it is, when its fence holds it there ("" otherwise)."""
        if self.fence is None or target is None or self.pos is None:
            return ""
        inside, edge_m = self.fence(*self.pos)
        target_inside, _ = self.fence(*target)
        if not inside or target_inside or edge_m > self.p.fence_near_m:
            return ""
        return (f"the boat is held at the fence: it is {edge_m:.1f} m inside the fence edge and its next waypoint "
                f"(item {self.seq}, {distance_m(self.pos, target):.0f} m away) is outside the fence")

    def _reached(self, e: Reached) -> list[str]:
        if self.phase == "rebooted":
            self._to("running")
        if self.running or self.stale_complete_seq is None:
            if self.phase == "waiting":
                self._to("running")
            self._mark({e.seq})
            self.progress_t = self.state.last_t_s
            if e.seq >= self.seq:  # done with it, whether or not its MISSION_CURRENT reaches us
                self.seq = e.seq + 1
                self._reset_leg()
        return []

    def _current(self, e: Current) -> list[str]:
        if self.phase == "rebooted":
            return []  # the rebooted vehicle's item is back at 0: what it does next is judged by its heartbeat
        if e.state == MissionState.ACTIVE:
            if self.phase == "waiting":
                self._to("running")
            self.stale_complete_seq = None
        self.confirm_t = self.state.last_t_s
        if e.seq != self.seq:
            if self.running and self.seq >= 1 and e.seq > self.seq:
                self._mark(set(range(self.seq, e.seq)))  # the items passed on the way
            self.seq = e.seq
            self._reset_leg()
        if e.state == MissionState.COMPLETE:
            if self.running:
                self._complete()
            elif self.stale_complete_seq is None:
                self.stale_complete_seq = self.seq
        return []

    def _text(self, e: Text) -> list[str]:
        self.state.texts.append(e.text)
        if _AGROUND.search(e.text):
            m = _LATLON.search(e.text)
            lat, lon = (float(m.group(1)), float(m.group(2))) if m else (self.pos or (math.nan, math.nan))
            depth = f", {self.depth_at(lat, lon)}" if self.depth_at is not None and lat == lat else ""
            raise self._fail(Fault.AGROUND, f"vehicle aground at {lat:.6f}, {lon:.6f}{depth} ({e.text})")
        if (m := _LOITER.search(e.text)) is not None:
            self.allowance = self.p.stall_s + float(m.group(1))
        if e.text.startswith("Mission Complete") and self.running:
            self._complete()
        if e.text.startswith(TRAFFIC_PREFIX):  # the bridge's AIS warning (usvmission bridge --ais)
            return [f"traffic: {e.text}"]
        return []

    def _heartbeat(self, e: Heartbeat) -> list[str]:
        notes: list[str] = []
        self.armed, self.mode = e.armed, e.mode
        if e.booting:
            if self.running or self.phase == "rebooted" or self.was_armed:
                notes += self._rebooted("its heartbeat says it is starting up")
            return notes
        if self.phase == "rebooted":
            if e.armed and e.mode == RoverMode.AUTO:
                self._to("running")
                self.was_armed = True
                return [f"the vehicle is flying its mission again after the reboot (item {max(self.seq, 0)})"]
            now = self.clock()
            if self.up_since < 0:
                self.up_since = now
            if now - self.up_since >= self.p.reboot_grace_s:
                item, n = self.rebooted_at
                state = "armed" if e.armed else "disarmed"
                self.state.transitions.append(Fault.REBOOTED.name)
                raise verdict(Fault.REBOOTED, f"the vehicle rebooted at item {item} of {n} and is now {state} in "
                                                   f"{self._mode_name()}: the mission cannot go on by itself "
                                                   f"(reached {len(self.state.reached)} of {self.waypoints} waypoints)")
            return notes
        if self.was_armed and not e.armed and not self.state.completed:
            raise self._fail(Fault.DISARMED, "vehicle disarmed")
        self.was_armed = self.was_armed or e.armed
        self.seen_auto = self.seen_auto or (e.armed and e.mode == RoverMode.AUTO)
        if e.mode != RoverMode.AUTO and not self.state.completed and self.seen_auto:
            raise self._fail(Fault.LEFT_AUTO, f"vehicle left AUTO (now {self._mode_name()})")
        return notes


def distance_m(a: tuple[float, float], b: tuple[float, float]) -> float:
    """Small-distance approximation between two (lat, lon) points."""
    dlat = math.radians(b[0] - a[0])
    dlon = math.radians(b[1] - a[1]) * math.cos(math.radians((a[0] + b[0]) / 2))
    return 6_371_000.0 * math.hypot(dlat, dlon)
