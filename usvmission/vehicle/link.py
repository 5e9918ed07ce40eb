"""
The MAVLink link over pymavlink: the only module of the package that imports it.

* connection strings as pymavlink and MAVProxy take them: ``udpin:HOST:PORT``,
  ``udpout:HOST:PORT``, ``tcp:HOST:PORT``, ``/dev/ttyUSB0,57600``;
* MAVLink 2 chosen in code (the v2.0 dialect object replaces the connection's
  codec; no ``MAVLINK20`` environment variable);
* a GCS heartbeat at 1 Hz, waiting for the autopilot's heartbeat (the first
  autopilot unless a system/component is named);
* optional MAVLink 2 signing with a 32-byte key;
* conversion between the protocol's message values and the wire.
"""

from __future__ import annotations

import contextlib
import re
import select
import socket
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from usvmission.errors import LinkError, LinkLost, LinkTimeout, VehicleAmbiguous
from usvmission.mission.items import MissionItem, to_e7
from usvmission.mission.mavenums import (
    NOT_READY_STATES,
    MavAutopilot,
    MavCmd,
    MavFrame,
    MavParamType,
    MavResult,
    MavState,
    MavType,
    MissionResult,
    MissionType,
)
from usvmission.vehicle.protocol import (
    Message,
    MissionAck,
    MissionClearAll,
    MissionCount,
    MissionItemMsg,
    MissionRequest,
    MissionRequestList,
    StatusText,
)

#: usvmission's own GCS system id: QGroundControl and Mission Planner use 255, MAVSDK 245.
GCS_SYSTEM = 240
GCS_COMPONENT = 190
_MISSION_TYPES = {"MISSION_REQUEST", "MISSION_REQUEST_INT", "MISSION_ITEM_INT", "MISSION_ITEM", "MISSION_ACK",
                  "MISSION_COUNT", "STATUSTEXT", "MISSION_REQUEST_LIST", "MISSION_CLEAR_ALL"}


#: What ``--connect`` takes (pymavlink's connection strings).
CONNECTION_FORMS = "udpin:HOST:PORT, udpout:HOST:PORT, udp:HOST:PORT, tcp:HOST:PORT, tcpin:HOST:PORT or a serial device (/dev/ttyUSB0,57600)"
CONNECTION = re.compile(r"^((udpin|udpout|udp|udpbcast|tcp|tcpin):[^:\s]+:\d{1,5}|(/[^,\s]+|COM\d+)(,\d+)?)$")


def parse_signing_key(text: str) -> bytes:
    """A 32-byte key from 64 hex digits or from a file holding the bytes or their hex."""
    candidate = text.strip()
    path = Path(candidate)
    if path.exists():
        raw = path.read_bytes()
        if len(raw) == 32:
            return raw
        candidate = raw.decode("ascii", "replace").strip()
    try:
        key = bytes.fromhex(candidate)
    except ValueError:
        raise LinkError(f"signing key must be 64 hex digits or a file of 32 bytes, got {text[:20]!r}") from None
    if len(key) != 32:
        raise LinkError(f"signing key must be 32 bytes, got {len(key)}")
    return key


def open_mavfile(url: str, source_system: int, source_component: int) -> Any:
    """A pymavlink connection speaking MAVLink 2."""
    from pymavlink import mavutil
    from pymavlink.dialects.v20 import ardupilotmega as v20

    if not CONNECTION.match(url):
        raise LinkError(f"--connect {url!r} is not a connection string; use {CONNECTION_FORMS}")
    try:  # pymavlink prints its retries ("[Errno 111] Connection refused sleeping"): never onto our stdout
        with contextlib.redirect_stdout(sys.stderr):
            conn = mavutil.mavlink_connection(url, source_system=source_system, source_component=source_component,
                                              autoreconnect=False, retries=0)
    except OSError as exc:
        raise LinkError(f"cannot open {url}: {exc.strerror or 'the operating system refused'}") from None
    except ValueError:
        raise LinkError(f"--connect {url!r} is not a connection string; use {CONNECTION_FORMS}") from None
    conn.mav = v20.MAVLink(conn, srcSystem=source_system, srcComponent=source_component, use_native=False)
    conn.mav.robust_parsing = True
    # pymavlink otherwise swaps in a new codec at the first MAVLink 2 frame heard (auto_mavlink_version) in a process
    # that has not heard one yet: the signing set on this one (the key, unsigned frames refused) silently gone
    conn.WIRE_PROTOCOL_VERSION = "2.0"
    _raise_on_loss(conn, url)
    return conn


#: How long closing a TCP link waits for the vehicle to close its end after ours (ArduPilot's SITL: milliseconds).
CLOSE_WAIT_S = 1.0


def close_stream(sock: socket.socket, within_s: float = CLOSE_WAIT_S) -> None:
    """
    Close a TCP socket gracefully: shut for writing, then read and drop what the peer still sends until it closes
    its end (or ``within_s``), then close.

    A TCP socket closed with unread data in it is reset (RST), not closed. ArduPilot's SITL at a speed-up above 1
    pauses its simulation while SERIAL0's unacknowledged output is 1 kB or more; on a socket reset with that much
    in flight the count never falls, so the vehicle froze for good and never accepted another ground station
    (``monitor`` right after ``start``: 8 runs of 39 on a quiet machine).
    """
    try:
        sock.shutdown(socket.SHUT_WR)
        end = time.monotonic() + within_s
        while (left := end - time.monotonic()) > 0:
            if select.select([sock], [], [], left)[0] and not sock.recv(65536):
                break  # the peer closed its end: nothing more can come
    except OSError:
        pass  # already reset or closed: nothing to do gracefully
    sock.close()


def close_mavfile(conn: Any, within_s: float = CLOSE_WAIT_S) -> None:
    """Close a pymavlink connection; a TCP one with :func:`close_stream`."""
    sock = getattr(conn, "port", None)
    if isinstance(sock, socket.socket) and sock.type == socket.SOCK_STREAM:
        close_stream(sock, within_s)
    try:
        conn.close()
    except (OSError, AttributeError):
        pass


def _raise_on_loss(conn: Any, url: str) -> None:
    """
    Make a TCP connection raise :class:`LinkLost` where pymavlink would print "EOF on TCP socket" and go on
    reading an empty socket (about 60,000 times a second: 20 MB of log in 15 s when a vehicle rebooted).
    """
    def eof() -> None:
        raise LinkLost(url, "the vehicle closed the connection (its process ended or it rebooted)")

    def reset() -> None:
        raise LinkLost(url, "the connection was reset (the vehicle's process died or it rebooted)")

    if hasattr(conn, "handle_eof"):
        conn.handle_eof = eof
        conn.handle_disconnect = reset


def enable_signing(conn: Any, key: bytes, accept_unsigned: bool = False) -> None:
    """Sign outgoing packets and (unless ``accept_unsigned``) drop unsigned incoming ones."""
    conn.mav.signing.secret_key = key
    conn.mav.signing.sign_outgoing = True
    conn.mav.signing.link_id = 0
    conn.mav.signing.timestamp = int((time.time() - 1420070400) * 100000)
    conn.mav.signing.allow_unsigned_callback = (lambda mav, msg_id: True) if accept_unsigned else (lambda mav, msg_id: False)


def item_from_wire(msg: Any) -> MissionItem:
    """MISSION_ITEM_INT or MISSION_ITEM to a MissionItem (float positions rounded to degE7)."""
    is_int = msg.get_type() == "MISSION_ITEM_INT"
    x = int(msg.x) if is_int else to_e7(float(msg.x))
    y = int(msg.y) if is_int else to_e7(float(msg.y))
    try:
        frame, cmd = MavFrame(msg.frame), MavCmd(msg.command)
    except ValueError:
        frame, cmd = MavFrame.GLOBAL, MavCmd.NAV_WAYPOINT
    return MissionItem(int(msg.seq), frame, cmd, int(msg.current), int(msg.autocontinue), float(msg.param1),
                       float(msg.param2), float(msg.param3), float(msg.param4), x, y, float(msg.z),
                       MissionType(getattr(msg, "mission_type", 0)))


def message_from_wire(msg: Any) -> Message | None:
    """A protocol message from a pymavlink message (None for others)."""
    kind = msg.get_type()
    mtype = MissionType(getattr(msg, "mission_type", 0)) if kind != "STATUSTEXT" else MissionType.MISSION
    if kind in ("MISSION_REQUEST", "MISSION_REQUEST_INT"):
        return MissionRequest(int(msg.seq), mtype, kind == "MISSION_REQUEST_INT")
    if kind in ("MISSION_ITEM_INT", "MISSION_ITEM"):
        return MissionItemMsg(item_from_wire(msg))
    if kind == "MISSION_ACK":
        try:
            return MissionAck(MissionResult(msg.type), mtype)
        except ValueError:
            return MissionAck(MissionResult.ERROR, mtype)
    if kind == "MISSION_COUNT":
        return MissionCount(int(msg.count), mtype)
    if kind == "MISSION_REQUEST_LIST":
        return MissionRequestList(mtype)
    if kind == "MISSION_CLEAR_ALL":
        return MissionClearAll(mtype)
    if kind == "STATUSTEXT":
        text = msg.text if isinstance(msg.text, str) else bytes(msg.text).decode("ascii", "replace")
        return StatusText(int(msg.severity), text.rstrip("\x00"))
    return None


def send_message(mav: Any, msg: Message, target_system: int, target_component: int) -> None:
    """Encode and send one protocol message."""
    ts, tc = target_system, target_component
    if isinstance(msg, MissionCount):
        mav.mission_count_send(ts, tc, msg.count, int(msg.mission_type))
    elif isinstance(msg, MissionRequest):
        if msg.int_variant:
            mav.mission_request_int_send(ts, tc, msg.seq, int(msg.mission_type))
        else:
            mav.mission_request_send(ts, tc, msg.seq, int(msg.mission_type))
    elif isinstance(msg, MissionItemMsg):
        it = msg.item
        mav.mission_item_int_send(ts, tc, it.seq, int(it.frame), int(it.command), it.current, it.autocontinue,
                                  it.param1, it.param2, it.param3, it.param4, it.x, it.y, it.z, int(it.mission_type))
    elif isinstance(msg, MissionAck):
        mav.mission_ack_send(ts, tc, int(msg.result), int(msg.mission_type))
    elif isinstance(msg, MissionRequestList):
        mav.mission_request_list_send(ts, tc, int(msg.mission_type))
    elif isinstance(msg, MissionClearAll):
        mav.mission_clear_all_send(ts, tc, int(msg.mission_type))
    elif isinstance(msg, StatusText):
        mav.statustext_send(msg.severity, msg.text.encode("ascii", "replace")[:50])


@dataclass(frozen=True)
class Vehicle:
    """Who answered: system/component ids, MAV_TYPE, autopilot."""

    system: int
    component: int
    mav_type: int
    autopilot: int


@dataclass
class VehicleState:
    """What the vehicle's latest HEARTBEAT said, and when it last said it was not ready."""

    status: MavState = MavState.UNINIT
    base_mode: int = 0
    custom_mode: int = 0
    heartbeat_s: float = 0.0
    not_ready_s: float = -1.0
    heard_s: float = 0.0
    last_text: str = ""

    @property
    def ready(self) -> bool:
        """The heartbeat no longer says BOOT or CALIBRATING."""
        return self.heartbeat_s > 0 and self.status not in NOT_READY_STATES


#: Longest wait (s) after the first heartbeat for the rest of a heartbeat period, to hear every vehicle on a link.
SETTLE_S = 1.5


class MavlinkLink:
    """
    A GCS link to one vehicle.

    Use as a context manager; ``connect()`` waits for the autopilot's heartbeat.
    """

    def __init__(self, url: str, signing_key: bytes | None = None, source_system: int = GCS_SYSTEM,
                 source_component: int = GCS_COMPONENT) -> None:
        self.url = url
        self._key = signing_key
        self.conn = open_mavfile(url, source_system, source_component)
        if signing_key is not None:
            enable_signing(self.conn, signing_key)
        self.lock = threading.Lock()
        self.vehicle: Vehicle | None = None
        self.systems: set[int] = set()  # the system ids of every autopilot heard on the link
        self.named: int | None = None  # the system id connect() was told to reach
        self.connected_s = 0.0  # when connect() heard the vehicle (monotonic)
        self._settled = False  # whether a heartbeat period was heard before the first command (check_alone)
        self.state = VehicleState()
        self._stop = threading.Event()
        self._beat = threading.Thread(target=self._heartbeats, daemon=True)
        self._beat.start()

    def __enter__(self) -> MavlinkLink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Stop the heartbeat and close the connection."""
        self._stop.set()
        self._beat.join(timeout=2)
        close_mavfile(self.conn)

    def _heartbeats(self) -> None:
        while not self._stop.is_set():
            try:
                with self.lock:
                    self.conn.mav.heartbeat_send(MavType.GCS, MavAutopilot.INVALID, 0, 0, 0)
            except OSError:
                pass  # udpin before the first peer, or a closed socket
            self._stop.wait(1.0)

    def connect(self, timeout_s: float = 10.0, system: int | None = None, component: int | None = None) -> Vehicle:
        """
        Wait for an autopilot heartbeat (the first one unless ids are given).

        Raises
        ------
        LinkTimeout
            No autopilot heartbeat within ``timeout_s``.
        LinkError
            ``system`` was given and only other systems answered.
        """
        self.named = system
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            msg = self._read(max(0.05, end - time.monotonic()), "HEARTBEAT")
            if msg is None or msg.autopilot == MavAutopilot.INVALID or msg.type == MavType.GCS:
                continue
            sysid, compid = msg.get_srcSystem(), msg.get_srcComponent()
            if (system is not None and sysid != system) or (component is not None and compid != component):
                continue
            self.vehicle = Vehicle(sysid, compid, int(msg.type), int(msg.autopilot))
            self._note_heartbeat(msg)
            self.connected_s = time.monotonic()
            return self.vehicle
        if system is not None and self.systems:
            others = ", ".join(str(s) for s in sorted(self.systems))
            raise LinkError(f"no vehicle of system id {system} answers on {self.url} within {timeout_s:g} s; "
                            f"system(s) {others} do (--sysid)")
        raise LinkTimeout(f"autopilot HEARTBEAT on {self.url} (is the vehicle running?)", 0)

    def _hear_others(self) -> None:
        """
        Before anything is sent: listen, if the link is younger than a heartbeat period, until the connected
        vehicle's next heartbeat (or :data:`SETTLE_S` after connecting), so every vehicle on it has been heard.
        Only then: what it reads meanwhile is passed over.
        """
        v = self.vehicle
        if v is None or self.named is not None or self._settled:
            return
        self._settled = True
        end = self.connected_s + SETTLE_S
        while time.monotonic() < end:
            msg = self._read(max(0.05, end - time.monotonic()), "HEARTBEAT")
            if msg is not None and msg.get_srcSystem() == v.system and msg.get_srcComponent() == v.component:
                self._note_heartbeat(msg)
                if time.monotonic() - self.connected_s > 0.5:
                    return

    def check_alone(self, stage: str = "") -> None:
        """
        Refuse to go on when vehicles of other system ids were heard on this link and none was named
        (``connect(system=...)``, the CLI's ``--sysid``): a command cannot know it reached the one meant.

        Raises
        ------
        VehicleAmbiguous
        """
        self._hear_others()
        if self.named is None and self.vehicle is not None and len(self.systems) > 1:
            raise VehicleAmbiguous(self.url, sorted(self.systems), self.vehicle.system, stage)

    @property
    def target(self) -> Vehicle:
        """The connected vehicle."""
        if self.vehicle is None:
            raise LinkError("not connected: call connect() first")
        return self.vehicle

    def port(self) -> MavlinkPort:
        """The mission-protocol view of this link."""
        return MavlinkPort(self)

    def _note_heartbeat(self, msg: Any) -> None:
        try:
            status = MavState(msg.system_status)
        except ValueError:
            status = MavState.UNINIT
        now = time.monotonic()
        self.state.status, self.state.heartbeat_s = status, now
        self.state.base_mode, self.state.custom_mode = int(msg.base_mode), int(msg.custom_mode)
        if status in NOT_READY_STATES:
            self.state.not_ready_s = now

    def recv(self, types: set[str] | None, timeout_s: float) -> Any:
        """
        The next message from the vehicle of the given types, or None after ``timeout_s``.

        Every message read passes here, so the vehicle's heartbeat state stays current
        whichever types the caller waits for.
        """
        end = time.monotonic() + timeout_s
        v = self.target
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return None
            msg = self._read(left)
            if msg is None:
                return None
            kind = msg.get_type()
            if kind == "BAD_DATA" or msg.get_srcSystem() != v.system:
                continue
            self.state.heard_s = time.monotonic()
            if kind == "STATUSTEXT":
                self.state.last_text = str(msg.text).rstrip("\x00")
            if kind == "HEARTBEAT" and msg.get_srcComponent() == v.component:
                self._note_heartbeat(msg)
            if types and kind not in types:
                continue
            tgt = getattr(msg, "target_system", None)
            if tgt not in (None, 0, self.conn.source_system):
                continue
            return msg

    def _read(self, timeout_s: float, kind: str | None = None) -> Any:
        """One message from the connection (pymavlink's ``recv_match``), a broken connection as LinkLost."""
        try:
            msg = self.conn.recv_match(type=kind, blocking=True, timeout=timeout_s)
            if msg is not None and msg.get_type() == "HEARTBEAT" and msg.autopilot != MavAutopilot.INVALID \
                    and msg.type != MavType.GCS:
                self.systems.add(msg.get_srcSystem())  # every autopilot heard here, for check_alone
            return msg
        except LinkLost:
            raise
        except OSError as exc:  # a reset socket, a serial device unplugged (SerialException is an OSError)
            raise LinkLost(self.url, exc.strerror or str(exc) or type(exc).__name__) from None

    def reconnect(self, timeout_s: float = 60.0, progress: Any = None) -> Vehicle:
        """
        Open the connection again and wait for the same vehicle's heartbeat (after a reboot or a dropped link).

        A TCP vehicle that rebooted listens again once it is up: the connection is re-opened every half second
        until ``timeout_s``. UDP and serial links keep their socket or device and wait for the heartbeat.

        Raises
        ------
        LinkLost
            The vehicle did not come back within ``timeout_s``.
        """
        system = self.vehicle.system if self.vehicle else None
        component = self.vehicle.component if self.vehicle else None
        end = time.monotonic() + timeout_s
        last = "no heartbeat"
        while time.monotonic() < end:
            if self.url.startswith(("tcp:", "tcpin:")) or not self._alive():
                try:
                    fresh = open_mavfile(self.url, self.conn.source_system, self.conn.source_component)
                except LinkError as exc:
                    last = str(exc)
                    time.sleep(0.5)
                    continue
                if self._key is not None:
                    enable_signing(fresh, self._key)
                with self.lock:
                    old, self.conn = self.conn, fresh
                close_mavfile(old)
            try:
                self.state = VehicleState()
                named = self.named
                vehicle = self.connect(min(5.0, max(0.1, end - time.monotonic())), system, component)
                self.named = named  # the same vehicle again, not one the user named
                return vehicle
            except LinkLost as exc:
                last = exc.reason
                time.sleep(0.5)
            except LinkTimeout:
                last = "no heartbeat"
        raise LinkLost(self.url, f"the vehicle did not come back within {timeout_s:g} s ({last})")

    def _alive(self) -> bool:
        """Whether the connection still has its socket or device (pymavlink sets ``port`` None on a closed one)."""
        return getattr(self.conn, "port", True) is not None

    def wait_ready(self, timeout_s: float = 30.0) -> bool:
        """
        Wait until the vehicle's heartbeat leaves BOOT/CALIBRATING; True if it had to wait.

        Raises
        ------
        LinkTimeout
            Still not ready after ``timeout_s``.
        """
        if self.state.ready:
            return False
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            self.recv({"HEARTBEAT"}, min(1.0, max(0.0, end - time.monotonic())))
            if self.state.ready:
                return True
        raise LinkTimeout(f"a HEARTBEAT saying it is ready (it still says {self.state.status.name} after {timeout_s:g} s)", 0)

    def silent_for_s(self) -> float:
        """Seconds since anything at all was heard from the vehicle."""
        heard = max(self.state.heard_s, self.state.heartbeat_s)
        return time.monotonic() - heard if heard > 0 else 0.0

    def last_text(self) -> str:
        """The vehicle's latest STATUSTEXT."""
        return self.state.last_text

    def not_ready_since(self, t_s: float) -> bool:
        """Whether a heartbeat at or after monotonic time ``t_s`` (or the latest one) said it was not ready."""
        return self.state.not_ready_s >= t_s or not self.state.ready

    def send(self, fn_name: str, *args: Any) -> None:
        """Call a pymavlink ``*_send`` method under the send lock."""
        with self.lock, self.lost_as_link_lost():
            getattr(self.conn.mav, fn_name)(*args)

    @contextlib.contextmanager
    def lost_as_link_lost(self) -> Any:
        """Turn an operating-system error on the connection into :class:`LinkLost`."""
        try:
            yield
        except LinkLost:
            raise
        except OSError as exc:
            raise LinkLost(self.url, exc.strerror or str(exc) or type(exc).__name__) from None

    def command(self, cmd: MavCmd, *params: float, timeout_s: float = 3.0, retries: int = 6) -> tuple[MavResult, list[str]]:
        """
        COMMAND_LONG with retries; the COMMAND_ACK result and any STATUSTEXT seen meanwhile.

        Six re-sends: through a radio losing 20 % each way one try fails 36 % of the time, so four tries (the
        earlier default) failed 1.7 % of commands; seven fail under 0.1 %. The commands sent (modes, arming,
        mission start, current item) do the same thing when repeated.
        """
        v = self.target
        p = list(params) + [0.0] * (7 - len(params))
        texts: list[str] = []
        for attempt in range(retries + 1):
            self.send("command_long_send", v.system, v.component, int(cmd), attempt, *p)
            end = time.monotonic() + timeout_s
            while time.monotonic() < end:
                msg = self.recv({"COMMAND_ACK", "STATUSTEXT"}, end - time.monotonic())
                if msg is None:
                    break
                if msg.get_type() == "STATUSTEXT":
                    texts.append(str(msg.text).rstrip("\x00"))
                elif msg.command == int(cmd):
                    return MavResult(msg.result), texts
        raise LinkTimeout(f"COMMAND_ACK for {cmd.name}", retries)

    def _param_exchange(self, name: str, send: Any, timeout_s: float, retries: int) -> float:
        """Send (``send()``) until the PARAM_VALUE of ``name`` comes back; its value."""
        for _ in range(retries + 1):
            send()
            end = time.monotonic() + timeout_s
            while time.monotonic() < end:
                msg = self.recv({"PARAM_VALUE"}, end - time.monotonic())
                if msg is None:
                    break
                pid = msg.param_id if isinstance(msg.param_id, str) else msg.param_id.decode()
                if pid.rstrip("\x00") == name:
                    return float(msg.param_value)
        raise LinkTimeout(f"PARAM_VALUE for {name}", retries)

    def get_param(self, name: str, timeout_s: float = 1.0, retries: int = 2) -> float:
        """PARAM_REQUEST_READ by name; the vehicle's value."""
        v = self.target
        return self._param_exchange(
            name, lambda: self.send("param_request_read_send", v.system, v.component, name.encode("ascii"), -1),
            timeout_s, retries)

    def set_param(self, name: str, value: float, timeout_s: float = 2.0, retries: int = 5) -> float:
        """PARAM_SET, then the PARAM_VALUE read back; returns the vehicle's value (sent again up to ``retries``
        times: a link that drops one datagram in five loses a set and its answer about one time in three)."""
        v = self.target
        return self._param_exchange(
            name, lambda: self.send("param_set_send", v.system, v.component, name.encode("ascii"), float(value),
                                      MavParamType.REAL32),
            timeout_s, retries)


class MavlinkPort:
    """The :class:`~usvmission.mission_protocol.MissionPort` of a link."""

    def __init__(self, link: MavlinkLink) -> None:
        self.link = link

    def send(self, msg: Message) -> None:
        """Send one protocol message to the vehicle."""
        v = self.link.target
        with self.link.lock, self.link.lost_as_link_lost():
            send_message(self.link.conn.mav, msg, v.system, v.component)

    def receive(self, timeout_s: float) -> Message | None:
        """The next protocol message, or None after ``timeout_s``."""
        end = time.monotonic() + timeout_s
        while True:
            msg = self.link.recv(_MISSION_TYPES, max(0.0, end - time.monotonic()))
            if msg is None:
                return None
            out = message_from_wire(msg)
            if out is not None:
                return out
