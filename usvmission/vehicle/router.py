"""
The ground-station bridge: one program owns the vehicle's link and shares it with every ground station.

Frames are forwarded byte for byte (signed frames pass untouched, MAVLink 1 and 2 mixed) between the vehicle
link and each ``--out`` endpoint, by MAVLink's routing rules: a frame addressed to a system goes where that
system was last heard from, a broadcast (or a frame for a system not yet heard) goes everywhere, and nothing
goes back to the endpoint it came from. usvmission's own commands connect to a local endpoint of the bridge
(``udpin:127.0.0.1:14560`` by default) with their own GCS system id, so their mission transfers are addressed to
them and never confuse another GCS.

After a mission upload the vehicle ACCEPTED, every other ground station is told (STATUSTEXT) that the mission
changed; QGroundControl also sees the vehicle's MISSION_CURRENT ``total`` change and offers to re-read it. With
a watch (``--chart``, ``--plan``) the bridge raises a STATUSTEXT to every GCS when the vehicle comes within the
hazard clearance of a charted danger or leaves the planned corridor.

With an NMEA output (``--nmea-out udpout:HOST:PORT``; OpenCPN listens on UDP 10110) the bridge also sends RMC,
GGA, VTG and HDT sentences from the vehicle's telemetry once a second, and, given a plan, the active route as WPL
and RTE sentences (:mod:`usvmission.vehicle.nmea`).

Several vehicles may share the link (a multipoint radio, or SITL instances sending to one UDP port), each with its
own SYSID_THISMAV, and the bridge may hold several vehicle links (``--connect`` again): every vehicle is forwarded
to every GCS, each is watched on its own (its warnings under its own system id, its own plan's corridor and route
with ``--plan SYSID:FILE``), and the NMEA output follows one of them (``--nmea-sysid``, by default the first heard).

An endpoint that fails (a GCS gone, a serial port unplugged) is counted and reopened; the bridge keeps running.
"""

from __future__ import annotations

import select
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from usvmission.errors import LinkError
from usvmission.vehicle.link import CONNECTION, CONNECTION_FORMS, close_mavfile
from usvmission.vehicle.nmea import NmeaFeed

if TYPE_CHECKING:
    from usvmission.traffic.feed import AisFeed
    from usvmission.traffic.live import AisWatch

#: Where usvmission's own commands reach the bridge (they connect with ``udpout:127.0.0.1:14560``).
DEFAULT_LOCAL = "udpin:127.0.0.1:14560"
#: The component id the bridge's own STATUSTEXT carry (MAV_COMP_ID_ONBOARD_COMPUTER), under the vehicle's system id.
BRIDGE_COMPONENT = 191
#: The bridge's own system id for its heartbeat to the vehicle (usvmission's GCS uses 240, QGC 255, MAVSDK 245).
BRIDGE_SYSTEM = 239
MAV_TYPE_ONBOARD_CONTROLLER = 18
MAV_AUTOPILOT_INVALID = 8
MAV_SEVERITY_WARNING = 4
MAV_SEVERITY_NOTICE = 5
MISSION_ACK_ACCEPTED = 0
#: A udpin endpoint's peer not heard for this long (s) is no longer sent to (GCSs and our commands beat at 1 Hz).
UDP_PEER_S = 10.0
#: Seconds between two judgements of the AIS traffic (positions may come at 10 Hz and more).
AIS_JUDGE_S = 1.0
MAV_TYPE_GCS = 6
#: A position check: (lat, lon) -> a short warning (at most 50 characters, a STATUSTEXT), or None.
Watch = Callable[[float, float], str | None]
#: A mission's waypoints ``(seq, lat, lon)``.
RoutePoints = list[tuple[int, float, float]]


@dataclass
class Watched:
    """What the bridge keeps of one vehicle on its link(s)."""

    sysid: int
    #: The last warning said for it (said again only once it changes).
    warned: str | None = None
    #: Its MISSION_CURRENT.
    mission_seq: int = 0
    ais_judged_s: float = 0.0


@dataclass
class EndpointStats:
    """Frames and bytes through one endpoint."""

    frames_in: int = 0
    frames_out: int = 0
    bytes_in: int = 0
    bytes_out: int = 0
    drops: int = 0
    parse_errors: int = 0
    reopens: int = 0


@dataclass
class Endpoint:
    """One link of the bridge: the vehicle's or a ground station's."""

    name: str
    url: str
    conn: Any = None
    parser: Any = None
    stats: EndpointStats = field(default_factory=EndpointStats)
    retry_at_s: float = 0.0

    def open(self) -> None:
        """(Re)open the connection; failures are left to the next retry."""
        from pymavlink import mavutil
        from pymavlink.dialects.v20 import ardupilotmega as v20

        self.close()
        # a udpin endpoint forgets a peer not heard for UDP_PEER_S (a finished usvmission command, a closed GCS):
        # else every frame is still sent to every peer it ever had
        self.conn = mavutil.mavlink_connection(self.url, autoreconnect=False, source_system=0, udp_timeout=UDP_PEER_S)
        self.parser = v20.MAVLink(None)
        self.parser.robust_parsing = True
        self.parser.signing.allow_unsigned_callback = lambda mav, msg_id: True  # forward signed frames untouched

    def close(self) -> None:
        if self.conn is not None:
            close_mavfile(self.conn)
        self.conn = None

    def fileno(self) -> int | None:
        fd = getattr(self.conn, "fd", None)
        return fd if isinstance(fd, int) and fd >= 0 else None

    def read(self) -> list[Any]:
        """The frames waiting on this endpoint, parsed (raw bytes kept in each message)."""
        data = self.conn.recv()
        if not data:
            return []
        self.stats.bytes_in += len(data)
        msgs = self.parser.parse_buffer(bytes(data)) or []
        good: list[Any] = []
        for m in msgs:
            if m.get_type() == "BAD_DATA":
                if self.stats.frames_in or good:  # before the first frame: a stream joined mid-frame, not an error
                    self.stats.parse_errors += 1
            else:
                good.append(m)
        self.stats.frames_in += len(good)
        return good

    def write(self, buf: bytes) -> None:
        """Send one frame; a peer that is not there (yet) counts as a drop."""
        if self.conn is None:
            self.stats.drops += 1
            return
        try:
            self.conn.write(buf)
        except OSError:
            self.stats.drops += 1
            return
        self.stats.frames_out += 1
        self.stats.bytes_out += len(buf)


class Router:
    """
    Forward MAVLink frames between a vehicle link and ground-station endpoints.

    Parameters
    ----------
    vehicle_url
        The vehicle's link, as pymavlink opens it (serial, UDP, TCP), or several links (one vehicle each, or
        several on one).
    out_urls
        Ground-station endpoints (``udpout:127.0.0.1:14550`` for QGC on this machine, ``udpin:`` for a remote
        GCS, ``tcpin:``).
    local_url
        The endpoint for usvmission's own commands (None: none).
    watch
        Checked on every vehicle's positions; its warnings go to every GCS as STATUSTEXT (under that vehicle's
        system id) and to ``notify``.
    watches
        A check for one vehicle only, by its system id (its plan's corridor), after ``watch``.
    notify
        Called with each line the bridge has to say (warnings, mission changes).
    nmea_out, nmea
        ``udpout:HOST:PORT`` to send NMEA 0183 to, and the feed that makes the sentences.
    ais, ais_feed
        The traffic watch and its AIS source: every line read is judged and, with ``nmea_out``, forwarded to
        the chart plotter as it came; a target under the CPA limits is warned of to every GCS.
    route
        The mission's waypoints ``(seq, lat, lon)``: the CPA is also judged along the part still to sail.
    routes
        A vehicle's own mission waypoints, by its system id (instead of ``route`` for it).
    nmea_sysid
        The vehicle the NMEA output follows (None: the first one heard).
    """

    def __init__(self, vehicle_url: str | list[str], out_urls: list[str], local_url: str | None = DEFAULT_LOCAL,
                 watch: Watch | None = None, notify: Callable[[str], None] | None = None,
                 nmea_out: str | None = None, nmea: NmeaFeed | None = None, ais: AisWatch | None = None,
                 ais_feed: AisFeed | None = None, route: RoutePoints | None = None,
                 watches: dict[int, Watch] | None = None, routes: dict[int, RoutePoints] | None = None,
                 nmea_sysid: int | None = None) -> None:
        urls = [vehicle_url] if isinstance(vehicle_url, str) else list(vehicle_url)
        if not urls:
            raise LinkError("the bridge needs a vehicle link (--connect)")
        self.vehicles = [Endpoint("vehicle" if len(urls) == 1 else f"vehicle{k + 1}", url) for k, url in enumerate(urls)]
        self.vehicle = self.vehicles[0]
        self.gcs = [Endpoint(f"out{k + 1}", url) for k, url in enumerate(out_urls)]
        if local_url:
            self.gcs.append(Endpoint("usvmission", local_url))
        self.endpoints = [*self.vehicles, *self.gcs]
        for ep in self.endpoints:  # the link's own check: a typo must not open a log file or a wrong socket
            if not CONNECTION.match(ep.url):
                raise LinkError(f"{ep.name} {ep.url!r} is not a connection string; use {CONNECTION_FORMS}")
        self.seen: dict[int, Endpoint] = {}
        #: The vehicles heard, by system id, in the order first heard.
        self.watched: dict[int, Watched] = {}
        self.watch = watch
        self.watches = dict(watches or {})
        self.notify = notify
        self.encoders: dict[int, Any] = {}
        self.beat_at_s = 0.0
        self.beat: Any = None
        self.nmea = nmea or (NmeaFeed() if nmea_out else None)
        self.nmea_addr: tuple[str, int] | None = None
        self.nmea_sock: socket.socket | None = None
        self.nmea_sent = 0
        self.ais = ais
        self.ais_feed = ais_feed
        self.ais_retry_at_s = 0.0
        self.mission_route = route or []
        self.routes = dict(routes or {})
        self.nmea_sysid = nmea_sysid
        if nmea_out:
            host, sep, port = nmea_out.removeprefix("udpout:").rpartition(":")
            if not nmea_out.startswith("udpout:") or not sep or not port.isdigit():
                raise LinkError(f"--nmea-out {nmea_out!r} is not udpout:HOST:PORT (OpenCPN listens on UDP 10110)")
            self.nmea_addr = (host, int(port))
            self.nmea_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        for ep in self.endpoints:
            try:
                ep.open()
            except (OSError, ValueError) as exc:
                for other in self.endpoints:
                    other.close()
                raise LinkError(f"cannot open {ep.url} ({ep.name}): {getattr(exc, 'strerror', None) or exc}") from None

    def close(self) -> None:
        """Close every endpoint."""
        for ep in self.endpoints:
            ep.close()
        if self.nmea_sock is not None:
            self.nmea_sock.close()
        if self.ais_feed is not None:
            self.ais_feed.close()

    # ------------------------------------------------------------------ routing
    def route(self, src: Endpoint, msg: Any) -> None:
        """Forward one frame by MAVLink's rules."""
        sysid = msg.get_srcSystem()
        self.seen[sysid] = src
        buf = bytes(msg.get_msgbuf())
        target = int(getattr(msg, "target_system", 0) or 0)
        dest = self.seen.get(target) if target else None
        if dest is not None:
            if dest is not src:
                dest.write(buf)
        else:
            for ep in self.endpoints:
                if ep is not src:
                    ep.write(buf)
        if src in self.vehicles:
            self._from_vehicle(msg, target)

    @property
    def vehicle_system(self) -> int | None:
        """The first vehicle heard (None before any)."""
        return next(iter(self.watched), None)

    def _from_vehicle(self, msg: Any, target: int) -> None:
        kind = msg.get_type()
        sysid = int(msg.get_srcSystem()) if hasattr(msg, "get_srcSystem") else 1
        if kind == "HEARTBEAT" and sysid not in self.watched and msg.type != MAV_TYPE_GCS:
            self.watched[sysid] = Watched(sysid)
        me = self.watched.get(sysid) or Watched(sysid)
        followed = self.nmea_sysid if self.nmea_sysid is not None else self.vehicle_system
        if self.nmea is not None and (followed is None or sysid == followed):
            self.nmea.update(msg)
            self._send_nmea()
        if kind == "MISSION_ACK" and msg.type == MISSION_ACK_ACCEPTED and target:
            uploader = self.seen.get(target)
            what = {0: "mission", 1: "fence", 2: "rally points"}.get(int(getattr(msg, "mission_type", 0)), "mission")
            text = f"{what} changed by GCS {target}: re-read it"
            self.say(text, MAV_SEVERITY_NOTICE, exclude=uploader, sysid=sysid)
        elif kind == "MISSION_CURRENT":
            me.mission_seq = int(msg.seq)
        elif kind == "GLOBAL_POSITION_INT" and (msg.lat or msg.lon):  # 0, 0: no fix yet
            checks = [w for w in (self.watch, self.watches.get(sysid)) if w is not None]
            if checks:
                lat, lon = msg.lat / 1e7, msg.lon / 1e7
                note = next((n for n in (check(lat, lon) for check in checks) if n), None)
                if note and note != me.warned:
                    self.say(self._named(sysid, note), MAV_SEVERITY_WARNING, sysid=sysid)
                me.warned = note
            if self.ais is not None:
                self._judge_traffic(msg, me)

    def _named(self, sysid: int, note: str) -> str:
        """A warning about one vehicle, its system id in front where the bridge serves several (or watches one
        vehicle's own plan)."""
        return f"{sysid}: {note}" if len(self.watched) > 1 or self.watches or self.routes else note

    def _judge_traffic(self, msg: Any, me: Watched) -> None:
        """A vehicle's CPA with every AIS target, at most once a second."""
        from usvmission.traffic.encounter import OwnShip

        now = time.monotonic()
        if self.ais is None or now - me.ais_judged_s < AIS_JUDGE_S:
            return
        me.ais_judged_s = now
        own = OwnShip(msg.lat / 1e7, msg.lon / 1e7, msg.vy / 100.0, msg.vx / 100.0, now)
        route = self.routes.get(me.sysid, self.mission_route)
        ahead = [(lat, lon) for seq, lat, lon in route if seq >= me.mission_seq]
        for enc in self.ais.judge(own, ahead):
            self.say(self._named(me.sysid, enc.short()), MAV_SEVERITY_WARNING, sysid=me.sysid)

    def _read_ais(self) -> None:
        """The feed's waiting lines: judged, and forwarded to the chart plotter as they came."""
        if self.ais_feed is None or self.ais is None:
            return
        try:
            lines = self.ais_feed.read_lines()
        except OSError as exc:
            self.ais_feed.close()
            self.ais_retry_at_s = time.monotonic() + 1.0
            if self.notify:
                self.notify(f"AIS feed {self.ais_feed.url} lost: {getattr(exc, 'strerror', None) or exc}; reopening")
            return
        now = time.monotonic()
        for line in lines:
            self.ais.feed(line, now)
            if self.nmea_sock is not None and self.nmea_addr is not None and line.startswith(("!", "\\")):
                try:
                    self.nmea_sock.sendto((line + "\r\n").encode("ascii", "replace"), self.nmea_addr)
                    self.nmea_sent += 1
                except OSError:
                    pass

    def _send_nmea(self) -> None:
        if self.nmea is None or self.nmea_sock is None or self.nmea_addr is None:
            return
        for line in self.nmea.due(time.monotonic()):
            try:
                self.nmea_sock.sendto(line.encode("ascii"), self.nmea_addr)
                self.nmea_sent += 1
            except OSError:
                pass  # nobody listening yet: a chart plotter may start later

    def say(self, text: str, severity: int, exclude: Endpoint | None = None, sysid: int | None = None) -> None:
        """A STATUSTEXT from the bridge (under vehicle ``sysid``'s system id, by default the first vehicle's) to
        every GCS, and a line to ``notify``."""
        from pymavlink.dialects.v20 import ardupilotmega as v20

        if self.notify:
            self.notify(text)
        system = sysid or self.vehicle_system or 1
        encoder = self.encoders.get(system)
        if encoder is None:
            encoder = self.encoders[system] = v20.MAVLink(None, srcSystem=system, srcComponent=BRIDGE_COMPONENT)
        buf = encoder.statustext_encode(severity, text.encode("ascii", "replace")[:50]).pack(encoder)
        for ep in self.gcs:
            if ep is not exclude:
                ep.write(buf)

    # ------------------------------------------------------------------ loop
    def step(self, timeout_s: float = 0.05) -> int:
        """Wait up to ``timeout_s`` for frames, forward them; the number forwarded."""
        now = time.monotonic()
        for ep in self.endpoints:
            if ep.conn is None and now >= ep.retry_at_s:
                try:
                    ep.open()
                    ep.stats.reopens += 1
                except (OSError, ValueError):
                    ep.retry_at_s = now + 1.0
        if now >= self.beat_at_s:  # a UDP/TCP vehicle starts talking once it has heard a peer
            self.beat_at_s = now + 1.0
            self._heartbeat()
        fds: dict[int, Any] = {fd: ep for ep in self.endpoints if (fd := ep.fileno()) is not None}
        if self.ais_feed is not None:
            self._tend_ais(now)
            if (afd := self.ais_feed.fileno()) is not None:
                fds[afd] = self.ais_feed
        try:
            ready, _, _ = select.select(list(fds), [], [], timeout_s)
        except (OSError, ValueError):
            ready = []
        count = 0
        for fd in ready:
            ep = fds[fd]
            if ep is self.ais_feed:
                self._read_ais()
                continue
            try:
                frames = ep.read()
            except (OSError, EOFError) as exc:  # a serial port unplugged, a TCP peer gone: reopen later
                self._lost(ep, exc)
                continue
            for msg in frames:
                self.route(ep, msg)
                count += 1
        return count

    def _tend_ais(self, now: float) -> None:
        """Reopen a lost AIS feed; say what the watch has to say (a silent feed)."""
        from usvmission.errors import AisFeedError

        if self.ais_feed is not None and self.ais_feed.conn is None and now >= self.ais_retry_at_s:
            try:
                self.ais_feed.open()
            except AisFeedError:
                self.ais_retry_at_s = now + 2.0
        if self.ais is not None:
            for note in self.ais.tick(now):
                self.say(note, MAV_SEVERITY_NOTICE)

    def _heartbeat(self) -> None:
        from pymavlink.dialects.v20 import ardupilotmega as v20

        if self.beat is None:
            self.beat = v20.MAVLink(None, srcSystem=BRIDGE_SYSTEM, srcComponent=BRIDGE_COMPONENT)
        beat = self.beat.heartbeat_encode(MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID, 0, 0, 0).pack(self.beat)
        for vehicle in self.vehicles:
            vehicle.write(beat)

    def _lost(self, ep: Endpoint, exc: BaseException) -> None:
        ep.close()
        ep.retry_at_s = time.monotonic() + 1.0
        if self.notify:
            self.notify(f"{ep.name} ({ep.url}) lost: {getattr(exc, 'strerror', None) or exc}; reopening")

    def run(self, stop: Callable[[], bool], stats: Callable[[str], None] | None = None, stats_every_s: float = 5.0) -> None:
        """Forward until ``stop()``; a statistics line to ``stats`` every ``stats_every_s``."""
        next_stats = time.monotonic() + stats_every_s
        while not stop():
            self.step()
            if stats and time.monotonic() >= next_stats:
                next_stats = time.monotonic() + stats_every_s
                stats(self.stats_line())

    def stats_line(self) -> str:
        """Frames in/out per endpoint, drops, parse errors."""
        parts = []
        for ep in self.endpoints:
            s = ep.stats
            extra = "".join([f" drop {s.drops}" if s.drops else "", f" bad {s.parse_errors}" if s.parse_errors else "",
                             f" reopened {s.reopens}" if s.reopens else ""])
            parts.append(f"{ep.name} in {s.frames_in} out {s.frames_out}{extra}")
        return " | ".join(parts)
