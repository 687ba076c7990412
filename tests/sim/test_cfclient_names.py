"""The parameters and log variables cfclient (Bitcraze's GUI) reads at connect and in its tabs.

A missing name raises inside cfclient (``KeyError: 'deck'`` in the flight and lighthouse tabs'
connect handlers, a refused log configuration in the tuning tab), so the simulated vehicle must
answer each of them, with and without the Flow deck. The list is written from what cfclient's
tabs use: the flight tab (decks, assist modes, attitude, battery, motors), the sensors list
(``imu_sensors``), the console tab's buttons, the LED-ring tab and the PID-tuning tab. What
cfclient writes must also be writable: a read-only parameter's write gets no reply, and cflib
waits for it. ``tools/cfclient_probe.py`` runs cfclient itself against the simulation.
"""

from __future__ import annotations

import pytest

from swarmctl.protocol import ParamTypeByte
from swarmctl.sim.firmware.param_table import FirmwareBuild
from tests.sim._firmware_host import make_vehicle

PARAMS = (
    # flight tab and lighthouse/loco tabs: which decks are there (assist modes, tab enabling)
    *(f"deck.{d}" for d in ("bcZRanger", "bcZRanger2", "bcFlow", "bcFlow2", "bcLighthouse4")),
    *(f"deck.{d}" for d in ("bcLoco", "bcDWM1000", "bcMultiranger", "bcLedRing", "bcAI")),
    "stabilizer.estimator",
    "stabilizer.controller",
    "commander.enHighLevel",
    # firmware and chip identity (connect, "Crazyflie" info box)
    "firmware.revision0",
    "firmware.revision1",
    "firmware.modified",
    "cpu.flash",
    "cpu.id0",
    "cpu.id1",
    "cpu.id2",
    # console tab: its buttons write these (task dump, assert info, propeller and battery
    # tests, storage statistics)
    "system.taskDump",
    "system.assertInfo",
    "health.startPropTest",
    "health.startBatTest",
    "system.storageStats",
    # flight tab: the altitude-hold assist mode writes it
    "flightmode.althold",
    # LED-ring tab
    "ring.effect",
    "ring.neffect",
    "ring.solidRed",
    "ring.solidGreen",
    "ring.solidBlue",
    "ring.headlightEnable",
    "led.bitmask",
    # PID-tuning tab
    *(f"pid_rate.{a}_{t}" for a in ("roll", "pitch", "yaw") for t in ("kp", "ki", "kd")),
    *(f"pid_attitude.{a}_{t}" for a in ("roll", "pitch", "yaw") for t in ("kp", "ki", "kd")),
    *(f"posCtlPid.{a}{t}" for a in "xyz" for t in ("Kp", "Ki", "Kd")),
    *(f"velCtlPid.v{a}{t}" for a in "xyz" for t in ("Kp", "Ki", "Kd")),
)
LOGS = (
    # flight tab
    *(f"stabilizer.{n}" for n in ("roll", "pitch", "yaw", "thrust")),
    *(f"motor.m{n}" for n in range(1, 5)),
    "sys.canfly",  # in the flight tab's motor block: without it, no command-based flight
    "pm.vbat",
    "pm.state",
    "pm.batteryLevel",
    "supervisor.info",
    "radio.rssi",
    *(f"stateEstimate.{n}" for n in ("x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw")),
    "baro.asl",
    # PID-tuning tab: desired vs measured attitude, rates, position and velocity
    *(f"controller.{n}" for n in ("roll", "pitch", "yaw", "rollRate", "pitchRate", "yawRate")),
    *(f"controller.cmd_{n}" for n in ("roll", "pitch", "yaw", "thrust")),
    *(f"posCtl.target{a}" for a in ("X", "Y", "Z", "VX", "VY", "VZ")),
    *(f"gyro.{a}" for a in "xyz"),
    *(f"acc.{a}" for a in "xyz"),
    # LED-ring tab
    "ring.effect",
)
FLOW_LOGS = ("motion.deltaX", "motion.deltaY", "motion.squal", "range.zrange")
# What cfclient writes from its tabs. A write to a read-only parameter gets no reply from the
# firmware, so cflib would wait for it forever: each of these must be writable.
WRITTEN = (
    "system.taskDump",
    "system.assertInfo",
    "health.startPropTest",
    "health.startBatTest",
    "system.storageStats",
    "flightmode.althold",
    "commander.enHighLevel",
    "ring.effect",
    "ring.headlightEnable",
    "led.bitmask",
    "pid_attitude.yaw_kp",  # the Parameters tab's Set, as tools/cfclient_probe.py does it
)


@pytest.mark.parametrize("decks", [(), ("bcFlow2",)], ids=["stock", "flow-deck"])
def test_every_name_cfclient_reads_is_answered(decks: tuple[str, ...]) -> None:
    _, vehicle = make_vehicle(build=FirmwareBuild(decks=decks))
    params = {item.complete_name for item in vehicle.params.toc_items}
    logs = {item.complete_name for item in vehicle.log.toc_items}
    assert [name for name in PARAMS if name not in params] == []
    expected_logs = LOGS + (FLOW_LOGS if decks else ())
    assert [name for name in expected_logs if name not in logs] == []
    for name in expected_logs:
        vehicle._read(name)  # every one has a value
    assert vehicle.parameter("deck.bcFlow2") == (1 if decks else 0)
    read_only = {
        item.complete_name
        for item in vehicle.params.toc_items
        if ParamTypeByte.from_byte(item.type_byte).read_only
    }
    assert [name for name in WRITTEN if name in read_only] == []
    sensors = [i.complete_name for i in vehicle.params.toc_items if i.group == "imu_sensors"]
    assert any(vehicle.parameter(name) for name in sensors)  # "Sensors found" is not empty
