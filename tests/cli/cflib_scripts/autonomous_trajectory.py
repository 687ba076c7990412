"""An autonomous sequence with external position (examples/mocap/mocap_hl_commander.py and
examples/autonomy/autonomous_sequence_high_level.py): mocap poses sent as extpos, the
estimator reset with cflib's reset_estimator, a trajectory uploaded to the trajectory memory
and flown with the high-level commander; then the mocap pose as ground truth."""

import json
import sys
import threading
import time

import cflib.crtp
import motioncapture
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.mem import MemoryElement, Poly4D
from cflib.crazyflie.syncCrazyflie import SyncCrazyflie
from cflib.utils.reset_estimator import reset_estimator

URI, VRPN = sys.argv[1], sys.argv[2]
result = {}
latest = {}
stop = threading.Event()


def mocap_thread(cf):
    mocap = motioncapture.connect("vrpn", {"hostname": VRPN})
    while not stop.is_set():
        mocap.waitForNextFrame()
        for body in mocap.rigidBodies.values():
            position = [float(v) for v in body.position]
            latest["position"] = position
            cf.extpos.send_extpos(*position)
    del mocap


# A figure: 1 s up 0.3 m … simplified to two linear pieces, 0.4 m along +x then back along +y.
PIECES = [
    (2.0, [0.0, 0.2], [0.0], [0.0]),
    (2.0, [0.4], [0.0, 0.2], [0.0]),
]


def upload(cf):
    mem = cf.mem.get_mems(MemoryElement.TYPE_TRAJ)[0]
    mem.trajectory = [
        Poly4D(
            duration,
            Poly4D.Poly((x + [0.0] * 8)[:8]),
            Poly4D.Poly((y + [0.0] * 8)[:8]),
            Poly4D.Poly((z + [0.0] * 8)[:8]),
            Poly4D.Poly([0.0] * 8),
        )
        for duration, x, y, z in PIECES
    ]
    if not mem.write_data_sync():
        raise SystemExit("upload failed")
    return len(mem.trajectory)


cflib.crtp.init_drivers()
with SyncCrazyflie(URI, cf=Crazyflie(rw_cache=None)) as scf:
    cf = scf.cf
    thread = threading.Thread(target=mocap_thread, args=(cf,), daemon=True)
    thread.start()
    time.sleep(0.5)
    cf.param.set_value("stabilizer.estimator", "2")
    began = time.monotonic()
    reset_estimator(scf)
    result["reset_s"] = time.monotonic() - began
    result["estimator"] = int(cf.param.get_value("stabilizer.estimator"))
    pieces = upload(cf)
    cf.high_level_commander.define_trajectory(1, 0, pieces)
    start = list(latest["position"])
    result["start"] = start
    hl = cf.high_level_commander
    hl.takeoff(0.5, 2.0)
    time.sleep(2.5)
    result["hover"] = list(latest["position"])
    hl.start_trajectory(1, 1.0, relative_position=True)
    time.sleep(4.5)
    result["end"] = list(latest["position"])
    hl.land(0.0, 2.0)
    time.sleep(2.5)
    hl.stop()
    result["landed"] = list(latest["position"])
    stop.set()
    thread.join(5)
print(json.dumps(result))
