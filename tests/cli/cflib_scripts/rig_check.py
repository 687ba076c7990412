"""A cflib test rig of vehicles on one dongle (the layout of Bitcraze's own rig): each logs its
attitude and passes a memory check with the memory tester; prints one JSON line."""

import json
import sys
import threading

import cflib.crtp
from cflib.crazyflie.log import LogConfig
from cflib.crazyflie.mem import MemoryElement
from cflib.crazyflie.swarm import CachedCfFactory, Swarm
from cflib.crazyflie.syncLogger import SyncLogger

CACHE, URIS = sys.argv[1], sys.argv[2:]
result = {}
lock = threading.Lock()


def check(scf):
    block = LogConfig(name="Attitude", period_in_ms=20)
    for name in ("stabilizer.roll", "stabilizer.pitch", "memTst.errCntW"):
        block.add_variable(name, "float" if not name.startswith("memTst") else "uint32_t")
    with SyncLogger(scf, block) as logger:
        _, attitude, _ = next(iter(logger))
    mems = scf.cf.mem.get_mems(MemoryElement.TYPE_MEMORY_TESTER)
    tester = mems[0]
    written, read = threading.Event(), threading.Event()
    tester.write_data(0, 200, lambda *_: written.set())
    written.wait(10)
    tester.read_data(0, 200, lambda *_: read.set())
    read.wait(10)
    kinds = sorted({m.type for m in scf.cf.mem.get_mems(MemoryElement.TYPE_MEMORY_TESTER)})
    with lock:
        result[scf.cf.link_uri] = {
            "roll": attitude["stabilizer.roll"],
            "pitch": attitude["stabilizer.pitch"],
            "written": written.is_set(),
            "read": read.is_set(),
            "valid": tester.readValidationSuccess,
            "kinds": kinds,
        }


cflib.crtp.init_drivers()
with Swarm(URIS, factory=CachedCfFactory(rw_cache=CACHE)) as swarm:
    swarm.parallel_safe(check)
print(json.dumps(result))
