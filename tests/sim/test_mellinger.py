"""The simulated Mellinger controller (``stabilizer.controller = 2``) flies as the firmware's.

controller_mellinger.c flies the HL commander's whole setpoint — position, velocity and
acceleration feed-forward — so the figure-8 that the PID controller trails by 0.5 s is tracked
to centimetres; it holds a hover; ``stabilizer.controller = 1`` hands back to the PID cascade;
and a velocity setpoint, which it does not handle (z in velocity mode makes its thrust vector
(0, 0, 1) N), asks for massThrust·1 N: full power, as on a real Crazyflie. These tests fly
through real radio packets in virtual time (docs/sim.md, "Onboard position control").
"""

from __future__ import annotations

import numpy as np
import pytest

from swarmctl import protocol as p
from swarmctl.sim.firmware.crazyflie import SimCrazyflie
from swarmctl.sim.swarm import SimSwarm
from tests.sim._firmware_host import PARAMS, PIPE, HostLink
from tests.sim.test_hl_tracking import TAKEOFF_S, Flight, fly_takeoff_and_figure8, write_param


@pytest.fixture(scope="module")
def flight() -> Flight:
    """One take-off, hover and figure-8 with the Mellinger controller (it takes a while)."""
    return fly_takeoff_and_figure8(controller=2)


def _hovering_link(controller: int) -> HostLink:
    """One vehicle taken to a 1 m position hold by streamed setpoints, extpos fed."""
    swarm = SimSwarm(PARAMS, np.zeros((1, 3)))
    link = HostLink(SimCrazyflie(swarm, 0, PIPE), step=0.0025)
    write_param(link, "stabilizer.controller", p.ParamType.U8, controller)
    _hold(link, (0.0, 0.0, 1.0), 6.0)
    return link


def _hold(link: HostLink, where: tuple[float, float, float], seconds: float) -> None:
    swarm = link.vehicle.swarm
    end = link.t + seconds
    while link.t < end:
        link.send(p.ExternalPosition(*(float(v) for v in swarm.position[0])))
        link.send(p.PositionSetpoint(*where, 0.0))


def test_the_figure8_is_tracked_to_centimetres(flight: Flight) -> None:
    """With feed-forward the path is the planned one, not a late copy: p95 error < 10 cm
    (3.9 cm when measured; PID: 0.46 m), the figure's size and end point kept. The 2ω y
    swing comes out a few centimetres wide each side: the thrust vector turns with the
    attitude loop's lag and body drag is not fed forward."""
    rows = range(flight.figure8_from, len(flight.t))
    path = np.array([flight.position[k] for k in rows])
    planned = np.array([flight.setpoint[k] for k in rows])
    error = np.linalg.norm(path - planned, axis=1)
    p95 = float(np.percentile(error, 95))
    assert p95 < 0.10, f"p95 tracking error {p95:.3f} m"
    assert np.ptp(path[:, 0]) == pytest.approx(1.0, abs=0.03)
    assert np.ptp(path[:, 1]) == pytest.approx(0.5, abs=0.1)
    assert tuple(path[-1, :2]) == pytest.approx(flight.hover[:2], abs=0.02)
    # No lag to speak of: the best-fitting delay is a few tens of milliseconds, not 0.5 s.
    delays = np.arange(0, 120)  # rows of 2.5 ms: 0-0.3 s
    residual = [
        float(np.percentile(np.linalg.norm(path[d:] - planned[: len(planned) - d], axis=1), 95))
        for d in delays
    ]
    assert int(np.argmin(residual)) * 0.0025 < 0.15


def test_the_take_off_ends_in_a_hover_over_the_start(flight: Flight) -> None:
    """After the 2 s take-off it holds 1 m within 2 cm and x, y within 1 cm (the z integral
    makes up for massThrust giving 3 % less than the weight)."""
    rows = range(flight.figure8_from)
    hover = np.array([flight.position[k] for k in rows if flight.t[k] > TAKEOFF_S + 3.0])
    assert np.all(np.abs(hover[:, 2] - 1.0) < 0.02)
    assert np.all(np.abs(hover[:, :2]) < 0.01)


def test_a_position_hold_stays_put_and_logs_its_integrals() -> None:
    link = _hovering_link(2)
    swarm = link.vehicle.swarm
    assert swarm.flies_mellinger(0)
    assert link.vehicle.parameter("stabilizer.controller") == 2
    assert tuple(swarm.position[0]) == pytest.approx((0.0, 0.0, 1.0), abs=0.015)
    assert np.linalg.norm(swarm.velocity[0]) < 0.01
    assert swarm.log_value(0, "ctrlMel.i_err_z") > 0.0  # it is making up the thrust shortfall
    assert swarm.log_value(0, "ctrlMel.zdz") == pytest.approx(1.0, abs=1e-3)
    assert swarm.log_value(0, "ctrlMel.cmd_thrust") == swarm.log_value(0, "stabilizer.thrust")


def test_switching_back_to_pid_flies_the_pid_cascade_again() -> None:
    """``stabilizer.controller = 1`` mid-hover: the PID cascade takes over from a reset and
    keeps the hold; a velocity field in the setpoint is ignored again, as PID does."""
    link = _hovering_link(2)
    swarm = link.vehicle.swarm
    write_param(link, "stabilizer.controller", p.ParamType.U8, 1)
    assert not swarm.flies_mellinger(0)
    frozen = swarm.log_value(0, "ctrlMel.cmd_thrust")
    _hold(link, (0.0, 0.0, 1.0), 4.0)
    assert tuple(swarm.position[0]) == pytest.approx((0.0, 0.0, 1.0), abs=0.03)
    assert swarm.log_value(0, "ctrlMel.cmd_thrust") == frozen  # Mellinger no longer runs
    assert link.vehicle.parameter("stabilizer.controller") == 1


def test_writing_the_active_controller_again_keeps_its_integrals() -> None:
    link = _hovering_link(2)
    swarm = link.vehicle.swarm
    before = swarm.log_value(0, "ctrlMel.i_err_z")
    write_param(link, "stabilizer.controller", p.ParamType.U8, 2)
    assert swarm.log_value(0, "ctrlMel.i_err_z") == pytest.approx(before, abs=2e-3)
    write_param(link, "stabilizer.controller", p.ParamType.U8, 1)
    write_param(link, "stabilizer.controller", p.ParamType.U8, 2)  # a switch: init resets them
    assert abs(swarm.log_value(0, "ctrlMel.i_err_z")) < 2e-3


def test_a_reboot_brings_back_the_pid_controller() -> None:
    link = _hovering_link(2)
    link.send(p.CrtpPacket(p.Port.LINK, 3, b"\xfe\xf0\x01"))  # F3 FE F0 01: reboot
    assert not link.vehicle.swarm.flies_mellinger(0)
    assert link.vehicle.parameter("stabilizer.controller") == 1
    assert link.vehicle.swarm.log_value(0, "ctrlMel.i_err_z") == 0.0


def test_a_controller_the_simulator_lacks_is_refused_and_the_active_one_stays() -> None:
    link = _hovering_link(2)
    write_param(link, "stabilizer.controller", p.ParamType.U8, 3)  # INDI
    link.poll(10)
    assert link.vehicle.parameter("stabilizer.controller") == 2
    assert link.vehicle.swarm.flies_mellinger(0)
    assert b"Mellinger (2)" in b"".join(link.console)
    write_param(link, "stabilizer.controller", p.ParamType.U8, 0)  # auto select: PID
    assert link.vehicle.parameter("stabilizer.controller") == 1
    assert not link.vehicle.swarm.flies_mellinger(0)


def test_a_velocity_setpoint_asks_for_full_thrust_as_on_the_firmware() -> None:
    """controller_mellinger.c has no velocity mode: with z not absolute its thrust vector is
    (0, 0, 1) N, i.e. 132000 counts, so the motors saturate and the vehicle climbs, while x
    and y stay level (no tilt is asked for)."""
    link = _hovering_link(2)
    swarm = link.vehicle.swarm
    end = link.t + 0.3
    while link.t < end:
        link.send(p.ExternalPosition(*(float(v) for v in swarm.position[0])))
        link.send(p.VelocityWorldSetpoint(0.5, 0.0, 0.0, 0.0))
    assert swarm.log_value(0, "ctrlMel.cmd_thrust") > 100000.0
    assert np.all(swarm.motor_pwm[0] > 60000.0)
    assert float(swarm.velocity[0][2]) > 1.0
    assert abs(float(swarm.velocity[0][0])) < 0.05


def test_a_hover_setpoint_holds_height_and_ignores_the_horizontal_velocity() -> None:
    """Hover (z absolute, vx/vy velocity): only the z loop and levelling act."""
    link = _hovering_link(2)
    swarm = link.vehicle.swarm
    end = link.t + 2.0
    while link.t < end:
        link.send(p.ExternalPosition(*(float(v) for v in swarm.position[0])))
        link.send(p.HoverSetpoint(0.5, 0.0, 0.0, 1.0))
    assert float(swarm.position[0][2]) == pytest.approx(1.0, abs=0.03)
    assert np.linalg.norm(swarm.velocity[0][:2]) < 0.05


def test_numpy_and_compiled_agree_with_both_controllers_in_one_swarm() -> None:
    """Lane code: under NumPy the PID lanes and the Mellinger lanes run on their own subsets,
    and give the numbers the per-vehicle compiled kernel gives."""

    def run(compiled: bool) -> SimSwarm:
        swarm = SimSwarm(PARAMS, np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), compiled=compiled)
        swarm.set_controller(1, True)
        t = 0.0
        for k in range(300):
            t = round(t + 0.01, 9)
            for i in range(2):
                swarm.external_position(i, *(float(v) for v in swarm.position[i]), t)
                swarm.set_position_setpoint(
                    i, float(i), 0.1 * min(k, 100) / 100, 0.6, 0.0, t, (0.0, 0.1, 0.0)
                )
            swarm.advance(t)
        return swarm

    slow, fast = run(False), run(True)
    assert float(fast.position[1][2]) > 0.4
    np.testing.assert_allclose(fast.position, slow.position, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(fast.motor_pwm, slow.motor_pwm, rtol=1e-9, atol=1e-6)
