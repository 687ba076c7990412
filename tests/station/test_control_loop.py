"""ControlLoop.tick on fakes: every tick row lands in its own column, in one TickRows per tick."""

from __future__ import annotations

import asyncio
import math
from pathlib import Path
from types import MappingProxyType
from typing import Any

import pytest

from swarmctl.config import load
from swarmctl.flight import Takeoff, TakeoffDone
from swarmctl.mocap.bodies import BodyPose
from swarmctl.radio.link import LinkState
from swarmctl.recording import TICK_COLUMNS, TickRecord, TickRows
from swarmctl.station.control_loop import ControlLoop
from swarmctl.station.vehicles import VehicleRuntime
from swarmctl.vehicle.telemetry import TelemetrySample

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "four.yaml"


class FakeLink:
    """A ready link that keeps the last setpoint packet."""

    state = LinkState.READY
    lost_reason = None

    def __init__(self) -> None:
        self.last: Any = None

    def set_setpoint(self, packet: Any) -> None:
        self.last = packet


class FakeTelemetry:
    def __init__(self, roll: float, pitch: float, yaw: float, vbat: float) -> None:
        values = {"stabilizer.roll": roll, "stabilizer.pitch": pitch, "stabilizer.yaw": yaw}
        values["pm.vbat"] = vbat
        self.latest = TelemetrySample(0, 0.0, MappingProxyType(values))


class FakeMocap:
    def __init__(self) -> None:
        self.poses: dict[str, BodyPose] = {}

    def latest(self, body: str) -> BodyPose | None:
        return self.poses.get(body)

    def snapshot(self, now: float) -> tuple[()]:
        return ()


def _pose(body: str, xyz: tuple[float, float, float], yaw_deg: float, t: float, seq: int):
    yaw = math.radians(yaw_deg)
    quaternion = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    return BodyPose(body, xyz, quaternion, yaw, t, t, seq)


def _rows(queue: asyncio.Queue[Any]) -> list[TickRecord]:
    batches = []
    while not queue.empty():
        item = queue.get_nowait()
        if isinstance(item, TickRows):
            batches.append(item)
    assert len(batches) == 1, "one TickRows per tick"
    return list(batches[0].records())


def test_tick_rows_carry_each_value_in_its_own_column() -> None:
    config = load(CONFIG)
    mocap, queue = FakeMocap(), asyncio.Queue[Any]()
    links = [FakeLink() for _ in config.vehicles]
    vehicles = [VehicleRuntime(i, v, links[i]) for i, v in enumerate(config.vehicles)]  # type: ignore[arg-type]
    for k, vehicle in enumerate(vehicles):
        vehicle.telemetry = FakeTelemetry(1.0 + k, -2.0 - k, 10.0 * k, 3.9 - 0.1 * k)  # type: ignore[assignment]
    loop = ControlLoop(config, vehicles, mocap, queue)  # type: ignore[arg-type]
    bodies = [v.body for v in config.vehicles]
    for k, body in enumerate(bodies):
        mocap.poses[body] = _pose(body, (0.5 * k, 0.1, 0.02), -10.0 * k, 0.0, 1)
    loop.tick(0.0, 0.0)
    grounded = _rows(queue)
    assert [r.vehicle for r in grounded] == [v.name for v in config.vehicles]
    assert {r.state for r in grounded} == {"GROUNDED"}
    assert grounded[0].sp_x_m is None
    assert grounded[0].thrust_cmd == 0
    assert grounded[0].tick_period_ms is None

    loop.pilot.broadcast(Takeoff(), 0.0)
    loop.pilot.broadcast(TakeoffDone(), 0.0)
    for k, body in enumerate(bodies):
        # off the setpoint on every axis, so that every PID cell is distinct from its neighbours
        position = (0.5 * k + 0.02, 0.1 + 0.01 * k, 0.45)
        mocap.poses[body] = _pose(body, position, 3.0 - 10.0 * k, 0.005, 7 + k)
    result = loop.tick(0.01, 0.01)
    rows = _rows(queue)
    terms = result.control.terms
    for k, row in enumerate(rows):
        setpoint = result.setpoints[k]
        assert (row.t_s, row.state) == (0.01, "HOVER")
        assert (row.x_m, row.y_m, row.z_m) == (0.5 * k + 0.02, 0.1 + 0.01 * k, 0.45)
        assert row.yaw_deg == pytest.approx(3.0 - 10.0 * k)
        assert (row.sp_x_m, row.sp_y_m, row.sp_z_m) == setpoint.target  # type: ignore[union-attr]
        assert row.sp_yaw_deg == setpoint.yaw_deg  # type: ignore[union-attr]
        command = (row.roll_cmd_deg, row.pitch_cmd_deg, row.yawrate_cmd_dps, row.thrust_cmd)
        assert command == result.command(k)
        assert row.vbat_V == pytest.approx(3.9 - 0.1 * k)
        assert row.mocap_age_ms == pytest.approx(5.0)
        pid = [getattr(row, name) for name in TICK_COLUMNS[19:31]]
        assert pid == [
            float(getattr(terms, term)[k, axis]) for axis in range(4) for term in ("p", "i", "d")
        ]
        assert (row.cf_roll_deg, row.cf_pitch_deg, row.cf_yaw_deg) == (1.0 + k, -2.0 - k, 10.0 * k)
        assert row.yaw_offset_deg == vehicles[k].yaw_offset_deg
        assert row.tick_period_ms == pytest.approx(10.0)
        assert row.compute_us is not None
        assert row.compute_us > 0
        assert row.mocap_seq == 7 + k
        assert (row.link_acked, row.link_retries, row.mocap_skipped) == (None, None, None)
        assert (row.ack_rate, row.latency_ms) == (None, None)  # statistics not refreshed yet
    # the P terms of all four loops and the I terms of x, y, z (yaw has no I gain) all differ,
    # so a swapped column would not go unnoticed above
    row = rows[1]
    cells = [row.x_p_deg, row.y_p_deg, row.z_p_counts, row.yaw_p_dps]
    cells += [row.x_i_deg, row.y_i_deg, row.z_i_counts]
    assert 0.0 not in cells
    assert len(set(cells)) == len(cells)


def test_a_new_telemetry_sample_is_read_at_the_next_tick() -> None:
    config = load(CONFIG)
    mocap, queue = FakeMocap(), asyncio.Queue[Any]()
    vehicles = [VehicleRuntime(i, v, FakeLink()) for i, v in enumerate(config.vehicles)]  # type: ignore[arg-type]
    loop = ControlLoop(config, vehicles, mocap, queue)  # type: ignore[arg-type]
    loop.tick(0.0, 0.0)
    assert {(r.vbat_V, r.cf_roll_deg) for r in _rows(queue)} == {(None, None)}
    vehicles[1].telemetry = FakeTelemetry(4.0, 5.0, 6.0, 3.8)  # type: ignore[assignment]
    loop.tick(0.01, 0.01)
    assert [(r.vbat_V, r.cf_yaw_deg) for r in _rows(queue)][:3] == [
        (None, None),
        (3.8, 6.0),
        (None, None),
    ]
    vehicles[1].telemetry = FakeTelemetry(4.0, 5.0, 7.0, 3.7)  # type: ignore[assignment]
    loop.tick(0.02, 0.02)
    assert _rows(queue)[1].cf_yaw_deg == 7.0
    vehicles[1].telemetry = None
    loop.tick(0.03, 0.03)
    assert _rows(queue)[1].vbat_V is None
