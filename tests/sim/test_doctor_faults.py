"""The two simulated faults ``swarmctl doctor`` needs: a latched supervisor, a wrong up axis."""

from __future__ import annotations

import pytest

from swarmctl.config import loads
from swarmctl.errors import ConfigError
from swarmctl.protocol import SupervisorFlag
from swarmctl.sim.fleet import SimFleet
from swarmctl.sim.vrpn_reports import streamed_axes

BASE = """
radios: [{index: 0}]
mocap: {server: "tcp://127.0.0.1:3883"}
vehicles:
  - {name: a, uri: "radio://0/80/2M/E7E7E7E701", start: [0.0, 0.0, 0.0]}
  - {name: b, uri: "radio://0/80/2M/E7E7E7E702", start: [1.0, 0.0, 0.0]}
sim:
  faults: FAULTS
"""


def _config(faults: str):
    return loads(BASE.replace("FAULTS", faults))


def _bits(fleet: SimFleet, lane: int) -> SupervisorFlag:
    return SupervisorFlag(fleet.swarm.supervisor_bits_of(lane))


def test_supervisor_locked_locks_one_vehicle_until_it_reboots() -> None:
    fleet = SimFleet.from_config(
        _config("[{kind: supervisor_locked, vehicle: b, at_s: 0.5}]"), compiled=False
    )
    fleet.advance(0.4)
    assert not _bits(fleet, 1) & SupervisorFlag.IS_LOCKED
    fleet.advance(0.6)
    assert _bits(fleet, 1) & SupervisorFlag.IS_LOCKED
    assert not _bits(fleet, 0) & SupervisorFlag.IS_LOCKED
    fleet.vehicle("b").reboot(0.6)
    fleet.advance(0.8)
    assert not _bits(fleet, 1) & SupervisorFlag.IS_LOCKED


def test_mocap_up_axis_makes_the_server_stream_another_frame_than_the_config_says() -> None:
    assert streamed_axes(_config("[]")) == ("x", "y", "z")
    assert streamed_axes(_config("[{kind: mocap_up_axis, axis: y}]")) == ("x", "-z", "y")


def test_mocap_up_axis_names_a_bad_axis_with_its_key() -> None:
    with pytest.raises(ConfigError, match=r"sim\.faults\[0\]\.axis: 'w' is not one of x, y, z"):
        _config("[{kind: mocap_up_axis, axis: w}]")
