"""What the loader accepts and how it fills the schema: server forms, axes, radios, faults."""

from __future__ import annotations

import pytest

from swarmctl.config import (
    FAULT_KINDS,
    BroadcastPayload,
    ControlMode,
    ControlModeConfig,
    MocapConfig,
)
from swarmctl.config._sim import FAULT_SPECS
from swarmctl.errors import ConfigError
from tests.config.build import build, load_data


@pytest.mark.parametrize(
    ("server", "host", "port", "tcp_only"),
    [
        ("tcp://127.0.0.1:3883", "127.0.0.1", 3883, True),
        ("tcp:mocap.lab", "mocap.lab", 3883, True),
        ("192.168.1.5:3883", "192.168.1.5", 3883, False),
        ("192.168.1.5", "192.168.1.5", 3883, False),
        ("x-vrpn://motive-pc:47883", "motive-pc", 47883, False),
        ("x-vrpn:10.0.0.2", "10.0.0.2", 3883, False),
    ],
)
def test_server_forms(server: str, host: str, port: int, tcp_only: bool) -> None:
    mocap = load_data(build({"mocap.server": server})).mocap
    assert (mocap.server, mocap.host, mocap.port, mocap.tcp_only) == (server, host, port, tcp_only)
    assert mocap.tracker is None


def test_sensors_mode_with_tracker_prefix() -> None:
    config = load_data(
        build(
            {
                "mocap.server": "Tracker0@tcp://127.0.0.1:3883",
                "mocap.body_mode": "sensors",
                "vehicles[0].body": "Tracker0:0",
                "vehicles[1].body": "Tracker0:1",
                "vehicles[2].body": "Tracker0:2",
            }
        )
    )
    assert (config.mocap.tracker, config.mocap.body_mode) == ("Tracker0", "sensors")
    assert [v.body for v in config.vehicles] == ["Tracker0:0", "Tracker0:1", "Tracker0:2"]


def test_sensors_mode_takes_the_tracker_from_the_bodies() -> None:
    changes = {"mocap.body_mode": "sensors"}
    changes.update({f"vehicles[{i}].body": f"Rig:{i}" for i in range(3)})
    assert load_data(build(changes)).mocap.tracker == "Rig"


@pytest.mark.parametrize(
    ("changes", "up_axis", "axes"),
    [
        ({}, "z", ("x", "y", "z")),
        ({"mocap.up_axis": "y"}, "y", ("x", "-z", "y")),
        ({"mocap.axes": ["x", "-z", "y"]}, "y", ("x", "-z", "y")),
        ({"mocap.axes": ["+Y", "Z", "x"]}, "x", ("y", "z", "x")),
        ({"mocap.axes": ["-x", "-y", "z"], "mocap.up_axis": "z"}, "z", ("-x", "-y", "z")),
    ],
)
def test_axes(changes: dict[str, object], up_axis: str, axes: tuple[str, str, str]) -> None:
    mocap: MocapConfig = load_data(build(changes)).mocap
    assert (mocap.up_axis, mocap.axes) == (up_axis, axes)


def test_radio_by_serial_only() -> None:
    config = load_data(
        build(
            {
                "radios": [{"serial": "E7E7E7E7E7", "arc": 1, "ard_us": 1500}, {"index": 0}],
                "vehicles[0].uri": "radio://E7E7E7E7E7/80/250K/E7E7E7E701",
                "vehicles[2].uri": "radio://0/90/2M/E7E7E7E703",
            }
        )
    )
    by_serial, _ = config.radios
    # The serial-only dongle gets the lowest index no radio wrote.
    assert (by_serial.index, by_serial.serial, by_serial.arc, by_serial.ard_us) == (
        1,
        "E7E7E7E7E7",
        1,
        1500,
    )
    assert [v.name for v in config.vehicles_on(1)] == ["cf1"]
    assert [v.name for v in config.vehicles_on(0)] == ["cf2", "cf3"]


def test_radio_with_index_and_serial_serves_both_uri_forms() -> None:
    config = load_data(
        build({"radios[1].serial": "CAFE", "vehicles[2].uri": "radio://CAFE/90/2M/E7E7E7E703"})
    )
    assert [v.name for v in config.vehicles_on(1)] == ["cf3"]


def test_body_defaults_to_the_vehicle_name_and_yaw_to_zero() -> None:
    config = load_data(build({"vehicles[0].body": "rigid7", "vehicles[0].yaw_deg": 90}))
    assert [v.body for v in config.vehicles] == ["rigid7", "cf2", "cf3"]
    assert [v.start_yaw_deg for v in config.vehicles] == [90.0, 0.0, 0.0]


def test_every_fault_kind_has_a_spec() -> None:
    assert list(FAULT_SPECS) == list(FAULT_KINDS)


def test_one_fault_of_each_kind() -> None:
    faults = [
        {"kind": "uplink_loss", "vehicle": "cf1", "percent": 30},
        {"kind": "ack_loss", "vehicle": "cf1", "percent": 5.5},
        {"kind": "burst_loss", "vehicle": "cf2", "at_s": 3, "duration_s": 0.4},
        {"kind": "latency", "vehicle": "cf1", "ms": 4},
        {"kind": "late_ack", "vehicle": "cf1", "percent": 10},
        {"kind": "unplug", "radio": 1, "at_s": 12},
        {"kind": "same_address", "vehicle": "cf1", "other": "cf2"},
        {"kind": "silent", "vehicle": "cf3"},
        {"kind": "reboot", "vehicle": "cf1", "at_s": 6},
        {"kind": "weak_battery", "vehicle": "cf1", "voltage_v": 3.4},
        {"kind": "wind", "force_n": [0.01, 0, 0]},
        {"kind": "wind", "vehicle": "cf2", "force_n": [0, -0.02, 0], "at_s": 1},
        {"kind": "motor_failure", "vehicle": "cf1", "motor": 3, "at_s": 9},
        {"kind": "mocap_dropout", "body": "hand", "at_s": 2, "duration_s": 0.5},
        {"kind": "mocap_server_stop", "at_s": 4, "duration_s": 2},
    ]
    config = load_data(
        build({"sim.bodies": [{"name": "hand", "position": [0, -1, 1]}], "sim.faults": faults})
    )
    got = [(f.kind, f.at_s, f.vehicle, f.radio, f.body, dict(f.params)) for f in config.sim.faults]
    assert got == [
        ("uplink_loss", 0.0, "cf1", None, None, {"percent": 30.0}),
        ("ack_loss", 0.0, "cf1", None, None, {"percent": 5.5}),
        ("burst_loss", 3.0, "cf2", None, None, {"duration_s": 0.4}),
        ("latency", 0.0, "cf1", None, None, {"ms": 4.0}),
        ("late_ack", 0.0, "cf1", None, None, {"percent": 10.0}),
        ("unplug", 12.0, None, 1, None, {}),
        ("same_address", 0.0, "cf1", None, None, {"other": "cf2"}),
        ("silent", 0.0, "cf3", None, None, {}),
        ("reboot", 6.0, "cf1", None, None, {}),
        ("weak_battery", 0.0, "cf1", None, None, {"voltage_v": 3.4}),
        ("wind", 0.0, None, None, None, {"force_n": (0.01, 0.0, 0.0)}),
        ("wind", 1.0, "cf2", None, None, {"force_n": (0.0, -0.02, 0.0)}),
        ("motor_failure", 9.0, "cf1", None, None, {"motor": 3}),
        ("mocap_dropout", 2.0, None, None, "hand", {"duration_s": 0.5}),
        ("mocap_server_stop", 4.0, None, None, None, {"duration_s": 2.0}),
    ]


def test_sim_settings() -> None:
    config = load_data(
        build(
            {
                "sim": {
                    "seed": 7,
                    "dongle_model": "CR2",
                    "dongle_models": {0: "PA"},
                    "vrpn_port": 47883,
                    "mocap_rate_hz": 120,
                    "mocap_noise_m": 0.0,
                    "mocap_latency_s": 0.01,
                    "mocap_jitter_s": 0.001,
                    "vehicle": {"mass_kg": 0.034},
                }
            }
        )
    )
    sim = config.sim
    assert (sim.seed, sim.vrpn_port, sim.mocap_rate_hz, sim.mocap_latency_s) == (
        7,
        47883,
        120,
        0.01,
    )
    assert (sim.model_of(0), sim.model_of(1)) == ("PA", "CR2")
    assert dict(sim.vehicle) == {"mass_kg": 0.034}


def test_flight_settings() -> None:
    config = load_data(
        build(
            {
                "flight": {
                    "takeoff_height_m": 0.8,
                    "link_lost_after": 5,
                    "geofence": {"min": [-1, -1, 0], "max": [1.5, 1.5, 2]},
                }
            }
        )
    )
    flight = config.flight
    assert (flight.takeoff_height_m, flight.link_lost_after) == (0.8, 5)
    assert (flight.geofence.min, flight.geofence.max) == ((-1.0, -1.0, 0.0), (1.5, 1.5, 2.0))
    assert flight.landing_speed_mps == 0.3, "keys left out keep their defaults"


def test_control_mode_defaults_to_offboard_positions() -> None:
    config = load_data(build({}))
    assert config.control == ControlModeConfig(ControlMode.OFFBOARD, BroadcastPayload.POSITIONS)
    assert not config.onboard


def test_control_mode_onboard_with_full_poses() -> None:
    config = load_data(build({"control.mode": "onboard", "control.broadcast": "poses"}))
    assert config.control == ControlModeConfig(ControlMode.ONBOARD, BroadcastPayload.POSES)
    assert config.onboard


@pytest.mark.parametrize(
    ("key", "value"), [("control.mode", "onbord"), ("control.broadcast", "quaternions")]
)
def test_control_mode_refuses_unknown_spellings(key: str, value: str) -> None:
    with pytest.raises(ConfigError, match=rf"{key}: '{value}' is not one of"):
        load_data(build({key: value}))


def test_firmware_params_are_read_as_numbers() -> None:
    config = load_data(
        build({"control.firmware_params": {"stabilizer.controller": 2, "ctrlMel.kp_xy": 0.5}})
    )
    assert dict(config.control.firmware_params) == {
        "stabilizer.controller": 2.0,
        "ctrlMel.kp_xy": 0.5,
    }


@pytest.mark.parametrize(
    ("params", "message"),
    [
        (
            {"controller": 2},
            r"control\.firmware_params\.controller: 'controller' is not a parameter",
        ),
        ({"stabilizer.controller": True}, r"stabilizer\.controller: expected a number, got"),
        ({"stabilizer.controller": "two"}, r"stabilizer\.controller: "),
    ],
)
def test_firmware_params_refuse_bad_entries(params: dict[str, object], message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        load_data(build({"control.firmware_params": params}))


def test_flight_reboot_after_onboard_defaults_to_true_and_can_be_turned_off() -> None:
    assert load_data(build()).flight.reboot_after_onboard
    off = load_data(build({"flight.reboot_after_onboard": False}))
    assert not off.flight.reboot_after_onboard
