"""A swarm sequence on four Crazyflies (examples/swarm/hl-commander-swarm.py and
swarm_sequence.py): LED bitmask, mocap extpos, reset_estimators, take-off, go-to, land; then
the mocap poses as ground truth."""

import json
import sys
import threading
import time

import cflib.crtp
import motioncapture
from cflib.crazyflie.swarm import CachedCfFactory, Swarm

VRPN, CACHE, URIS = sys.argv[1], sys.argv[2], sys.argv[3:]
BODIES = {uri: f"cf{n + 1}" for n, uri in enumerate(URIS)}
latest = {}
stop = threading.Event()
result = {}


def mocap_thread(swarm):
    mocap = motioncapture.connect("vrpn", {"hostname": VRPN})
    while not stop.is_set():
        mocap.waitForNextFrame()
        for name, body in mocap.rigidBodies.items():
            latest[name] = [float(v) for v in body.position]
        for uri, scf in swarm._cfs.items():
            position = latest.get(BODIES[uri])
            if position is not None:
                scf.cf.extpos.send_extpos(*position)
    del mocap


def light_check(scf):
    scf.cf.param.set_value("led.bitmask", 255)
    time.sleep(0.5)
    result.setdefault("bitmask", {})[scf.cf.link_uri] = int(scf.cf.param.get_value("led.bitmask"))
    scf.cf.param.set_value("led.bitmask", 0)


def take_off(scf):
    scf.cf.high_level_commander.takeoff(0.5, 2.0)


def go_to(scf):
    scf.cf.high_level_commander.go_to(0.3, 0.0, 0.0, 0.0, 2.0, relative=True)


def land(scf):
    scf.cf.high_level_commander.land(0.0, 2.0)


cflib.crtp.init_drivers()
factory = CachedCfFactory(rw_cache=CACHE)
with Swarm(URIS, factory=factory) as swarm:
    thread = threading.Thread(target=mocap_thread, args=(swarm,), daemon=True)
    thread.start()
    swarm.parallel_safe(light_check)
    time.sleep(0.5)
    swarm.reset_estimators()
    result["start"] = {BODIES[u]: list(latest[BODIES[u]]) for u in URIS}
    swarm.parallel_safe(take_off)
    time.sleep(2.5)
    result["up"] = {BODIES[u]: list(latest[BODIES[u]]) for u in URIS}
    swarm.parallel_safe(go_to)
    time.sleep(2.5)
    result["moved"] = {BODIES[u]: list(latest[BODIES[u]]) for u in URIS}
    swarm.parallel_safe(land)
    time.sleep(2.5)
    result["landed"] = {BODIES[u]: list(latest[BODIES[u]]) for u in URIS}
    stop.set()
    thread.join(5)
print(json.dumps(result))
