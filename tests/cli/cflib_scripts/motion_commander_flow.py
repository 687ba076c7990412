"""cflib's MotionCommander on a Crazyflie with a Flow deck v2 (examples/step-by-step/
sbs_motion_commander.py): take off, 0.5 m forward, land; then the mocap pose as ground truth."""

import json
import sys
import time

import cflib.crtp
import motioncapture
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.syncCrazyflie import SyncCrazyflie
from cflib.positioning.motion_commander import MotionCommander

URI, VRPN = sys.argv[1], sys.argv[2]
result = {}


def mocap_position():
    mocap = motioncapture.connect("vrpn", {"hostname": VRPN})
    end = time.monotonic() + 10
    try:
        while time.monotonic() < end:
            mocap.waitForNextFrame()
            for body in mocap.rigidBodies.values():
                return [float(v) for v in body.position]
    finally:
        del mocap
    return None


cflib.crtp.init_drivers()
with SyncCrazyflie(URI, cf=Crazyflie(rw_cache=None)) as scf:
    result["flow_deck"] = int(scf.cf.param.get_value("deck.bcFlow2"))
    result["start"] = mocap_position()
    with MotionCommander(scf, default_height=0.4) as mc:
        time.sleep(1.5)
        result["flying"] = mocap_position()
        mc.forward(0.5)
        time.sleep(1.0)
        result["moved"] = mocap_position()
    time.sleep(0.5)
    result["landed"] = mocap_position()
print(json.dumps(result))
