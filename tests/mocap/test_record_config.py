"""The configuration keys of recording and replay: ``logging.record_mocap`` and
``sim.bodies[].replay``, and the pose source a replayed body becomes."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from swarmctl.config import load
from swarmctl.errors import ConfigError
from swarmctl.mocap.frames import yaw_from_quaternion
from swarmctl.sim.vrpn_replay import replayed_bodies
from tests.config.build import build, error_of, load_data

ROOT = Path(__file__).resolve().parents[2]


def test_record_mocap_defaults_to_off_and_takes_a_boolean() -> None:
    assert load_data(build()).logging.record_mocap is False
    config = load_data(build({"logging": {"record_mocap": True}}))
    assert config.logging.record_mocap is True
    assert "logging.record_mocap: expected true or false, got" in error_of(
        {"logging": {"record_mocap": "yes"}}
    )


def test_a_replayed_body_needs_no_position() -> None:
    config = load_data(build({"sim": {"bodies": [{"name": "hand", "replay": "hand.vrpn"}]}}))
    (body,) = config.sim.bodies
    assert (body.replay, body.position) == ("hand.vrpn", (0.0, 0.0, 0.0))
    assert load_data(build()).sim.bodies == ()
    assert "sim.bodies[0].position" in error_of({"sim": {"bodies": [{"name": "hand"}]}})


def test_the_shipped_hand_recording_rises_then_drops() -> None:
    config = load(ROOT / "configs" / "four-hand-replay.yaml")
    source = replayed_bodies(config)
    assert source is not None
    gesture = config.flight.gesture
    assert gesture is not None
    heights = {}
    for t in (0.0, 3.0, 6.0, 9.0, 12.0, 13.9, 30.0):
        ((name, position, quaternion),) = list(source(100.0 + t))  # starts at the first call
        assert name == "hand"
        heights[t] = position[2]
        assert yaw_from_quaternion(quaternion) == pytest.approx(0.0, abs=math.radians(0.1))
    assert gesture.land_below_m < heights[0.0] < gesture.takeoff_above_m
    assert heights[6.0] > gesture.takeoff_above_m
    assert gesture.land_below_m < heights[9.0] < gesture.takeoff_above_m
    assert heights[12.0] < gesture.land_below_m
    assert heights[30.0] == heights[13.9]  # held after the recording ends


def test_no_replayed_body_no_source() -> None:
    assert replayed_bodies(load(ROOT / "configs" / "four.yaml")) is None


def test_a_missing_or_foreign_recording_is_one_line_naming_the_key(tmp_path: Path) -> None:
    config = load(ROOT / "configs" / "four-hand-replay.yaml")
    (hand,) = config.sim.bodies
    missing = dataclasses.replace(
        config,
        sim=dataclasses.replace(config.sim, bodies=(dataclasses.replace(hand, replay="no.vrpn"),)),
    )
    with pytest.raises(
        ConfigError, match=r"four-hand-replay\.yaml: sim\.bodies\[0\]\.replay: .*cannot read"
    ):
        replayed_bodies(missing)
    junk = tmp_path / "junk.vrpn"
    junk.write_bytes(b"x" * 40)
    absolute = dataclasses.replace(
        config,
        sim=dataclasses.replace(config.sim, bodies=(dataclasses.replace(hand, replay=str(junk)),)),
    )
    with pytest.raises(ConfigError, match="VRPN log cookie"):
        replayed_bodies(absolute)


def test_a_replayed_body_replaces_its_static_entry_in_any_pose_source() -> None:
    from swarmctl.sim.vrpn_replay import with_replayed_bodies
    from swarmctl.sim.vrpn_reports import static_pose_source

    config = load(ROOT / "configs" / "four-hand-replay.yaml")
    source = with_replayed_bodies(config, static_pose_source(config))
    at_start = {name: position for name, position, _ in source(0.0)}
    later = {name: position for name, position, _ in source(6.0)}
    assert sorted(at_start) == ["cf1", "cf2", "cf3", "cf4", "hand"]  # the hand once
    assert at_start["hand"][2] == pytest.approx(1.0)
    assert later["hand"][2] == pytest.approx(1.8)
    assert later["cf1"] == at_start["cf1"] == (-0.5, -0.5, 0.0)
    static = static_pose_source(load(ROOT / "configs" / "four.yaml"))
    assert with_replayed_bodies(load(ROOT / "configs" / "four.yaml"), static) is static
