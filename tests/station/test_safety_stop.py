"""The safety stop's executor: cancellations are held off, its own bound ends it, e-stops go
where the plan says, from a dongle that still runs."""

from __future__ import annotations

import asyncio
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from swarmctl.flight.states import FlightState as S
from swarmctl.model import DataRate
from swarmctl.radio.base import RadioTarget
from swarmctl.radio.stopping import StopReport
from swarmctl.runtime import run_lockstep
from swarmctl.station.safety_stop import run_safety_stop
from swarmctl.station.stop_plan import VehicleAtStop

if TYPE_CHECKING:
    from collections.abc import Collection, Coroutine, Mapping

    from swarmctl.radio.stopping import Pipe

A = (80, DataRate.RATE_2M)
B = (90, DataRate.RATE_2M)


@dataclass
class FakeLink:
    name: str
    target: RadioTarget


@dataclass
class FakeScheduler:
    """Answers like a dongle: acks from ``acking`` after ``delay_s``; records what it sent."""

    links: tuple[FakeLink, ...]
    acking: set[str]
    delay_s: float = 0.01
    error: Exception | None = None
    broadcasts: list[Pipe] = field(default_factory=list)
    stops: int = 0
    adopted: list[str] = field(default_factory=list)

    async def stop_all(self, *, estop_broadcast: bool, timeout: float) -> StopReport:  # noqa: ASYNC109
        assert not estop_broadcast
        await asyncio.sleep(self.delay_s)
        self.stops += 1
        names = [link.name for link in self.links]
        reached = tuple(n for n in names if n in self.acking and self.error is None)
        why = tuple((n, "no ack to 6 stop packets") for n in names if n not in reached)
        unreached = tuple(n for n, _ in why)
        return StopReport(reached, unreached, False, self.delay_s, (), why)

    async def stop_adopted(
        self,
        targets: Mapping[str, RadioTarget],
        *,
        estop_if_unreached: Collection[Pipe],
        timeout: float | None,  # noqa: ASYNC109
    ) -> StopReport:
        assert not estop_if_unreached  # the end-of-flight plan decides the e-stop
        await asyncio.sleep(self.delay_s)
        self.adopted.extend(targets)
        reached = tuple(n for n in targets if n in self.acking)
        why = tuple((n, "no ack to 12 stop packets") for n in targets if n not in reached)
        return StopReport(reached, tuple(n for n, _ in why), False, self.delay_s, (), why)

    async def broadcast_estop(self, pipes: Collection[Pipe], *, timeout: float) -> StopReport:  # noqa: ASYNC109
        await asyncio.sleep(self.delay_s)
        self.broadcasts.extend(pipes)
        return StopReport((), (), True, self.delay_s, (), (), tuple(pipes))


def link(name: str, pipe: Pipe) -> FakeLink:
    return FakeLink(name, RadioTarget(pipe[0], pipe[1], 0xE7E7E7E700))


def run(main: Coroutine[Any, Any, Any]) -> Any:
    return run_lockstep(main)


def test_a_landed_fleet_gets_stop_setpoints_and_no_broadcast() -> None:
    radio = FakeScheduler((link("cf1", A), link("cf2", A)), {"cf1", "cf2"})
    fleet = [VehicleAtStop("cf1", S.GROUNDED, True, A), VehicleAtStop("cf2", S.GROUNDED, True, A)]
    report = run(run_safety_stop({0: radio}, fleet))  # type: ignore[dict-item]
    assert report.confirmed
    assert report.acked == ("cf1", "cf2")
    assert radio.broadcasts == []


def test_cancellations_during_the_stop_are_held_off_until_it_has_finished() -> None:
    radio = FakeScheduler((link("cf1", A),), {"cf1"}, delay_s=0.3)
    fleet = [VehicleAtStop("cf1", S.HOVER, True, A)]

    async def main() -> tuple[Any, bool]:
        stopper = asyncio.ensure_future(run_safety_stop({0: radio}, fleet))  # type: ignore[dict-item]
        for _ in range(3):  # a second and third signal, 10 ms apart
            await asyncio.sleep(0.01)
            stopper.cancel()
        report = await stopper
        return report, stopper.cancelled()

    report, cancelled = run(main())
    assert not cancelled
    assert report.interruptions == 3
    assert report.complete
    assert report.confirmed
    assert radio.broadcasts == [A]  # it hovered: the e-stop went out after the setpoints


def test_the_stop_is_bounded_by_its_own_time_limit_and_keeps_what_was_confirmed() -> None:
    quick = FakeScheduler((link("cf1", A),), {"cf1"}, delay_s=0.01)
    stuck = FakeScheduler((link("cf2", B),), {"cf2"}, delay_s=60.0)
    fleet = [VehicleAtStop("cf1", S.GROUNDED, True, A), VehicleAtStop("cf2", S.GROUNDED, True, B)]

    async def main() -> tuple[Any, float]:
        loop = asyncio.get_running_loop()
        start = loop.time()
        report = await run_safety_stop({0: quick, 1: stuck}, fleet, timeout_s=1.0)  # type: ignore[dict-item]
        return report, loop.time() - start

    report, took = run(main())
    assert took < 1.1
    assert not report.complete
    assert report.acked == ("cf1",)
    assert report.unreached == (("cf2", "no report from its dongle"),)
    assert not report.confirmed


def test_an_estop_for_a_dead_dongles_channel_goes_out_from_one_that_still_runs() -> None:
    alive = FakeScheduler((link("cf1", A),), {"cf1"})
    dead = FakeScheduler((link("cf2", B),), set(), error=RuntimeError("unplugged"))
    fleet = [VehicleAtStop("cf1", S.GROUNDED, True, A), VehicleAtStop("cf2", S.HOVER, True, B)]
    report = run(run_safety_stop({0: alive, 1: dead}, fleet))  # type: ignore[dict-item]
    assert alive.broadcasts == [B]
    assert dead.broadcasts == []
    assert report.plan.pipes == (B,)
    assert report.broadcast_pipes == (B,)
    assert alive.adopted == ["cf2"]  # the adopter tried the stop setpoints first
    assert report.unreached == (("cf2", "no ack to 12 stop packets"),)


def test_a_dead_dongles_vehicle_acked_by_the_adopter_needs_no_estop() -> None:
    alive = FakeScheduler((link("cf1", A),), {"cf1", "cf2"})
    dead = FakeScheduler((link("cf2", B),), set(), error=RuntimeError("unplugged"))
    fleet = [
        VehicleAtStop("cf1", S.GROUNDED, True, A),
        VehicleAtStop("cf2", S.EMERGENCY, True, B),
    ]
    report = run(run_safety_stop({0: alive, 1: dead}, fleet))  # type: ignore[dict-item]
    assert alive.adopted == ["cf2"]
    assert dead.stops == 0  # a gone dongle is not asked
    assert report.acked == ("cf1", "cf2")
    assert not report.plan.needed
    assert alive.broadcasts == dead.broadcasts == []
    assert report.confirmed
