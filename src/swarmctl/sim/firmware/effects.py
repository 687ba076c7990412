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
- ``supervisor.infdmp`` ≠ 0 prints the supervisor state on the console and falls back to 0.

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
        elif name == "supervisor.infdmp" and value:
            state = STATE_NAMES[int(swarm.supervisor_state[index])]
            console += (
                f"SUP: Supervisor info ---\nSUP: State: {state}\nSUP: Bitfield: 0x{bitfield:04X}\n"
            )
            store.set(name, 0)
    return ParamEffects(console, _retune(swarm, index, gains) if gains else 0)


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
