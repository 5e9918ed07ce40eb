"""
How ArduPilot Rover takes a new mission while in AUTO: a probe of a real SITL, for the README's "Amend" section.

    ARDUROVER=../shared/sitl/ardupilot-rover-4.6.2/bin/ardurover .venv/bin/python sitl/probe_auto_upload.py MODE

MODE is what is done on leg 3 of a 4-leg mission: ``whole`` (another mission), ``same`` (the same one again),
``prefix`` (items before the current one kept, a new rest), ``short`` (fewer items than the current index),
``partial`` (MISSION_WRITE_PARTIAL_LIST 3..4), ``setcur`` (MISSION_SET_CURRENT 1), ``fence`` (a new fence with
FENCE_ENABLE 1). It prints MISSION_CURRENT, STATUSTEXT, the speed and the position as the boat goes on.
"""
import math
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("ARDUROVER", str(Path(__file__).resolve().parents[2] / "shared/sitl/ardupilot-rover-4.6.2/bin/ardurover"))
from usvmission.sim import ardupilot
from usvmission.vehicle.link import MavlinkLink
from usvmission.vehicle.transfer import upload_and_verify
from usvmission.vehicle.operations import start_mission, vehicle_position
from usvmission.mission.items import Mission, MissionItem, renumber, waypoint
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.geo import metric_frame
HOME = (21.83, 112.663)
F = metric_frame(HOME[1], HOME[0])
def at(x, y):
    lon, lat = F.to_lonlat([x], [y]); return float(lat[0]), float(lon[0])
def xy(lat, lon):
    x, y = F.to_xy([lon], [lat]); return float(x[0]), float(y[0])
def mission(pts, home=HOME):
    h = MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=round(home[0]*1e7), y=round(home[1]*1e7))
    return Mission(home[0], home[1], renumber([h]+[waypoint(*at(*p), 0.0, 5.0) for p in pts], MissionType.MISSION))
mode = sys.argv[1]
sim = ardupilot.start(*HOME, speedup=5, instance=37, workdir=Path(__import__("tempfile").mkdtemp()))
try:
    link = MavlinkLink(sim.url); link.connect(timeout_s=30)
    A = mission([(0, 3), (300, 0), (300, 300), (0, 300), (0, 0)])
    if mode == "fence":
        from dataclasses import replace as rp
        def sq0(h):
            pts = [at(-h, -h), at(h, -h), at(h, h), at(-h, h)]
            return renumber([MissionItem(0, MavFrame.GLOBAL, MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION, param1=4, x=round(a*1e7), y=round(b*1e7)) for a, b in pts], MissionType.FENCE)
        A = rp(A, fence=sq0(500))
        print("FENCE", link.set_param("FENCE_TYPE", 4), link.set_param("FENCE_ACTION", 2), link.set_param("FENCE_ENABLE", 1))
    upload_and_verify(link.port(), A, readiness=link)
    from usvmission.vehicle.operations import StartCheck; print(start_mission(link, ready_timeout_s=120, check=StartCheck(25.0, lambda a, b: None)))
    t0 = time.monotonic(); cur = None; uploaded = None
    log = []
    while time.monotonic() - t0 < 120:
        m = link.recv({"MISSION_CURRENT", "GLOBAL_POSITION_INT", "NAV_CONTROLLER_OUTPUT", "STATUSTEXT", "HEARTBEAT", "MISSION_ITEM_REACHED"}, 1.0)
        if m is None: continue
        t = time.monotonic() - t0
        k = m.get_type()
        if k == "MISSION_CURRENT" and uploaded is not None and not getattr(sys, "_shown", 0):
            sys._shown = 1; print(m.to_dict())
        if k == "HEARTBEAT" and m.get_srcSystem()==1 and m.get_srcComponent()==1 and uploaded is not None and int(t*2)%10==0:
            print(f"{t:6.1f} HB mode {m.custom_mode}")
        if k == "MISSION_CURRENT":
            if m.seq != cur: print(f"{t:6.1f} MISSION_CURRENT {m.seq} total={getattr(m,'total',None)} state={getattr(m,'mission_state',None)} mode={getattr(m,'mission_mode',None)}"); cur = m.seq
        elif k == "STATUSTEXT": print(f"{t:6.1f} TEXT {m.text}")
        elif k == "MISSION_ITEM_REACHED": print(f"{t:6.1f} REACHED {m.seq}")
        elif k == "HEARTBEAT" and m.get_srcSystem()==1 and m.get_srcComponent()==1:
            pass
        elif k == "NAV_CONTROLLER_OUTPUT":
            log.append((t, m.target_bearing, m.wp_dist))
        elif k == "GLOBAL_POSITION_INT":
            p = xy(m.lat/1e7, m.lon/1e7)
            if int(t*2) % 10 == 0: pass
            last = (t, p, m.vx/100, m.vy/100)
            if cur == 3 and uploaded is None and p[1] > 100:
                print(f"{t:6.1f} at {p[0]:.0f},{p[1]:.0f}: uploading B")
                t1 = time.monotonic()
                if mode == "short":
                    B = mission([(250, 200)], home=(m.lat/1e7, m.lon/1e7))
                    upload_and_verify(link.port(), B, readiness=link, fence=False, rally=False)
                elif mode == "whole":
                    B = mission([(250, 200), (-100, 200), (-100, -100)], home=(m.lat/1e7, m.lon/1e7))
                    upload_and_verify(link.port(), B, readiness=link, fence=False, rally=False)
                elif mode in ("prefix", "same"):
                    new = mission([(300, 300), (0, 300), (0, 0)] if mode == "same" else [(350, 150), (350, 250), (-50, 250), (-50, 0)])
                    from dataclasses import replace as rp
                    B = rp(A, items=renumber(list(A.items[:3]) + list(new.items[1:]), MissionType.MISSION))
                    upload_and_verify(link.port(), B, readiness=link, fence=False, rally=False)
                elif mode == "partial":
                    new = mission([(350, 150), (350, 250)])
                    v = link.target
                    link.send("mission_write_partial_list_send", v.system, v.component, 3, 4, 0)
                    tt = time.monotonic()
                    while time.monotonic() - tt < 5:
                        r = link.recv({"MISSION_REQUEST", "MISSION_REQUEST_INT", "MISSION_ACK", "STATUSTEXT"}, 1.0)
                        if r is None: continue
                        print("   ", r)
                        if r.get_type().startswith("MISSION_REQUEST"):
                            it = new.items[r.seq - 2]
                            link.send("mission_item_int_send", v.system, v.component, r.seq, int(it.frame), int(it.command), 0, 1, it.param1, it.param2, it.param3, 0, it.x, it.y, 0.0, 0)
                        if r.get_type() == "MISSION_ACK": break
                elif mode == "setcur":
                    v = link.target
                    link.send("mission_set_current_send", v.system, v.component, 1)
                elif mode == "fence":
                    def sq(h):
                        pts = [at(-h, -h), at(h, -h), at(h, h), at(-h, h)]
                        return renumber([MissionItem(0, MavFrame.GLOBAL, MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION, param1=4, x=round(a*1e7), y=round(b*1e7)) for a, b in pts], MissionType.FENCE)
                    from dataclasses import replace as rp
                    B = rp(A, fence=sq(600))
                    upload_and_verify(link.port(), B, readiness=link, fence=True, rally=False)
                uploaded = time.monotonic() - t1
                print(f"{time.monotonic()-t0:6.1f} upload took {uploaded:.2f}s")
            if uploaded is not None and t < 25:
                print(f"   {t:6.2f} speed {math.hypot(m.vx, m.vy)/100:.2f}")
            if uploaded is not None and int(t) % 3 == 0 and abs(t-int(t))<0.3:
                nb = log[-1] if log else None
                print(f"{t:6.1f} pos {p[0]:.0f},{p[1]:.0f} v {m.vx/100:.1f},{m.vy/100:.1f} nav {nb}")
            if uploaded is not None and t > 80: break
finally:
    sim.stop()
