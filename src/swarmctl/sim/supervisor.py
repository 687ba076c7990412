"""The firmware supervisor at 25 Hz as lane code (sim.md §3, crtp.md §4.3–4.5).

States and their codes follow the firmware's ``supervisorState_t`` order. A Crazyflie 2.x
auto-arms (no ``CONFIG_MOTORS_REQUIRE_ARMING``), so the sim goes straight from
PreFlChecksNotPassed to ReadyToFly when the vehicle is not tumbled; PreFlChecksPassed, Reset
and ExceptFreeFall are transient in the firmware and never held for a whole 40 ms step here.

Transitions per step, in priority order (only where the firmware has them):

- an expired e-stop watchdog (armed by the first keepalive, 1 s) → Locked;
- ReadyToFly → Flying when some motor ran within the last 2 s; Flying → Landed otherwise;
- Flying: tumbled → Crashed; setpoint older than 2 s → Locked (reboot needed);
  older than 0.5 s → WarningLevelOut;
- WarningLevelOut: tumbled or older than 2 s → Locked; a fresh setpoint → Flying;
- Landed → PreFlChecksNotPassed after 3 s (then auto-arm again); tumbled on the ground →
  PreFlChecksNotPassed (cannot arm while tumbled).

Tumble check on the filtered accelerometer (g): acc.z < 0.5 for > 1 s or < −0.2 for > 0.1 s;
free fall (all axes < 0.1 g) resets the timers. Pure: time is the ``t`` argument.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from swarmctl.sim import kernel_params as kp
from swarmctl.sim.jit import Lanes, jitable, select
from swarmctl.sim.state import (
    AX,
    AY,
    AZ,
    DOWN_SINCE,
    ESTOP_ARMED,
    ESTOP_LAST,
    LANDED_SINCE,
    LAST_MOTOR_TIME,
    M1,
    M2,
    M3,
    M4,
    SP_TIME,
    SUP_STATE,
    TILT_SINCE,
    TUMBLED,
)

if TYPE_CHECKING:
    from swarmctl.sim.state import FloatArray

__all__ = [
    "BIT_AUTO_ARMED",
    "BIT_CAN_BE_ARMED",
    "BIT_CAN_FLY",
    "BIT_CRASHED",
    "BIT_IS_ARMED",
    "BIT_IS_FLYING",
    "BIT_LOCKED",
    "BIT_TUMBLED",
    "CRASHED",
    "EXCEPT_FREE_FALL",
    "FLYING",
    "LANDED",
    "LOCKED",
    "PRE_FLIGHT_CHECKS_NOT_PASSED",
    "PRE_FLIGHT_CHECKS_PASSED",
    "READY_TO_FLY",
    "RESET",
    "STATE_NAMES",
    "WARNING_LEVEL_OUT",
    "mark_impacts",
    "motors_allowed",
    "supervise",
    "supervisor_bits",
]

PRE_FLIGHT_CHECKS_NOT_PASSED = 0
PRE_FLIGHT_CHECKS_PASSED = 1
READY_TO_FLY = 2
FLYING = 3
LANDED = 4
RESET = 5
WARNING_LEVEL_OUT = 6
EXCEPT_FREE_FALL = 7
LOCKED = 8
CRASHED = 9

#: Firmware spelling of each state code, for logs and messages.
STATE_NAMES = (
    "PreFlChecksNotPassed",
    "PreFlChecksPassed",
    "ReadyToFly",
    "Flying",
    "Landed",
    "Reset",
    "WarningLevelOut",
    "ExceptFreeFall",
    "Locked",
    "Crashed",
)

#: supervisor.info bitfield (crtp.md §4.4).
BIT_CAN_BE_ARMED = 1 << 0
BIT_IS_ARMED = 1 << 1
BIT_AUTO_ARMED = 1 << 2
BIT_CAN_FLY = 1 << 3
BIT_IS_FLYING = 1 << 4
BIT_TUMBLED = 1 << 5
BIT_LOCKED = 1 << 6
BIT_CRASHED = 1 << 7


@jitable
def motors_allowed(state: Lanes) -> Lanes:
    """Whether the motors may run: ReadyToFly, Flying, WarningLevelOut, Landed (sim.md §2.5)."""
    return (
        (state == READY_TO_FLY)
        | (state == FLYING)
        | (state == WARNING_LEVEL_OUT)
        | (state == LANDED)
    )


@jitable
def supervise(p: FloatArray, s: FloatArray, t: float, ix: Lanes) -> None:
    """One 25 Hz supervisor step at time ``t`` for the lanes ``ix``."""
    ax, ay, az = s[AX, ix], s[AY, ix], s[AZ, ix]
    ff = p[kp.FREEFALL_G, ix]
    falling = (np.abs(ax) < ff) & (np.abs(ay) < ff) & (np.abs(az) < ff)
    tilted = (az < p[kp.TILT_G, ix]) & np.logical_not(falling)
    upside_down = (az < p[kp.DOWN_G, ix]) & np.logical_not(falling)
    tilt_since = select(tilted, select(s[TILT_SINCE, ix] < 0.0, t, s[TILT_SINCE, ix]), -1.0)
    down_since = select(upside_down, select(s[DOWN_SINCE, ix] < 0.0, t, s[DOWN_SINCE, ix]), -1.0)
    tumbled = (tilted & (t - tilt_since > p[kp.TILT_S, ix])) | (
        upside_down & (t - down_since > p[kp.DOWN_S, ix])
    )
    spinning = np.maximum(np.maximum(s[M1, ix], s[M2, ix]), np.maximum(s[M3, ix], s[M4, ix]))
    last_motor = select(spinning > p[kp.IDLE_THRUST, ix], t, s[LAST_MOTOR_TIME, ix])
    flying = t - last_motor < p[kp.FLYING_TIMEOUT_S, ix]
    age = t - s[SP_TIME, ix]
    stale, dead = age > p[kp.LEVELOUT_S, ix], age > p[kp.SHUTDOWN_S, ix]
    state = s[SUP_STATE, ix]
    from_preflight = select(tumbled, PRE_FLIGHT_CHECKS_NOT_PASSED, READY_TO_FLY)
    from_ready = select(tumbled, PRE_FLIGHT_CHECKS_NOT_PASSED, select(flying, FLYING, READY_TO_FLY))
    from_flying = select(
        tumbled,
        CRASHED,
        select(dead, LOCKED, select(stale, WARNING_LEVEL_OUT, select(flying, FLYING, LANDED))),
    )
    from_levelout = select(
        tumbled | dead,
        LOCKED,
        select(np.logical_not(stale), FLYING, select(flying, WARNING_LEVEL_OUT, LANDED)),
    )
    landed_for = t - s[LANDED_SINCE, ix]
    from_landed = select(
        tumbled | (landed_for > p[kp.LANDED_TIMEOUT_S, ix]),
        PRE_FLIGHT_CHECKS_NOT_PASSED,
        select(flying, FLYING, LANDED),
    )
    new = select(
        state == PRE_FLIGHT_CHECKS_NOT_PASSED,
        from_preflight,
        select(
            state == READY_TO_FLY,
            from_ready,
            select(
                state == FLYING,
                from_flying,
                select(
                    state == WARNING_LEVEL_OUT,
                    from_levelout,
                    select(state == LANDED, from_landed, state),
                ),
            ),
        ),
    )
    estop_expired = (s[ESTOP_ARMED, ix] != 0.0) & (
        t - s[ESTOP_LAST, ix] > p[kp.ESTOP_TIMEOUT_S, ix]
    )
    new = select(estop_expired, LOCKED, new)
    s[LANDED_SINCE, ix] = select((new == LANDED) & (state != LANDED), t, s[LANDED_SINCE, ix])
    s[SUP_STATE, ix] = new
    s[TUMBLED, ix] = select(tumbled, 1.0, 0.0)
    s[TILT_SINCE, ix], s[DOWN_SINCE, ix] = tilt_since, down_since
    s[LAST_MOTOR_TIME, ix] = last_motor


@jitable
def mark_impacts(s: FloatArray, ix: Lanes, impact: Lanes) -> None:
    """Vehicles that hit the floor hard become Crashed (a Locked one stays Locked)."""
    state = s[SUP_STATE, ix]
    s[SUP_STATE, ix] = select(impact & (state != LOCKED), CRASHED, state)


def supervisor_bits(state: FloatArray, tumbled: FloatArray) -> npt.NDArray[np.int64]:
    """The ``supervisor.info`` bitfield per vehicle (crtp.md §4.4), as uint16-valued ints.

    A CF2 arms itself (auto-arm), so canBeArmed/isArmed/autoArmed follow the state.
    """
    armed = motors_allowed(state)
    can_be_armed = armed | (state == PRE_FLIGHT_CHECKS_PASSED)
    bits = np.where(can_be_armed, BIT_CAN_BE_ARMED, 0)
    bits |= np.where(armed, BIT_IS_ARMED | BIT_AUTO_ARMED, 0)
    is_tumbled = tumbled != 0.0
    bits |= np.where(armed & np.logical_not(is_tumbled), BIT_CAN_FLY, 0)
    bits |= np.where((state == FLYING) | (state == WARNING_LEVEL_OUT), BIT_IS_FLYING, 0)
    bits |= np.where(is_tumbled, BIT_TUMBLED, 0)
    bits |= np.where(state == LOCKED, BIT_LOCKED, 0)
    bits |= np.where(state == CRASHED, BIT_CRASHED, 0)
    return bits.astype(np.int64)


_STATES = np.arange(len(STATE_NAMES), dtype=np.float64)
#: ``supervisor_bits`` of every state (rows) without and with the tumble flag (columns).
_BITS_BY_STATE: tuple[tuple[int, int], ...] = tuple(
    zip(
        supervisor_bits(_STATES, np.zeros_like(_STATES)).tolist(),
        supervisor_bits(_STATES, np.ones_like(_STATES)).tolist(),
        strict=True,
    )
)


def supervisor_bits_one(state: float, tumbled: float) -> int:
    """``supervisor_bits`` of one vehicle, looked up instead of computed.

    The firmware reads the bitfield for every ``supervisor.info`` log sample and every
    supervisor query; a dozen NumPy calls on one-element arrays cost ~50 µs, the table ~0.3.
    """
    code = int(state)
    if code != state or not 0 <= code < len(_BITS_BY_STATE):
        return int(supervisor_bits(np.array([state]), np.array([tumbled]))[0])
    return _BITS_BY_STATE[code][tumbled != 0.0]
