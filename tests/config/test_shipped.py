"""The shipped configurations load, with the values the docs and the seed promise."""

from __future__ import annotations

import pytest

from swarmctl.config import DEFAULT, FAULT_KINDS, SimBodyConfig, load, loads
from swarmctl.model import DataRate
from tests.config.build import CONFIGS

CONFIG_DIR_SIXTEEN = CONFIGS / "sixteen.yaml"


def test_four_is_the_gesture_demo() -> None:
    config = load(CONFIGS / "four.yaml")
    assert config.source.endswith("four.yaml")
    assert [(r.index, r.serial, r.arc, r.power, r.ard_us) for r in config.radios] == [
        (0, None, 3, 3, None),
        (1, None, 3, 3, None),
    ]
    assert [v.name for v in config.vehicles] == ["cf1", "cf2", "cf3", "cf4"]
    assert [str(v.uri) for v in config.vehicles] == [
        "radio://0/80/2M/E7E7E7E701",
        "radio://0/80/2M/E7E7E7E702",
        "radio://1/90/2M/E7E7E7E703",
        "radio://1/90/2M/E7E7E7E704",
    ]
    assert [v.name for v in config.vehicles_on(0)] == ["cf1", "cf2"]
    assert [v.name for v in config.vehicles_on(1)] == ["cf3", "cf4"]
    assert all(v.uri.datarate is DataRate.RATE_2M for v in config.vehicles)
    assert [v.body for v in config.vehicles] == ["cf1", "cf2", "cf3", "cf4"]
    assert config.vehicle("cf4").start == (0.5, 0.5, 0.0)
    assert config.vehicle("cf1").start_yaw_deg == 0.0
    assert all(v.gains is DEFAULT for v in config.vehicles)
    mocap = config.mocap
    assert (mocap.host, mocap.port, mocap.tcp_only, mocap.tracker) == (
        "127.0.0.1",
        3883,
        True,
        None,
    )
    assert (mocap.up_axis, mocap.axes, mocap.rate_hz, mocap.stale_after_s) == (
        "z",
        ("x", "y", "z"),
        100.0,
        0.1,
    )
    gesture = config.flight.gesture
    assert gesture is not None
    assert (gesture.body, gesture.takeoff_above_m, gesture.land_below_m) == ("hand", 1.6, 0.4)
    assert config.sim.bodies == (SimBodyConfig(name="hand", position=(0.0, -1.5, 1.0)),)
    assert config.flight.geofence.min == (-2.0, -2.0, -0.1)
    assert config.flight.geofence.max == (2.0, 2.0, 2.0)
    assert (config.sim.seed, config.sim.dongle_model, config.sim.faults) == (1, "PA", ())
    assert config.logging.directory == "logs"
    assert set(config.profiles) == {"seed", "default", "tuned"}
    assert {v.gains.name for v in config.vehicles} == {"default"}


def test_one_is_the_step_test() -> None:
    config = load(CONFIGS / "one.yaml")
    assert len(config.radios) == 1
    (vehicle,) = config.vehicles
    assert str(vehicle.uri) == "radio://0/80/2M/E7E7E7E7E7"
    assert (vehicle.name, vehicle.body, vehicle.start) == ("cf1", "cf1", (0.0, 0.0, 0.0))
    assert vehicle.gains.name == "default"
    assert config.flight.gesture is None
    # The seed's Fig 6.3 step target lies inside the geofence.
    assert config.flight.geofence.contains((-0.475, 0.340, 0.750))
    assert config.flight.takeoff_height_m == 0.5


def test_rig10_is_the_cflib_swarm_test_rig() -> None:
    config = load(CONFIGS / "rig10.yaml")
    assert [r.index for r in config.radios] == [0]
    assert [v.name for v in config.vehicles] == [f"cf{i}" for i in range(1, 11)]
    assert [str(v.uri) for v in config.vehicles] == [
        f"radio://0/42/2M/E7E7E742{i:02X}" for i in range(1, 11)
    ]
    assert str(config.vehicle("cf10").uri) == "radio://0/42/2M/E7E7E7420A"
    assert [v.name for v in config.vehicles_on(0)] == [v.name for v in config.vehicles]
    starts = [v.start for v in config.vehicles]
    assert len(set(starts)) == 10
    assert all(config.flight.geofence.contains((x, y, 0.5)) for x, y, _z in starts)
    assert (config.mocap.host, config.mocap.port) == ("127.0.0.1", 3883)
    assert config.sim.faults == ()


def test_sixteen_is_four_vehicles_on_each_of_four_crazyradio_2() -> None:
    config = load(CONFIG_DIR_SIXTEEN)
    assert [r.index for r in config.radios] == [0, 1, 2, 3]
    assert all(config.sim.model_of(r.index) == "CR2" for r in config.radios)
    assert len(config.vehicles) == 16
    for radio in range(4):
        served = config.vehicles_on(radio)
        assert [v.name for v in served] == [f"cf{4 * radio + k}" for k in range(1, 5)]
        assert {v.uri.channel for v in served} == {20 * (radio + 1)}
    assert len({v.uri.address for v in config.vehicles}) == 16
    assert len({v.start for v in config.vehicles}) == 16


@pytest.mark.parametrize("name", ["one.yaml", "four.yaml", "rig10.yaml", "sixteen.yaml"])
def test_shipped_configs_document_every_section(name: str) -> None:
    text = (CONFIGS / name).read_text(encoding="utf-8")
    for section in ("radios:", "mocap:", "control:", "vehicles:", "flight:", "sim:"):
        assert section in text
    assert text.count("#") > 10, "shipped configs are meant to be adapted: comment them"


def test_commented_fault_examples_in_four_are_valid() -> None:
    text = (CONFIGS / "four.yaml").read_text(encoding="utf-8")
    examples = [line.split("#", 1)[1].strip() for line in text.splitlines() if "{kind:" in line]
    assert len(examples) == 2
    faults_block = "  faults:\n" + "".join(f"    {example}\n" for example in examples)
    config_text = text.replace("  faults: []\n", faults_block)
    faults = loads(config_text, "four.yaml").sim.faults
    assert [f.kind for f in faults] == ["uplink_loss", "mocap_dropout"]
    assert all(f.kind in FAULT_KINDS for f in faults)
    assert (faults[0].vehicle, dict(faults[0].params)) == ("cf2", {"percent": 30.0})
    assert faults[1].body == "cf3"
    assert dict(faults[1].params) == {"duration_s": 0.5}
    assert faults[1].at_s == 8.0
