"""The core's tick rows: every value lands in its own column, in one TickRows per tick."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

from swarmctl.config import load
from swarmctl.core import PoseFrame, SendSetpoints, SwarmCore, TelemetryReading, WriteRecord
from swarmctl.flight import TakeoffDone, TakeoffRequested
from swarmctl.mocap.bodies import BodyPose
from swarmctl.recording import TICK_COLUMNS, TickRecord, TickRows

if TYPE_CHECKING:
    from swarmctl.core import Output

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "four.yaml"


_READS = itertools.count()


def stopwatch() -> float:
    """A clock for the core's compute time that advances 1 µs per read."""
    return next(_READS) * 1e-6


def _pose(body: str, xyz: tuple[float, float, float], yaw_deg: float, t: float, seq: int):
    yaw = math.radians(yaw_deg)
    quaternion = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    return BodyPose(body, xyz, quaternion, yaw, t, t, seq)


def _rows(outputs: list[Output]) -> list[TickRecord]:
    batches = [o.record for o in outputs if isinstance(o, WriteRecord)]
    ticks = [b for b in batches if isinstance(b, TickRows)]
    assert len(ticks) == 1, "one TickRows per tick"
    assert sum(isinstance(o, SendSetpoints) for o in outputs) == 1, "one SendSetpoints per tick"
    return list(ticks[0].records())


def _telemetry(vehicle: int, roll: float, pitch: float, yaw: float, vbat: float):
    return TelemetryReading(vehicle, (vbat, roll, pitch, yaw))


def test_tick_rows_carry_each_value_in_its_own_column() -> None:
    config = load(CONFIG)
    core = SwarmCore(config, -1.0, stopwatch)
    for k in range(len(config.vehicles)):
        core.handle(_telemetry(k, 1.0 + k, -2.0 - k, 10.0 * k, 3.9 - 0.1 * k), -1.0)
    bodies = [v.body for v in config.vehicles]
    poses = {b: _pose(b, (0.5 * k, 0.1, 0.02), -10.0 * k, 0.0, 1) for k, b in enumerate(bodies)}
    grounded = _rows(core.handle(PoseFrame(poses), 0.0))
    assert [r.vehicle for r in grounded] == [v.name for v in config.vehicles]
    assert {r.state for r in grounded} == {"GROUNDED"}
    assert grounded[0].sp_x_m is None
    assert grounded[0].thrust_cmd == 0
    assert grounded[0].tick_period_ms is None

    core.pilot.broadcast(TakeoffRequested(), 0.0)
    core.pilot.broadcast(TakeoffDone(), 0.0)
    for k, body in enumerate(bodies):
        # off the setpoint on every axis, so that every PID cell is distinct from its neighbours
        position = (0.5 * k + 0.02, 0.1 + 0.01 * k, 0.45)
        poses[body] = _pose(body, position, 3.0 - 10.0 * k, 0.005, 7 + k)
    rows = _rows(core.handle(PoseFrame(poses), 0.01))
    result = core.last_tick
    assert result is not None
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
        assert row.yaw_offset_deg == core.vehicles[k].yaw_offset_deg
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


def test_a_new_telemetry_reading_is_used_at_the_next_tick() -> None:
    config = load(CONFIG)
    core = SwarmCore(config, -1.0, stopwatch)
    assert {(r.vbat_V, r.cf_roll_deg) for r in _rows(core.handle(PoseFrame({}), 0.0))} == {
        (None, None)
    }
    core.handle(_telemetry(1, 4.0, 5.0, 6.0, 3.8), 0.005)
    assert [(r.vbat_V, r.cf_yaw_deg) for r in _rows(core.handle(PoseFrame({}), 0.01))][:3] == [
        (None, None),
        (3.8, 6.0),
        (None, None),
    ]
    core.handle(_telemetry(1, 4.0, 5.0, 7.0, 3.7), 0.015)
    assert _rows(core.handle(PoseFrame({}), 0.02))[1].cf_yaw_deg == 7.0
    core.handle(TelemetryReading(1, None), 0.025)
    assert _rows(core.handle(PoseFrame({}), 0.03))[1].vbat_V is None
