"""The safety stop's executor: shielded from cancellation, bounded by its own time limit.

``run_safety_stop(radios, vehicles)`` runs the two steps of the stop as a task of its own:

1. stop setpoints to every vehicle on every dongle at once (``RadioScheduler.stop_all``
   without the broadcast), each dongle bounded by ``SETPOINTS_TIMEOUT_S``; the vehicles of a
   dongle that is gone get theirs from the adopter (``radio.takeover``), acked as well;
2. the e-stop broadcast only where ``stop_plan.plan_estop`` says it is needed, each pipe from a
   dongle that serves it (or, when that dongle is gone, from the adopter), bounded by
   ``BROADCAST_TIMEOUT_S``.

A cancellation of the caller — a signal that got through, a sibling task failing, a test
harness — does not reach that task: it is counted and held off until the stop has finished
(the caller re-raises it afterwards). ``TIMEOUT_S`` bounds the whole stop all the same; when it
expires, the report holds what had been confirmed by then, and says so.
"""

from __future__ import annotations

import asyncio
import dataclasses
import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from swarmctl.radio.stopping import pipe_of
from swarmctl.radio.takeover import adopter, take_over
from swarmctl.station.stop_plan import (
    SafetyStopReport,
    VehicleAtStop,
    merge_unreached,
    plan_estop,
    stop_lines,
)

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping, Sequence

    from swarmctl.flight.states import FlightState
    from swarmctl.radio.link import VehicleLink
    from swarmctl.radio.scheduler import RadioScheduler
    from swarmctl.radio.stopping import Pipe, StopReport
    from swarmctl.station.stop_plan import EstopPlan

__all__ = [
    "BROADCAST_TIMEOUT_S",
    "SETPOINTS_TIMEOUT_S",
    "TIMEOUT_S",
    "run_safety_stop",
    "stop_and_record",
    "stop_when_gone",
    "vehicles_at_stop",
]

_log = logging.getLogger("swarmctl.station")

#: Each dongle's stop setpoints: a healthy dongle needs a few ms per vehicle; a vehicle that
#: does not answer costs its ARC retries (~1 ms each) per packet. Generous for a busy host.
SETPOINTS_TIMEOUT_S = 1.5
#: Each dongle's e-stop broadcasts (a few no-ack packets per pipe).
BROADCAST_TIMEOUT_S = 1.0
#: The whole stop, whatever happens inside it.
TIMEOUT_S = SETPOINTS_TIMEOUT_S + BROADCAST_TIMEOUT_S + 0.5


@dataclass(slots=True)
class _Progress:
    vehicles: Sequence[VehicleAtStop]
    setpoints: list[StopReport] = field(default_factory=list)
    plan: EstopPlan | None = None
    broadcasts: list[StopReport] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)

    def report(self, duration_s: float, complete: bool, interruptions: int) -> SafetyStopReport:
        names = tuple(v.name for v in self.vehicles)
        acked = tuple(n for n in names if any(n in r.reached for r in self.setpoints))
        reasons = {name: why for r in self.setpoints for name, why in r.why}
        plan = self.plan if self.plan is not None else plan_estop(self.vehicles, acked)
        out = {p for r in self.broadcasts for p in r.pipes}
        sent = tuple(p for p in plan.pipes if p in out)
        errors = [*(e for r in (*self.setpoints, *self.broadcasts) for e in r.errors)]
        return SafetyStopReport(
            vehicles=names,
            acked=acked,
            unreached=merge_unreached(names, acked, reasons),
            plan=plan,
            broadcast_pipes=sent,
            errors=tuple(dict.fromkeys([*errors, *self.errors])),
            duration_s=duration_s,
            complete=complete,
            interruptions=interruptions,
            dongles=tuple(self.setpoints),
        )


def _broadcasters(
    radios: Mapping[int, RadioScheduler], pipes: Sequence[Pipe]
) -> dict[int, list[Pipe]]:
    """Which dongle broadcasts on which pipe: one that serves it, else the adopter."""
    chosen: dict[int, list[Pipe]] = {}
    for pipe in pipes:
        serving = [i for i, s in radios.items() if any(pipe_of(k.target) == pipe for k in s.links)]
        alive = [i for i in serving if radios[i].error is None]
        speaker = alive[0] if alive else adopter(radios)
        if speaker is None and serving:
            speaker = serving[0]  # its report says the dongle has gone
        if speaker is not None:
            chosen.setdefault(speaker, []).append(pipe)
    return chosen


async def _adopted(radios: Mapping[int, RadioScheduler], gone: int) -> StopReport:
    """A gone dongle's vehicles stopped by the adopter (the plan decides the e-stop)."""
    return (await take_over(radios, gone, estop=False, timeout=SETPOINTS_TIMEOUT_S)).report


async def _stop(radios: Mapping[int, RadioScheduler], progress: _Progress) -> None:
    setpoints = [
        asyncio.ensure_future(
            s.stop_all(estop_broadcast=False, timeout=SETPOINTS_TIMEOUT_S)
            if s.error is None
            else _adopted(radios, i)
        )
        for i, s in radios.items()
    ]
    for future in asyncio.as_completed(setpoints):
        progress.setpoints.append(await future)
    acked = {name for report in progress.setpoints for name in report.reached}
    plan = progress.plan = plan_estop(progress.vehicles, acked)
    if not plan.needed:
        return
    jobs = _broadcasters(radios, plan.pipes)
    broadcasts = [
        asyncio.ensure_future(radios[i].broadcast_estop(pipes, timeout=BROADCAST_TIMEOUT_S))
        for i, pipes in jobs.items()
    ]
    for future in asyncio.as_completed(broadcasts):
        progress.broadcasts.append(await future)


async def run_safety_stop(
    radios: Mapping[int, RadioScheduler],
    vehicles: Sequence[VehicleAtStop],
    *,
    timeout_s: float = TIMEOUT_S,
) -> SafetyStopReport:
    """Stop every vehicle (module docstring); never raises, never cut short by a cancel.

    ``interruptions`` in the report counts the cancellations held off; the caller re-raises
    one after recording the report.
    """
    loop = asyncio.get_running_loop()
    started = loop.time()
    progress = _Progress(vehicles)
    task = loop.create_task(_stop(radios, progress))
    interruptions = 0
    current = asyncio.current_task()
    while not task.done():
        left = started + timeout_s - loop.time()
        if left <= 0:
            break
        try:
            await asyncio.wait((task,), timeout=left)
        except asyncio.CancelledError:
            interruptions += 1
            if current is not None:
                current.uncancel()
    complete = task.done()
    if not complete:
        _log.error("safety stop: not finished after %.1f s", timeout_s)
        task.cancel()
    elif not task.cancelled() and task.exception() is not None:
        error = task.exception()
        progress.errors.append(f"{type(error).__name__}: {error}")
        complete = False
    return progress.report(loop.time() - started, complete, interruptions)


def vehicles_at_stop(
    links: Sequence[VehicleLink], at_stop: Sequence[tuple[FlightState, bool]]
) -> list[VehicleAtStop]:
    """Each vehicle as the stop plan needs it: the core's ``at_stop()`` (its flight state, and
    whether it left the ground) beside the channel its link listens on."""
    return [
        VehicleAtStop(link.name, state, flew, pipe_of(link.target))
        for link, (state, flew) in zip(links, at_stop, strict=True)
    ]


async def stop_and_record(
    vehicles: Sequence[VehicleAtStop],
    radios: Mapping[int, RadioScheduler],
    note: Callable[[str], None],
    *,
    watchdog_armed: bool = False,
) -> SafetyStopReport:
    """The station's safety stop: the stop, and every fact it confirms as a ``note`` on the
    flight's timeline (and in the log: a warning unless all was confirmed).

    ``watchdog_armed``: the vehicles' e-stop watchdog was armed (onboard mode), which the
    report's lines must not leave out when they say what the next flight needs.
    """
    names = ", ".join(v.name for v in vehicles)
    note(f"safety stop: stop setpoints to {names}")
    report = await run_safety_stop(radios, vehicles)
    report = dataclasses.replace(report, watchdog_armed=watchdog_armed)
    level = logging.INFO if report.confirmed else logging.WARNING
    for line in stop_lines(report):
        note(f"safety stop: {line}")
        _log.log(level, "safety stop: %s", line)
    return report


async def stop_when_gone(
    radios: Mapping[int, RadioScheduler], index: int, note: Callable[[str], None]
) -> None:
    """Once dongle ``index`` is gone mid-flight, have another dongle stop its vehicles now.

    Without this they would keep their last thrust until the firmware's 2 s watchdog
    (``radio.takeover``). Each fact is a ``note`` (and a log line); returns without a word when
    the dongle was closed at the end of the flight.
    """
    error = await radios[index].wait_ended()
    if error is None:
        return
    names = ", ".join(link.name for link in radios[index].links)
    note(f"radio {index} gone ({error}): stopping {names} from another dongle")
    report = await take_over(radios, index)
    for line in report.lines():
        note(f"radio {index} gone: {line}")
        _log.warning("radio %d gone: %s", index, line)
