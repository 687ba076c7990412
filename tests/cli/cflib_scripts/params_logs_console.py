"""Params (incl. persistent), log blocks (async and sync), connect-log-param and the console,
written the way cflib's examples are; prints one JSON line of what it saw."""

import json
import sys
import threading
import time

import cflib.crtp
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.log import LogConfig
from cflib.crazyflie.syncCrazyflie import SyncCrazyflie
from cflib.crazyflie.syncLogger import SyncLogger

URI = sys.argv[1]
result = {}
console = []

cflib.crtp.init_drivers()
cf = Crazyflie(rw_cache=None)
cf.console.receivedChar.add_callback(console.append)
with SyncCrazyflie(URI, cf=cf) as scf:
    # read/write params (examples/parameters/basicparam.py)
    result["roll_kp"] = float(cf.param.get_value("pid_rate.roll_kp"))
    written = threading.Event()
    cf.param.add_update_callback(
        group="pid_rate", name="roll_kp", cb=lambda name, value: written.set()
    )
    cf.param.set_value("pid_rate.roll_kp", "200")
    written.wait(5)
    result["roll_kp_after"] = float(cf.param.get_value("pid_rate.roll_kp"))
    result["estimator"] = int(cf.param.get_value("stabilizer.estimator"))
    # persistent params (examples/parameters/persistent_params.py)
    stored, state = threading.Event(), {}
    cf.param.persistent_store(
        "pid_rate.roll_kp", lambda name, ok: (state.update(ok=ok), stored.set())
    )
    stored.wait(5)
    got = threading.Event()

    def on_state(name, persistent):
        state.update(
            is_stored=persistent.is_stored,
            stored=persistent.stored_value,
            default=persistent.default_value,
        )
        got.set()

    cf.param.persistent_get_state("pid_rate.roll_kp", on_state)
    got.wait(5)
    result["persistent"] = state
    # async log block (examples/logging/basiclog.py)
    samples = []
    block = LogConfig(name="Stabilizer", period_in_ms=50)
    for name in ("stabilizer.roll", "gyro.x", "acc.z", "motor.m1"):
        block.add_variable(name, "float" if name != "motor.m1" else "uint16_t")
    cf.log.add_config(block)
    block.data_received_cb.add_callback(lambda ts, data, conf: samples.append(data))
    block.start()
    time.sleep(1.0)
    block.stop()
    result["async_samples"] = len(samples)
    result["gyro_x"] = [s["gyro.x"] for s in samples[:5]]
    # sync logger (examples/logging/sync_logging.py, connect_log_param.py)
    sync = LogConfig(name="Estimate", period_in_ms=20)
    sync.add_variable("stateEstimate.z", "float")
    sync.add_variable("kalman.varPX", "float")
    entries = []
    with SyncLogger(scf, sync) as logger:
        for entry in logger:
            entries.append(entry[1])
            if len(entries) >= 5:
                break
    result["sync_samples"] = len(entries)
    result["z"] = [e["stateEstimate.z"] for e in entries]
    # console (examples/console/console.py): the boot banner, and a task dump on request
    cf.param.set_value("system.taskDump", "1")
    time.sleep(1.0)
result["console"] = "".join(console)
print(json.dumps(result))
