"""Move a vehicle with cflib's low-level commander: a short tilted hop, then motors off.

No position control is involved (the simulated vehicle has no external position here): the
hop carries it some decimetres along x and it comes to rest elsewhere on the floor.
"""

import sys
import time

import cflib.crtp
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.syncCrazyflie import SyncCrazyflie

uri = sys.argv[1]
cflib.crtp.init_drivers()
with SyncCrazyflie(uri, cf=Crazyflie(rw_cache=None)) as scf:
    commander = scf.cf.commander
    commander.send_setpoint(0, 0, 0, 0)  # unlock the thrust
    end = time.time() + float(sys.argv[2])
    while time.time() < end:
        commander.send_setpoint(0, 8, 0, 48000)  # pitch 8° (nose down: forward), climbing
        time.sleep(0.02)
    end = time.time() + 2.0
    while time.time() < end:  # motors off: it falls and settles
        commander.send_setpoint(0, 0, 0, 0)
        time.sleep(0.02)
    commander.send_stop_setpoint()
print("MOVED", uri)
