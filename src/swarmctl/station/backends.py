"""What a ``Station`` is given (``Backends``, a ``UiRunner``) and gives back (``StationResult``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeAlias

if TYPE_CHECKING:
    import asyncio
    from collections.abc import Callable, Coroutine, Mapping
    from contextlib import AbstractAsyncContextManager

    from swarmctl.commands import Command
    from swarmctl.config.schema import StationConfig
    from swarmctl.mocap.client import VrpnClient
    from swarmctl.model import Alert, LoopTiming, SwarmSnapshot
    from swarmctl.radio.scheduler import RadioScheduler, StopReport
    from swarmctl.station.reboot_plan import RebootOutcome
    from swarmctl.station.stop_plan import SafetyStopReport

__all__ = ["Backends", "StationResult", "UiRunner"]

#: ``ui(snapshots, commands, done)``: the terminal UI, the headless logger, or a test's driver.
UiRunner: TypeAlias = (
    "Callable[[Callable[[], SwarmSnapshot | None], asyncio.Queue[Command], asyncio.Event], "
    "Coroutine[Any, Any, None]]"
)


@dataclass(frozen=True, slots=True)
class Backends:
    """How the station reaches the outside world (real or simulated)."""

    open_mocap: Callable[[], AbstractAsyncContextManager[VrpnClient]]
    open_radios: Callable[[], AbstractAsyncContextManager[Mapping[int, RadioScheduler]]]
    open_radios_for: (
        Callable[[StationConfig], AbstractAsyncContextManager[Mapping[int, RadioScheduler]]] | None
    ) = None
    """The radios of part of the configuration only (its ``radios`` and ``vehicles``): what
    the reboot after an onboard flight opens again, so a dongle unplugged during the flight
    does not keep the others' vehicles from being confirmed. None: ``open_radios``."""


@dataclass(frozen=True, slots=True)
class StationResult:
    """How a flight ended."""

    duration_s: float
    final_states: Mapping[str, str]
    stop_reports: tuple[StopReport, ...]
    """Each dongle's report of the stop setpoints."""
    alerts: tuple[Alert, ...]
    timing: LoopTiming
    safety_stop: SafetyStopReport | None = None
    """What the safety stop confirmed (None when the radios never opened)."""
    reboot: RebootOutcome | None = None
    """What the reboot after an onboard flight confirmed (None: not an onboard flight, or
    the stop was interrupted)."""
