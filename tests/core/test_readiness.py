"""The table's ``ready``: shown only when a take-off would really be accepted, else why not."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import TYPE_CHECKING

from swarmctl.config import load
from swarmctl.core import (
    LinkStatus,
    PoseFrame,
    PublishSnapshot,
    SnapshotDue,
    SwarmCore,
    TelemetryReading,
)
from swarmctl.mocap.bodies import BodyPose, BodyStatistics

if TYPE_CHECKING:
    from swarmctl.model import SwarmSnapshot, VehicleSnapshot

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "four.yaml"


def _core() -> SwarmCore:
    return SwarmCore(load(CONFIG), -1.0, itertools.count().__next__)


def _pose(body: str, xyz: tuple[float, float, float], t: float, seq: int) -> BodyPose:
    return BodyPose(body, xyz, (0.0, 0.0, 0.0, 1.0), 0.0, t, t, seq)


def _snapshot(core: SwarmCore, event: SnapshotDue, now: float) -> SwarmSnapshot:
    return next(o.snapshot for o in core.handle(event, now) if isinstance(o, PublishSnapshot))


def _snapshots(core: SwarmCore, now: float) -> tuple[VehicleSnapshot, ...]:
    return _snapshot(core, SnapshotDue(()), now).vehicles


def _connected(core: SwarmCore, index: int) -> None:
    core.handle(LinkStatus(index, "ready", ""), 0.0)
    core.handle(TelemetryReading(index, (4.1, 0.0, 0.0, 0.0)), 0.0)


def test_a_vehicle_becomes_ready_step_by_step() -> None:
    core = _core()
    snap = _snapshots(core, 0.0)[0]
    assert (snap.ready, snap.progress) == (False, "radio")
    core.handle(LinkStatus(0, "connecting", "TOC 40/152"), 0.0)
    assert _snapshots(core, 0.0)[0].progress == "TOC 40/152"
    _connected(core, 0)
    assert _snapshots(core, 0.0)[0].progress == "yaw sync"
    bodies = [v.body for v in core.config.vehicles]
    core.handle(PoseFrame({b: _pose(b, (0.0, 0.0, 0.0), 0.0, 1) for b in bodies}), 0.0)
    snap = _snapshots(core, 0.01)[0]  # the grounded tick did the yaw sync
    assert (snap.ready, snap.progress, snap.state) == (True, "", "GROUNDED")
    # The other three never connected: not ready, whatever their mocap says.
    assert [s.ready for s in _snapshots(core, 0.01)[1:]] == [False] * 3


def test_stale_mocap_or_a_failed_flight_check_is_not_ready() -> None:
    core = _core()
    _connected(core, 0)
    body = core.config.vehicles[0].body
    core.handle(PoseFrame({body: _pose(body, (0.0, 0.0, 0.0), 0.0, 1)}), 0.0)
    assert _snapshots(core, 0.0)[0].ready
    snap = _snapshots(core, 5.0)[0]  # the same pose, five seconds later
    assert not snap.ready
    assert "not fresh" in snap.progress
    # Outside the geofence (four.yaml: x within ±2 m): the flight machine would refuse.
    core.handle(PoseFrame({body: _pose(body, (2.5, 0.0, 0.0), 5.0, 2)}), 5.0)
    snap = _snapshots(core, 5.0)[0]
    assert not snap.ready
    assert snap.progress.startswith("cannot take off outside the geofence")


def test_the_snapshot_shows_the_mocap_statistics_it_is_given() -> None:
    core = _core()
    body = core.config.vehicles[0].body
    pose = _pose(body, (0.1, 0.2, 0.0), 0.0, 3)
    stats = BodyStatistics(body, 3, 100.0, 100.0, 7.0, 0, False, 10.0, pose)
    cf1 = _snapshot(core, SnapshotDue((stats,)), 0.007).vehicles[0]
    assert (cf1.position, cf1.mocap_age_ms, cf1.mocap_rate_hz) == ((0.1, 0.2, 0.0), 7.0, 100.0)
    assert math.isclose(cf1.yaw_deg or 0.0, 0.0)
