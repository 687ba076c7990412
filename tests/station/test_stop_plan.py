"""The e-stop decision and the words of the safety stop: only what was confirmed."""

from __future__ import annotations

from swarmctl.flight.states import FlightState as S
from swarmctl.model import DataRate
from swarmctl.station.stop_plan import (
    SafetyStopReport,
    VehicleAtStop,
    estop_reason,
    plan_estop,
    stop_lines,
)

A = (80, DataRate.RATE_2M)
B = (90, DataRate.RATE_2M)


def vehicle(name: str, state: S | None, *, flew: bool = True, pipe: object = A) -> VehicleAtStop:
    return VehicleAtStop(name, state, flew, pipe)  # type: ignore[arg-type]


def test_landed_and_acked_needs_only_stop_setpoints() -> None:
    assert estop_reason(vehicle("cf1", S.GROUNDED), acked=True) is None
    assert estop_reason(vehicle("cf1", S.EMERGENCY), acked=True) is None


def test_airborne_needs_the_estop_even_when_it_acked() -> None:
    for state in (S.TAKEOFF, S.HOVER, S.GOTO, S.FOLLOW, S.LANDING, S.FAILSAFE):
        assert estop_reason(vehicle("cf1", state), acked=True) == f"in {state.name}"
        assert (
            estop_reason(vehicle("cf1", state), acked=False) == f"in {state.name}, stop not acked"
        )


def test_landed_but_silent_after_flying_needs_the_estop() -> None:
    assert estop_reason(vehicle("cf1", S.GROUNDED), acked=False) == "GROUNDED, stop not acked"


def test_a_vehicle_that_never_flew_needs_no_estop_even_if_silent() -> None:
    assert estop_reason(vehicle("cf1", S.GROUNDED, flew=False), acked=False) is None
    assert estop_reason(vehicle("cf1", None, flew=False), acked=False) is None


def test_the_plan_broadcasts_only_on_the_pipes_that_need_it_and_names_who_latches() -> None:
    fleet = [
        vehicle("cf1", S.GROUNDED, pipe=A),
        vehicle("cf2", S.HOVER, pipe=A),
        vehicle("cf3", S.GROUNDED, pipe=B),
        vehicle("cf4", S.GROUNDED, pipe=B),
    ]
    plan = plan_estop(fleet, acked={"cf1", "cf2", "cf3", "cf4"})
    assert plan.needed
    assert plan.pipes == (A,)
    assert plan.reasons == (("cf2", "in HOVER"),)
    assert plan.latched == ("cf1", "cf2")  # cf1 shares cf2's channel: it locks too
    clean = plan_estop(
        [vehicle("cf1", S.GROUNDED), vehicle("cf3", S.GROUNDED, pipe=B)], {"cf1", "cf3"}
    )
    assert not clean.needed
    assert clean.pipes == clean.latched == ()


def report(**changes: object) -> SafetyStopReport:
    fleet = [vehicle("cf1", S.GROUNDED), vehicle("cf2", S.GROUNDED, pipe=B)]
    values: dict[str, object] = {
        "vehicles": ("cf1", "cf2"),
        "acked": ("cf1", "cf2"),
        "unreached": (),
        "plan": plan_estop(fleet, {"cf1", "cf2"}),
        "broadcast_pipes": (),
        "errors": (),
        "duration_s": 0.0123,
        "complete": True,
    }
    values.update(changes)
    return SafetyStopReport(**values)  # type: ignore[arg-type]


def test_a_clean_stop_says_so_and_claims_no_more() -> None:
    clean = report()
    assert clean.confirmed
    assert stop_lines(clean) == [
        "stop setpoints acked by cf1, cf2 (2 of 2) in 0.012 s",
        "no e-stop broadcast: every vehicle is confirmed landed with its motors stopped "
        "(the next flight needs no power cycle)",
    ]


def test_a_clean_stop_with_the_watchdog_armed_does_not_promise_an_unlocked_vehicle() -> None:
    lines = stop_lines(report(watchdog_armed=True))
    assert lines[1] == (
        "no e-stop broadcast: every vehicle is confirmed landed with its motors stopped "
        "(their armed e-stop watchdog locks them once the station stops kicking it, "
        "unless they are rebooted)"
    )
    assert not any("needs no power cycle" in line for line in lines)


def test_an_unreached_vehicle_is_named_with_the_reason_and_the_broadcast_pipes_listed() -> None:
    fleet = [vehicle("cf1", S.HOVER), vehicle("cf2", S.HOVER, pipe=B)]
    plan = plan_estop(fleet, {"cf1"})
    partial = report(
        acked=("cf1",),
        unreached=(("cf2", "radio 1 unplugged"),),
        plan=plan,
        broadcast_pipes=(A,),
        errors=("radio 1 unplugged",),
    )
    assert not partial.confirmed
    lines = stop_lines(partial)
    assert lines[0] == "stop setpoints acked by cf1 (1 of 2) in 0.012 s"
    assert "NOT confirmed: cf2: radio 1 unplugged" in lines
    assert "e-stop broadcast on 80/2M (cf1 in HOVER): cf1 stay locked until power-cycled" in lines
    assert "e-stop broadcast NOT sent on 90/2M (cf2 in HOVER, stop not acked)" in lines
    assert not any("every vehicle" in line for line in lines)


def test_a_stop_cut_by_its_time_limit_says_it_gave_up() -> None:
    fleet = [vehicle("cf1", S.GROUNDED), vehicle("cf2", S.GROUNDED, pipe=B)]
    cut = report(
        acked=(),
        unreached=(("cf1", "timed out"), ("cf2", "timed out")),
        plan=plan_estop(fleet, set()),
        complete=False,
    )
    assert not cut.confirmed
    lines = stop_lines(cut)
    assert lines[0] == "stop setpoints acked by none (0 of 2) in 0.012 s"
    assert not any(line.startswith("no e-stop") for line in lines)
    assert lines[-1] == "gave up after 0.01 s: the stop's time limit"
