"""What a parameter write does to the simulated vehicle: the names that act (crtp.md §8).

The param subsystem only stores bytes; this module makes the written values act where their
names say so, after param_logic.c's callbacks and the modules that read them:

- controller gains and limits (``pid_rate``, ``pid_attitude``, ``posCtlPid``, ``velCtlPid``)
  and the battery thresholds (``pm.lowVoltage``, ``pm.criticalLowVoltage``) retune this
  vehicle's onboard model through ``SimSwarm.set_vehicle_params``. The simulator
  shares one gain between roll and pitch, so writing either sets both; a value the model
  refuses (a negative gain, a zero limit) stays in the param but not in the controller;
- ``stabilizer.stop`` ≠ 0 e-stops (supervisor.c ``paramEmergencyStop``);
- ``kalman.resetEstimation`` ≠ 0 resets the estimator (``SimSwarm.reset_estimator``) and
  falls back to 0, as the Kalman filter clears it once it has reset;
- ``supervisor.infdmp`` ≠ 0 prints the supervisor state on the console and falls back to 0;
- ``stabilizer.estimator`` and ``stabilizer.controller`` read back the active type: 0 selects
  the default (Kalman with a Flow deck, else complementary; the PID controller), a type the
  simulator does not have is refused and the active one stays; controller 2 switches the
  vehicle to the Mellinger controller and 1 back to PID (``SimSwarm.set_controller``), each
  initialised as the firmware's controllerInit does;
- the ``ctrlMel`` gains retune the Mellinger controller like the PID gains above;
- ``system.taskDump`` ≠ 0 answers on the console and falls back to 0.

Everything else (``crtpsrv.echoDelay``, ``hlCommander.groupmask``, ``commander.enHighLevel``,
``flightmode.posSet``) is read where it is used. Pure.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.errors import ConfigError
from swarmctl.sim.supervisor import STATE_NAMES

if TYPE_CHECKING:
    from collections.abc import Iterable

    from swarmctl.protocol import ParamValue
    from swarmctl.sim.firmware.params import ParamStore
    from swarmctl.sim.swarm import SimSwarm

__all__ = ["ParamEffects", "apply_param_effects"]


@dataclass(frozen=True, slots=True)
class ParamEffects:
    """What the writes caused that the firmware must pass on: console text, refused values."""

    console: str = ""
    refused: int = 0


def apply_param_effects(
    store: ParamStore, changed: Iterable[int], swarm: SimSwarm, index: int, bitfield: int
) -> ParamEffects:
    """Make the written parameters ``changed`` act on vehicle ``index`` (module docstring).

    ``bitfield`` is the supervisor bitfield to print for ``supervisor.infdmp``.
    """
    gains: dict[str, float] = {}
    console = ""
    refused = 0
    for ident in changed:
        spec = store.specs[ident]
        value = store.value(ident)
        if spec.vehicle_field is not None:
            gains[spec.vehicle_field] = float(value)
        name = spec.complete_name
        if name == "stabilizer.stop" and value:
            swarm.emergency_stop(index)
        elif name == "kalman.resetEstimation" and value:
            swarm.reset_estimator(index)
            store.set(name, 0)  # the estimator clears the flag once it has reset
        elif name == "stabilizer.controller":
            active, note = _controller(int(value), 2 if swarm.flies_mellinger(index) else 1)
            swarm.set_controller(index, active == _MELLINGER)
            if active != value:
                store.set(name, active)
                console += note
                refused += 1
        elif name in _SELECTORS:
            active, note = _SELECTORS[name](int(value), spec.default)
            if active != value:
                store.set(name, active)
                console += note
                refused += 1
        elif name == "system.taskDump" and value:
            console += _TASK_DUMP
            store.set(name, 0)
        elif name == "supervisor.infdmp" and value:
            state = STATE_NAMES[int(swarm.supervisor_state[index])]
            console += (
                f"SUP: Supervisor info ---\nSUP: State: {state}\nSUP: Bitfield: 0x{bitfield:04X}\n"
            )
            store.set(name, 0)
    return ParamEffects(console, refused + (_retune(swarm, index, gains) if gains else 0))


def _estimator(value: int, default: ParamValue) -> tuple[int, str]:
    """stabilizer.estimator: 0 picks the deck's choice, 1 and 2 are simulated, UKF is not."""
    if value == 0:
        return int(default), ""
    if value in (1, 2):
        return value, ""
    return int(default), "ESTIMATOR: only complementary (1) and Kalman (2) are simulated\n"


def _controller(value: int, active: int) -> tuple[int, str]:
    """stabilizer.controller: 0 picks the default (PID, 1), PID and Mellinger (2) are
    simulated; another type is refused and the ``active`` one stays (controllerInit)."""
    if value == 0:
        return 1, ""
    if value in (1, _MELLINGER):
        return value, ""
    return active, "CONTROLLER: only the PID (1) and Mellinger (2) controllers are simulated\n"


_MELLINGER = 2
_SELECTORS = {"stabilizer.estimator": _estimator}
_TASK_DUMP = (
    "SYS: Task dump: the simulated firmware runs its services as one event loop; "
    "it has no FreeRTOS tasks to list\n"
)


def _retune(swarm: SimSwarm, index: int, gains: dict[str, float]) -> int:
    """Hand controller parameters to the onboard model; returns how many it refused."""
    try:
        swarm.set_vehicle_params(index, gains)
    except ConfigError:
        refused = 0
        for field, value in gains.items():  # apply every value the model accepts
            try:
                swarm.set_vehicle_params(index, {field: value})
            except ConfigError:
                refused += 1
        return refused
    return 0
