"""The ground replica of the HL planner commands what the simulated firmware's planner commands.

One simulated Crazyflie gets real packets (a trajectory uploaded through its memory, take-off,
two go-tos — the second mid-move —, a relative, reversed, time-scaled trajectory, a landing);
the ground :class:`HlPlanner` gets the same commands at the same times. Every setpoint the
firmware's planner hands its controller must be the replica's at that time, to float
precision, and where the firmware turns the motors off the replica must have no setpoint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pytest

from swarmctl import protocol as p
from swarmctl.flight.hl_planner import Estimate, HlPlanner, PlannerState, poly7_no_jerk
from swarmctl.flight.trajectory import PolyPiece, Trajectory
from swarmctl.flight.trajectory_memory import plan_upload
from swarmctl.sim.firmware.crazyflie import SimCrazyflie
from swarmctl.sim.firmware.memory import TYPE_TRAJECTORY
from swarmctl.sim.swarm import SimSwarm
from tests.sim._firmware_host import PARAMS, PIPE, HostLink, packet

if TYPE_CHECKING:
    from collections.abc import Callable


@dataclass
class _Sent:
    """Setpoints and stops the firmware handed the vehicle model, in time order."""

    positions: list[tuple[float, float, float, float, float]] = field(default_factory=list)
    stops: list[float] = field(default_factory=list)


class RecordingSwarm(SimSwarm):
    """A swarm that also notes each planner output it is given (injected, not patched)."""

    def __init__(self, sent: _Sent) -> None:
        super().__init__(PARAMS, np.zeros((1, 3)))
        self.sent = sent

    def set_position_setpoint(
        self,
        i: int,
        x: float,
        y: float,
        z: float,
        yaw_deg: float,
        now: float,
        velocity: tuple[float, float, float] = (0.0, 0.0, 0.0),
        acceleration: tuple[float, float, float] = (0.0, 0.0, 0.0),
        yawrate_dps: float = 0.0,
    ) -> None:
        self.sent.positions.append((now, x, y, z, yaw_deg))
        super().set_position_setpoint(i, x, y, z, yaw_deg, now, velocity, acceleration, yawrate_dps)

    def set_stop(self, i: int, now: float) -> None:
        self.sent.stops.append(now)
        super().set_stop(i, now)


def _smooth(duration: float, start: float, end: float) -> tuple[float, ...]:
    return poly7_no_jerk(duration, start, 0.0, 0.0, end, 0.0, 0.0)


# A 0.5 m x 0.25 m dog-leg that climbs 0.25 m and turns 0.75 rad, in two rest-to-rest pieces.
DOG_LEG = Trajectory(
    (
        PolyPiece(
            1.5, _smooth(1.5, 0.0, 0.5), _smooth(1.5, 0.0, 0.0), _smooth(1.5, 0.0, 0.25),
            _smooth(1.5, 0.0, 0.75),
        ),
        PolyPiece(
            1.0, _smooth(1.0, 0.5, 0.5), _smooth(1.0, 0.0, 0.25), _smooth(1.0, 0.25, 0.25),
            _smooth(1.0, 0.75, 0.75),
        ),
    )
)  # fmt: skip


def test_the_ground_replica_commands_what_the_firmware_planner_commands() -> None:
    sent = _Sent()
    swarm = RecordingSwarm(sent)
    vehicle = SimCrazyflie(swarm, 0, PIPE)
    link = HostLink(vehicle, step=0.0025)
    ground = HlPlanner()
    commands: list[tuple[float, Callable[[], object]]] = []

    def command(record: p.RoutedRecord, replay: Callable[[float], object]) -> None:
        link.send(record)
        t = link.t
        commands.append((t, lambda: replay(t)))
        reply = link.take(lambda r: r.port is p.Port.HIGH_LEVEL and r.data[0] == record.encode()[0])
        assert reply.data[3] == p.Errno.OK

    def fly(seconds: float) -> None:
        end = link.t + seconds
        while link.t < end:
            link.send(p.ExternalPosition(*(float(v) for v in swarm.position[0])))

    upload = plan_upload(DOG_LEG, 4, offset=264)
    memory_id = next(
        ident
        for ident in range(4)
        if p.MemoryDetailsReply.decode(
            link.request(p.MemoryDetailsRequest(ident), port=p.Port.MEMORY, channel=0).data
        ).memory_type
        == TYPE_TRAJECTORY
    )
    for write in upload.writes:
        reply = link.request(
            packet(p.Port.MEMORY, 2, write.encode(memory_id)), port=p.Port.MEMORY, channel=2
        )
        assert write.reply_ok(memory_id, bytes(reply.data))
    command(upload.define, lambda t: None)

    floor = Estimate(tuple(float(v) for v in swarm.position_estimate[0]), 0.0)  # type: ignore[arg-type]
    defined = {4: upload.flown}

    def same(record: p.RoutedRecord) -> None:
        """Send ``record`` and replay it on the ground, as the station does."""
        command(record, lambda t: ground.apply(record, t, floor, defined))  # type: ignore[arg-type]

    command(p.HlTakeoff(0.5, 1.5, yaw=0.25), lambda t: ground.takeoff(0.5, 1.5, t, floor, 0.25))
    fly(2.0)
    same(p.HlGoTo(0.75, 0.3, 0.5, 0.5, 2.0))  # 0.3 is not a float32: apply rounds it
    fly(1.0)  # mid-move: the next go-to starts with the planner's velocity and acceleration
    command(
        p.HlGoTo(0.0, -0.25, 0.25, -0.25, 1.5, relative=True),
        lambda t: ground.go_to((0.0, -0.25, 0.25), -0.25, 1.5, t, floor, relative=True),
    )
    fly(2.0)
    same(p.HlStartTrajectory(4, 1.5, relative_position=True, relative_yaw=True, reversed=True))
    fly(4.5)
    same(p.HlLand(0.0, 2.0, use_current_yaw=True))
    fly(2.5)

    # Replay: each command at its time, then every output of the firmware's planner.
    timeline: list[tuple[float, int, object]] = [(t, 0, run) for t, run in commands]
    timeline += [(row[0], 1, row) for row in sent.positions]
    timeline += [(t, 2, None) for t in sent.stops]
    compared = stopped = 0
    for t, kind, item in sorted(timeline, key=lambda entry: (entry[0], entry[1])):
        if kind == 0:
            assert callable(item)
            item()
        elif kind == 1:
            point = ground.setpoint(t)
            assert point is not None, f"the firmware flies at {t}, the replica does not"
            _, x, y, z, yaw_deg = item  # type: ignore[misc]
            assert point.position == pytest.approx((x, y, z), abs=1e-9, rel=1e-12), t
            assert math.degrees(point.yaw_rad) == pytest.approx(yaw_deg, abs=1e-9), t
            compared += 1
        else:
            assert ground.setpoint(t) is None, f"the firmware stopped at {t}"
            stopped += 1
    assert compared > 1100  # 11.5 s of a 100 Hz planner
    assert stopped > 10  # after the landing, motors off
    assert ground.state is PlannerState.STOPPED
    # and the vehicle followed: back on the floor at the reversed dog-leg's start, x-y wise
    assert float(swarm.position[0][2]) < 0.05
