"""cflib against the simulated rig: connect, disconnect, reconnect (with and without a TOC
cache), a power cycle over the radio, and the uplink RSSI of cflib's link statistics."""

import sys
import threading
import time

import cflib.crtp
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.syncCrazyflie import SyncCrazyflie
from cflib.utils.power_switch import PowerSwitch

cache_dir = sys.argv[1]
uris = sys.argv[2:]
cflib.crtp.init_drivers()


def connect_once(uri, cache):
    start = time.time()
    with SyncCrazyflie(uri, cf=Crazyflie(rw_cache=cache)) as scf:
        items = sum(len(group) for group in scf.cf.param.toc.toc.values())
        value = scf.cf.param.get_value("pid_rate.roll_kp")
    return items, value, time.time() - start


for uri in uris:
    for label, cache in (("nocache", None), ("fill", cache_dir), ("cached", cache_dir)):
        items, value, seconds = connect_once(uri, cache)
        print("CONNECT", uri, label, items, value, round(seconds, 2))

uri = uris[0]
PowerSwitch(uri).stm_power_down()
time.sleep(0.5)
PowerSwitch(uri).stm_power_up()
time.sleep(1.0)
items, value, _ = connect_once(uri, None)
print("POWERCYCLED", uri, items, value)

rssi = []
got = threading.Event()
cf = Crazyflie(rw_cache=None)


def on_rssi(value):
    rssi.append(value)
    if len(rssi) >= 5:
        got.set()


cf.link_statistics.uplink_rssi_updated.add_callback(on_rssi)
with SyncCrazyflie(uri, cf=cf):
    got.wait(10)
print("RSSI", len(rssi), round(rssi[-1], 1) if rssi else None)
