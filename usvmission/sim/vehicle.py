"""
A simulated boat that answers MAVLink as ArduPilot Rover (boat frame) does.

Behaviour follows ``../shared/reference/mavlink-facts.md`` (ArduPilot Rover 4.6.2 SITL):

* HEARTBEAT type SURFACE_BOAT, autopilot ARDUPILOTMEGA, Rover custom modes (AUTO 10, HOLD 4);
* boot (7.1): the simulation starts with its first client; for ``calibrating_s`` its heartbeats say
  MAV_STATE_CALIBRATING and a MISSION_COUNT is answered at once with NO_SPACE, then ACTIVE and
  "ArduPilot Ready";
* unsolicited traffic (7.1): MISSION_CURRENT and a repeated STATUSTEXT ("Field Elevation Set: 0m")
  about ``chatter_hz`` times a second, during transfers too;
* fence storage (7.1): in bytes, as Rover stores it (:class:`FenceStorage`, 672 bytes): a MISSION_COUNT
  over ``fence_max_items`` (84) gets NO_SPACE and "Only 84 items are supported"; a fence over the storage has
  every item requested, then MAV_MISSION_ERROR and, just after that ACK, "Fence exceeds storage size"; a fence
  of *exactly* the storage (ArduPilot's check forgets its end marker) crashes the autopilot at the last item:
  no ACK, and nothing more is sent, not even a heartbeat ("PANIC: Fence corrupt");
* a new mission while in AUTO (measured on the SITL): the current index is kept, "Auto mission changed, restarted
  command", and the boat sails from where it is to the new item at that index;
* a second mission (7.1): after a mission completes, uploading another leaves MISSION_CURRENT at the
  old last item, state COMPLETE; setting AUTO (already AUTO) or MISSION_START do not restart it;
  setting the current item (DO_SET_MISSION_CURRENT or MISSION_SET_CURRENT) or re-entering AUTO does;
* upload: items are requested with MISSION_REQUEST (40), never _INT; a wrong-seq
  item gets MISSION_ACK INVALID_SEQUENCE and the transfer goes on; requests are
  repeated every 1 s and the transfer is cancelled after 8 s of silence
  (OPERATION_CANCELLED, "Mission upload timeout"); a count over the item limit
  gets NO_SPACE and "Only N items are supported"; MISSION_COUNT truncates the
  stored mission at once (not atomic), fences are written only when complete and
  validated then; fence and rally need MAVLink 2 ("Need mavlink2 for item transfer");
* download: item 0 is the real home (frame GLOBAL); frames come back non-INT;
  NAV_WAYPOINT keeps only param1; fence items read back in frame GLOBAL, z = 0;
* MISSION_CLEAR_ALL for ALL is UNSUPPORTED; AUTO with no mission is refused
  ("No Mission. Can't set AUTO.");
* motion: a kinematic boat flies NAV_WAYPOINTs (completion within WP_RADIUS or
  past the line through the waypoint perpendicular to the leg), holds param1
  seconds where it is > 0, takes DO_CHANGE_SPEED; streams GLOBAL_POSITION_INT,
  MISSION_CURRENT, MISSION_ITEM_REACHED and STATUSTEXT;
* given the navigable area, a boat that leaves it runs aground: it stops there for good, says
  "Vehicle aground at LAT, LON" (STATUSTEXT, critical) and reports its mission PAUSED.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from usvmission.geo import LocalFrame, metric_frame
from usvmission.mission.fencestore import FenceStorage
from usvmission.mission.items import MissionItem, to_e7
from usvmission.mission.mavenums import (
    GPS_FIX_3D,
    MavAutopilot,
    MavCmd,
    MavFrame,
    MavParamType,
    MavResult,
    MavType,
    MissionResult,
    MissionState,
    MissionType,
    RoverMode,
)
from usvmission.sim.boat import BoatParams, BoatState, line_target, step, wrap
from usvmission.vehicle.link import enable_signing, item_from_wire, open_mavfile

MAV_MODE_FLAG_CUSTOM_MODE_ENABLED = 1
MAV_MODE_FLAG_SAFETY_ARMED = 128
_ITEM_LIMIT = {MissionType.MISSION: 655, MissionType.RALLY: 100}
MAV_STATE_CALIBRATING = 2
MAV_STATE_ACTIVE = 4
#: The simulated GPS: satellites in view and horizontal dilution (cm, GPS_RAW_INT's eph: HDOP 1.2).
SIM_SATELLITES = 10
SIM_EPH_CM = 120
_KNOWN = {c.value for c in MavCmd}
_GOOD_FRAMES = {0, 2, 3, 5, 6}


@dataclass
class Upload:
    """An upload the vehicle is receiving."""

    mission_type: MissionType
    count: int
    sysid: int
    compid: int
    buffer: list[MissionItem]
    expected: int = 0
    last_request_s: float = 0.0
    last_item_s: float = 0.0


@dataclass
class SimConfig:
    """How the simulated boat is set up."""

    home_lat_deg: float
    home_lon_deg: float
    connect: str = "udpin:127.0.0.1:14550"
    speedup: float = 1.0
    water: Any = None  # shapely geometry in ``frame`` where the boat may be
    frame: LocalFrame | None = None
    ready_after_s: float = 1.0
    calibrating_s: float = 1.0
    chatter_hz: float = 10.0
    fence_storage: FenceStorage = field(default_factory=FenceStorage)
    fence_max_items: int = 84
    signing_key: bytes | None = None
    boat: BoatParams = field(default_factory=BoatParams)
    sysid: int = 1  # SYSID_THISMAV: several boats on one link differ by it
    params: dict[str, float] = field(default_factory=lambda: {
        "WP_RADIUS": 2.0, "WP_SPEED": 2.0, "TURN_RADIUS": 0.9, "CRUISE_SPEED": 2.0, "FRAME_CLASS": 2.0,
        "MIS_DONE_BEHAVE": 0.0, "FENCE_ENABLE": 0.0, "FENCE_TYPE": 7.0, "FENCE_ACTION": 1.0, "OA_TYPE": 0.0,
    })


class SimVehicle:
    """The simulated boat; ``run()`` serves until ``stop()`` (or use ``start()`` for a thread)."""

    sysid = 1
    compid = 1

    def __init__(self, cfg: SimConfig) -> None:
        self.cfg = cfg
        self.sysid = cfg.sysid
        self.conn = open_mavfile(cfg.connect, self.sysid, self.compid)
        if cfg.signing_key is not None:
            enable_signing(self.conn, cfg.signing_key)
        self.frame = metric_frame(cfg.home_lon_deg, cfg.home_lat_deg)
        self.state = BoatState()
        self.params = {**cfg.params, "SYSID_THISMAV": float(cfg.sysid)}
        self.stored: dict[MissionType, list[MissionItem]] = {t: [] for t in (MissionType.MISSION, MissionType.FENCE, MissionType.RALLY)}
        self.stored[MissionType.MISSION] = [self._home_item()]
        self.upload: Upload | None = None
        self.mode = RoverMode.HOLD
        self.armed = False
        self.current = 0
        self.state_mission = MissionState.NO_MISSION
        self.hold_until_s: float | None = None
        self.speed_mps = float(self.params["WP_SPEED"])
        self.leg_start: tuple[float, float] = (0.0, 0.0)
        self.sim_time_s = 0.0
        self.groundings: list[tuple[float, float, float]] = []
        self.track: list[tuple[float, float, float]] = []
        self.reached: list[int] = []
        self.statustexts: list[str] = []
        self._v1_peers: set[int] = set()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._boot = time.monotonic()
        self._first_client_s: float | None = None  # the simulation starts with its first client
        self._announced_ready = False
        self.aground = False
        self.crashed = False  # an autopilot PANIC: it hangs, sending and answering nothing
        self._water = None
        if cfg.water is not None and cfg.frame is not None:
            # the navigable area in the boat's own frame, once, so each step is one point-in-polygon test
            self._water = self.frame.geometry_to_xy(cfg.frame.geometry_to_lonlat(cfg.water))
            shapely.prepare(self._water)
        self._xy_cache: dict[tuple[int, int], tuple[float, float]] = {}
        self._next_track_s = 0.0

    # ------------------------------------------------------------------ helpers
    def _home_item(self) -> MissionItem:
        return MissionItem(0, MavFrame.GLOBAL, MavCmd.NAV_WAYPOINT, x=to_e7(self.cfg.home_lat_deg),
                           y=to_e7(self.cfg.home_lon_deg))

    def _send(self, fn: str, *args: Any) -> None:
        try:
            getattr(self.conn.mav, fn)(*args)
        except OSError:
            pass  # no peer yet on udpin

    def _text(self, text: str, severity: int = 6) -> None:
        self.statustexts.append(text)
        self._send("statustext_send", severity, text.encode("ascii")[:50])

    def _ack(self, sysid: int, compid: int, result: MissionResult, mtype: MissionType) -> None:
        self._send("mission_ack_send", sysid, compid, int(result), int(mtype))

    def position_lonlat(self) -> tuple[float, float]:
        """Current lon/lat."""
        lon, lat = self.frame.to_lonlat(self.state.x_m, self.state.y_m)
        return float(lon), float(lat)

    def _item_xy(self, it: MissionItem) -> tuple[float, float]:
        key = (it.x, it.y)
        if key not in self._xy_cache:
            x, y = self.frame.to_xy(it.lon_deg, it.lat_deg)
            self._xy_cache[key] = (float(x), float(y))
        return self._xy_cache[key]

    # ------------------------------------------------------------------ mission protocol (vehicle side)
    def _on_count(self, msg: Any, mav2: bool) -> None:
        mtype = MissionType(getattr(msg, "mission_type", 0))
        sysid, compid = msg.get_srcSystem(), msg.get_srcComponent()
        if mtype == MissionType.ALL:
            return self._ack(sysid, compid, MissionResult.UNSUPPORTED, mtype)
        if self.calibrating:
            return self._ack(sysid, compid, MissionResult.NO_SPACE, mtype)
        if mtype != MissionType.MISSION and not mav2:
            self._text("Need mavlink2 for item transfer", 3)
            return self._ack(sysid, compid, MissionResult.UNSUPPORTED, mtype)
        if self.upload is not None and (self.upload.sysid, self.upload.compid) != (sysid, compid):
            return self._ack(sysid, compid, MissionResult.DENIED, mtype)
        limit = self.cfg.fence_max_items if mtype == MissionType.FENCE else _ITEM_LIMIT.get(mtype, 0)
        if msg.count > limit:
            self._ack(sysid, compid, MissionResult.NO_SPACE, mtype)
            return self._text(f"Only {limit} items are supported", 4)
        if msg.count == 0:
            self.stored[mtype] = [self._home_item()] if mtype == MissionType.MISSION else []
            self.upload = None
            return self._ack(sysid, compid, MissionResult.ACCEPTED, mtype)
        if mtype != MissionType.FENCE:  # missions and rally are truncated at once (not atomic)
            self.stored[mtype] = self.stored[mtype][: msg.count]
        now = time.monotonic()
        self.upload = Upload(mtype, int(msg.count), sysid, compid, [], 0, now, now)
        self._request(0)

    def _request(self, seq: int) -> None:
        up = self.upload
        assert up is not None
        up.last_request_s = time.monotonic()
        self._send("mission_request_send", up.sysid, up.compid, seq, int(up.mission_type))

    def _validate(self, it: MissionItem, raw: Any) -> MissionResult | None:
        if int(raw.command) not in _KNOWN:
            return MissionResult.UNSUPPORTED
        if it.command not in (MavCmd.DO_CHANGE_SPEED,) and int(raw.frame) not in _GOOD_FRAMES:
            return MissionResult.UNSUPPORTED_FRAME
        for k in range(1, 5):
            if math.isnan(getattr(it, f"param{k}")) and not (k == 4 and it.command == MavCmd.NAV_WAYPOINT):
                return MissionResult(MissionResult.INVALID_PARAM1 + k - 1)
        return None

    def _on_item(self, msg: Any) -> None:
        up = self.upload
        mtype = MissionType(getattr(msg, "mission_type", 0))
        sysid, compid = msg.get_srcSystem(), msg.get_srcComponent()
        if up is None or up.mission_type != mtype:  # ArduPilot: an item when no upload is open is an error
            return self._ack(sysid, compid, MissionResult.ERROR, mtype)
        if (sysid, compid) != (up.sysid, up.compid):
            return self._ack(sysid, compid, MissionResult.DENIED, mtype)
        if msg.seq != up.expected:
            self._ack(sysid, compid, MissionResult.INVALID_SEQUENCE, mtype)
            return self._request(up.expected)
        if msg.get_type() == "MISSION_ITEM":
            self._text("got MISSION_ITEM; GCS should send MISSION_ITEM_INT", 4)
        it = item_from_wire(msg)
        bad = self._validate(it, msg)
        if bad is not None:
            self.upload = None
            return self._ack(sysid, compid, bad, mtype)
        up.last_item_s = time.monotonic()
        if mtype == MissionType.FENCE:
            up.buffer.append(it)
        else:
            store = self.stored[mtype]
            if it.seq < len(store):
                store[it.seq] = it
            else:
                store.append(it)
        up.expected += 1
        if up.expected < up.count:
            return self._request(up.expected)
        self.upload = None
        if mtype == MissionType.FENCE:
            need = self.cfg.fence_storage.items_bytes(up.buffer)
            if need > self.cfg.fence_storage.capacity_bytes:
                self._ack(sysid, compid, MissionResult.ERROR, mtype)
                return self._text("Fence exceeds storage size", 4)  # after the ACK, as ArduPilot sends it
            if not self._fence_ok(up.buffer):
                self._ack(sysid, compid, MissionResult.ERROR, mtype)
                return self._text("Fence validation failed", 4)
            if need > self.cfg.fence_storage.usable_bytes:  # the end marker overruns: ArduPilot's PANIC
                self.crashed = True
                print(f"PANIC: Fence corrupt (offset={self.cfg.fence_storage.capacity_bytes})", flush=True)
                return None
            self.stored[mtype] = up.buffer
            self._text("Fence Indexed OK")
        elif mtype == MissionType.MISSION:
            self._text("Flight plan received")
            if self.state_mission in (MissionState.NO_MISSION, MissionState.NOT_STARTED):  # a finished mission stays COMPLETE
                self.state_mission = MissionState.NOT_STARTED if len(self.stored[mtype]) > 1 else MissionState.NO_MISSION
            if self.mode == RoverMode.AUTO:  # Rover keeps the index and sails to the new item there from here
                self._text("Auto mission changed, restarted command")
                self.leg_start = (self.state.x_m, self.state.y_m)
        self._ack(sysid, compid, MissionResult.ACCEPTED, mtype)

    @staticmethod
    def _fence_ok(items: list[MissionItem]) -> bool:
        k = 0
        while k < len(items):
            it = items[k]
            if it.command in (MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION, MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION):
                n = int(it.param1)
                run = items[k : k + n]
                if not 3 <= n <= 255 or len(run) != n or any(r.command != it.command or int(r.param1) != n for r in run):
                    return False
                k += n
            else:
                k += 1
        return True

    def _readback(self, it: MissionItem, mtype: MissionType) -> MissionItem:
        if mtype == MissionType.MISSION and it.seq == 0:
            return self._home_item()
        frame = it.frame.non_int()
        if mtype == MissionType.FENCE:
            return MissionItem(it.seq, MavFrame.GLOBAL, it.command, 0, 1, it.param1, 0, 0, 0, it.x, it.y, 0.0, mtype)
        if it.command == MavCmd.DO_CHANGE_SPEED:
            frame = MavFrame.GLOBAL
        if it.command == MavCmd.NAV_WAYPOINT:
            return MissionItem(it.seq, frame, it.command, 0, 1, it.param1, 0, 0, 0, it.x, it.y, it.z, mtype)
        if mtype == MissionType.RALLY:
            frame = MavFrame.GLOBAL_RELATIVE_ALT
        return MissionItem(it.seq, frame, it.command, 0, 1, it.param1, it.param2, it.param3, it.param4, it.x, it.y, it.z, mtype)

    def _on_request_list(self, msg: Any) -> None:
        mtype = MissionType(getattr(msg, "mission_type", 0))
        if self.upload is not None:
            return self._ack(msg.get_srcSystem(), msg.get_srcComponent(), MissionResult.DENIED, mtype)
        self._send("mission_count_send", msg.get_srcSystem(), msg.get_srcComponent(), len(self.stored[mtype]), int(mtype))

    def _on_request(self, msg: Any) -> None:
        mtype = MissionType(getattr(msg, "mission_type", 0))
        store = self.stored[mtype]
        if not 0 <= msg.seq < len(store):
            return self._ack(msg.get_srcSystem(), msg.get_srcComponent(), MissionResult.ERROR, mtype)
        it = self._readback(store[msg.seq], mtype)
        self._send("mission_item_int_send", msg.get_srcSystem(), msg.get_srcComponent(), it.seq, int(it.frame),
                   int(it.command), 0, 1, it.param1, it.param2, it.param3, it.param4, it.x, it.y, it.z, int(mtype))

    def _on_clear(self, msg: Any) -> None:
        mtype = MissionType(getattr(msg, "mission_type", 0))
        sysid, compid = msg.get_srcSystem(), msg.get_srcComponent()
        if mtype == MissionType.ALL:
            return self._ack(sysid, compid, MissionResult.UNSUPPORTED, mtype)
        if self.upload is not None or (mtype == MissionType.MISSION and self.mode == RoverMode.AUTO
                                       and self.state_mission == MissionState.ACTIVE):
            return self._ack(sysid, compid, MissionResult.ERROR, mtype)
        self.stored[mtype] = [self._home_item()] if mtype == MissionType.MISSION else []
        self._ack(sysid, compid, MissionResult.ACCEPTED, mtype)

    def _check_upload_timeout(self) -> None:
        up = self.upload
        if up is None:
            return
        now = time.monotonic()
        if now - up.last_item_s > 8.0:
            self.upload = None
            self._text("Mission upload timeout", 3)
            return self._ack(up.sysid, up.compid, MissionResult.OPERATION_CANCELLED, up.mission_type)
        if now - up.last_request_s > 1.0:
            self._request(up.expected)

    # ------------------------------------------------------------------ commands, params
    def _on_command(self, msg: Any) -> None:
        cmd = int(msg.command)
        sysid, compid = msg.get_srcSystem(), msg.get_srcComponent()
        result = MavResult.UNSUPPORTED
        if cmd == MavCmd.DO_SET_MODE:
            result = self._set_mode(int(msg.param2))
        elif cmd == MavCmd.COMPONENT_ARM_DISARM:
            if msg.param1 >= 0.5:
                if time.monotonic() - self._boot < self.cfg.ready_after_s:
                    self._text("PreArm: GPS 1: Bad fix", 3)
                    result = MavResult.FAILED
                else:
                    self.armed = True
                    result = MavResult.ACCEPTED
            else:
                self.armed = False
                result = MavResult.ACCEPTED
        elif cmd == MavCmd.DO_SET_MISSION_CURRENT:
            result = self._set_current(int(msg.param1))
        elif cmd == MavCmd.MISSION_START:
            if not self.armed:
                self._text("Arm vehicle first", 3)
                result = MavResult.FAILED
            else:
                result = self._set_mode(RoverMode.AUTO)
        self._send("command_ack_send", cmd, int(result), 0, 0, sysid, compid)

    def _set_mode(self, mode: int) -> MavResult:
        try:
            new = RoverMode(mode)
        except ValueError:
            return MavResult.UNSUPPORTED
        if new == RoverMode.AUTO:
            if len(self.stored[MissionType.MISSION]) <= 1:
                self._text("No Mission. Can't set AUTO.", 3)
                return MavResult.FAILED
            if self.mode != RoverMode.AUTO:
                self._start_mission()
        self.mode = new
        return MavResult.ACCEPTED

    def _set_current(self, seq: int) -> MavResult:
        """DO_SET_MISSION_CURRENT / MISSION_SET_CURRENT: fly from ``seq``; a finished mission runs again."""
        items = self.stored[MissionType.MISSION]
        if not 1 <= seq < len(items):
            return MavResult.DENIED
        self.current = seq
        self.hold_until_s = None
        self.leg_start = (self.state.x_m, self.state.y_m)
        if self.state_mission in (MissionState.COMPLETE, MissionState.NOT_STARTED, MissionState.PAUSED):
            running = self.mode == RoverMode.AUTO and self.armed and not self.aground
            self.state_mission = MissionState.ACTIVE if running else MissionState.NOT_STARTED
        return MavResult.ACCEPTED

    def _start_mission(self) -> None:
        """Entering AUTO: resume from the current item, or from item 1 when none is set or the mission finished."""
        items = self.stored[MissionType.MISSION]
        if self.state_mission == MissionState.COMPLETE or not 1 <= self.current < len(items):
            self.current = 1
        self.hold_until_s = None
        self.leg_start = (self.state.x_m, self.state.y_m)
        self.state_mission = MissionState.ACTIVE

    def _on_param_set(self, msg: Any) -> None:
        name = msg.param_id if isinstance(msg.param_id, str) else msg.param_id.decode()
        name = name.rstrip("\x00")
        if name in self.params:
            self.params[name] = float(msg.param_value)
            if name == "WP_SPEED":
                self.speed_mps = float(msg.param_value)
        self._param_value(name)

    def _param_value(self, name: str) -> None:
        if name not in self.params:
            return
        names = sorted(self.params)
        self._send("param_value_send", name.encode(), float(self.params[name]), MavParamType.REAL32, len(names), names.index(name))

    # ------------------------------------------------------------------ navigation
    def _advance(self) -> None:
        items = self.stored[MissionType.MISSION]
        while self.current < len(items) and items[self.current].command != MavCmd.NAV_WAYPOINT:
            it = items[self.current]
            if it.command == MavCmd.DO_CHANGE_SPEED and it.param2 >= 0.05:
                self.speed_mps = float(it.param2)
            self.current += 1
        if self.current >= len(items) and self.state_mission == MissionState.ACTIVE:
            self.state_mission = MissionState.COMPLETE
            self._text("Mission Complete")

    def _physics(self, dt: float) -> None:
        items = self.stored[MissionType.MISSION]
        want_speed, want_heading = 0.0, self.state.heading_rad
        active = self.armed and self.mode == RoverMode.AUTO and self.state_mission == MissionState.ACTIVE and not self.aground
        if active:
            self._advance()
        if active and self.state_mission == MissionState.ACTIVE and self.current < len(items):
            it = items[self.current]
            wx, wy = self._item_xy(it)
            if self.hold_until_s is not None:
                if self.sim_time_s >= self.hold_until_s:
                    self.hold_until_s = None
                    self.leg_start = (wx, wy)
                    self.current += 1
                    self._advance()
            else:
                ax, ay = self.leg_start
                px, py = self.state.x_m, self.state.y_m
                radius = float(self.params["WP_RADIUS"])
                dist = math.hypot(wx - px, wy - py)
                leg = (wx - ax, wy - ay)
                past = (px - wx) * leg[0] + (py - wy) * leg[1] >= 0 and math.hypot(*leg) > 0
                if dist <= radius or past:
                    self._send("mission_item_reached_send", self.current)
                    self.reached.append(self.current)
                    if it.param1 > 0:
                        self._text(f"Reached waypoint #{self.current}. Loiter for {int(it.param1)} seconds")
                        self.hold_until_s = self.sim_time_s + float(it.param1)
                    else:
                        self._text(f"Reached waypoint #{self.current}")
                        self.leg_start = (wx, wy)
                        self.current += 1
                        self._advance()
                else:
                    tx, ty = line_target(px, py, ax, ay, wx, wy, max(2.0 * self.state.speed_mps, radius, 5.0))
                    want_heading = math.atan2(ty - py, tx - px)
                    err = abs(wrap(want_heading - self.state.heading_rad))
                    want_speed = self.speed_mps * max(0.25, math.cos(min(err, math.pi / 2)))
        if self.aground:
            self.state = BoatState(self.state.x_m, self.state.y_m, self.state.heading_rad, 0.0)
        else:
            self.state = step(self.state, dt, want_heading, want_speed, self.cfg.boat)
        self.sim_time_s += dt
        self._check_grounding()

    def _check_grounding(self) -> None:
        if self.sim_time_s >= self._next_track_s:
            self._next_track_s = self.sim_time_s + 2.0
            lon, lat = self.position_lonlat()
            self.track.append((self.sim_time_s, lat, lon))
        if self._water is None:
            return
        if not self.aground and not shapely.contains_xy(self._water, self.state.x_m, self.state.y_m):
            lon, lat = self.position_lonlat()
            self.groundings.append((self.sim_time_s, lat, lon))
            self.aground = True
            self.state_mission = MissionState.PAUSED
            self._text(f"Vehicle aground at {lat:.6f}, {lon:.6f}", 2)

    # ------------------------------------------------------------------ streams and loop
    def _streams(self, now: float, last: dict[str, float]) -> None:
        if self._first_client_s is not None and not self.calibrating and not self._announced_ready:
            self._announced_ready = True
            self._text("ArduPilot Ready")
        if now - last.get("hb", -9) >= 1.0:
            last["hb"] = now
            base = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0)
            status = MAV_STATE_CALIBRATING if self.calibrating else MAV_STATE_ACTIVE
            self._send("heartbeat_send", MavType.SURFACE_BOAT, MavAutopilot.ARDUPILOTMEGA, base, int(self.mode), status)
        if self.cfg.chatter_hz > 0 and now - last.get("chatter", -9) >= 1.0 / self.cfg.chatter_hz:
            last["chatter"] = now
            self._send("statustext_send", 6, b"Field Elevation Set: 0m")
        if now - last.get("mc", -9) >= 1.0 / max(self.cfg.chatter_hz, 1.0):
            last["mc"] = now
            total = max(len(self.stored[MissionType.MISSION]) - 1, 0)
            self._send("mission_current_send", self.current, total, int(self.state_mission), 0)
        if now - last.get("pos", -9) >= 0.1:
            last["pos"] = now
            lon, lat = self.position_lonlat()
            hdg = (90.0 - math.degrees(self.state.heading_rad)) % 360.0
            vn = self.state.speed_mps * math.sin(self.state.heading_rad)
            ve = self.state.speed_mps * math.cos(self.state.heading_rad)
            self._send("global_position_int_send", int(self.sim_time_s * 1000) & 0xFFFFFFFF, to_e7(lat), to_e7(lon),
                       0, 0, int(vn * 100), int(ve * 100), 0, int(hdg * 100))
        if now - last.get("gps", -9) >= 1.0:  # as ArduPilot's extended status stream: a 3D fix, 10 satellites
            last["gps"] = now
            lon, lat = self.position_lonlat()
            cog = (90.0 - math.degrees(self.state.heading_rad)) % 360.0
            self._send("gps_raw_int_send", int(self.sim_time_s * 1e6), GPS_FIX_3D, to_e7(lat), to_e7(lon), 0,
                       SIM_EPH_CM, 65535, int(self.state.speed_mps * 100), int(cog * 100), SIM_SATELLITES)

    def reboot(self, silent_s: float = 1.0) -> None:
        """
        What an ArduPilot reboot does to the link: silent for ``silent_s`` (wall), then booting again (CALIBRATING
        heartbeats), disarmed in MANUAL (Rover's INITIAL_MODE 0), its clock from zero, the stored mission kept
        (it lives in EEPROM) with the current item back at 0.
        """
        self.crashed = True
        self.armed = False
        self.mode = RoverMode.MANUAL
        self.current = 0
        self.state_mission = MissionState.NOT_STARTED if len(self.stored[MissionType.MISSION]) > 1 else MissionState.NO_MISSION
        self.sim_time_s = 0.0
        self.hold_until_s = None
        self._announced_ready = False

        def back() -> None:
            self._first_client_s = time.monotonic()
            self.crashed = False

        threading.Timer(silent_s, back).start()

    @property
    def calibrating(self) -> bool:
        """Still starting up: the first client arrived less than ``calibrating_s`` ago (or none yet)."""
        if self._first_client_s is None:
            return True
        return time.monotonic() - self._first_client_s < self.cfg.calibrating_s

    def _handle(self, msg: Any) -> None:
        kind = msg.get_type()
        mav2 = bool(msg.get_msgbuf()[0] == 0xFD)
        if kind == "HEARTBEAT":  # the link's protocol version follows what the GCS speaks
            if mav2:
                self._v1_peers.discard(msg.get_srcSystem())
            else:
                self._v1_peers.add(msg.get_srcSystem())
        elif kind == "MISSION_COUNT":
            self._on_count(msg, mav2 and msg.get_srcSystem() not in self._v1_peers)
        elif kind in ("MISSION_ITEM_INT", "MISSION_ITEM"):
            self._on_item(msg)
        elif kind == "MISSION_REQUEST_LIST":
            self._on_request_list(msg)
        elif kind in ("MISSION_REQUEST_INT", "MISSION_REQUEST"):
            self._on_request(msg)
        elif kind == "MISSION_SET_CURRENT":
            self._set_current(int(msg.seq))
        elif kind == "MISSION_CLEAR_ALL":
            self._on_clear(msg)
        elif kind == "COMMAND_LONG":
            self._on_command(msg)
        elif kind == "PARAM_SET":
            self._on_param_set(msg)
        elif kind == "PARAM_REQUEST_READ":
            name = msg.param_id if isinstance(msg.param_id, str) else msg.param_id.decode()
            self._param_value(name.rstrip("\x00"))

    def run(self) -> None:
        """Serve and simulate until stopped."""
        last: dict[str, float] = {}
        t_prev = time.monotonic()
        sub_dt = 0.25
        while not self._stop.is_set():
            while True:
                try:
                    msg = self.conn.recv_match(blocking=False)
                except OSError:
                    msg = None
                if msg is None:
                    break
                if self._first_client_s is None:  # any datagram, even one refused for its signature
                    self._first_client_s = time.monotonic()
                if self.crashed:
                    continue
                if msg.get_type() != "BAD_DATA" and getattr(msg, "target_system", self.sysid) in (0, self.sysid):
                    self._handle(msg)
            if self._first_client_s is None and getattr(self.conn, "last_address", None):
                self._first_client_s = time.monotonic()
            now = time.monotonic()
            if self.crashed:
                self._stop.wait(0.05)
                continue
            sim_dt = (now - t_prev) * self.cfg.speedup
            t_prev = now
            steps = int(math.ceil(sim_dt / sub_dt)) if sim_dt > 0 else 0
            for _ in range(min(steps, 20_000)):
                self._physics(sim_dt / steps)
            self._check_upload_timeout()
            self._streams(now, last)
            try:
                self.conn.select(0.002)  # wake as soon as a datagram arrives
            except (OSError, ValueError):
                time.sleep(0.002)

    def start(self) -> SimVehicle:
        """Run in a background thread."""
        self._thread = threading.Thread(target=self.run, daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop serving and close the connection."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        try:
            self.conn.close()
        except OSError:
            pass

    def mission_points(self) -> np.ndarray:
        """Stored mission positions (lat, lon) for reports."""
        return np.array([[it.lat_deg, it.lon_deg] for it in self.stored[MissionType.MISSION]])
