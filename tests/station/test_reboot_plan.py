"""The reboot decision after an onboard flight, and its words: only what was confirmed."""

from __future__ import annotations

from swarmctl.flight.states import FlightState as S
from swarmctl.model import DataRate
from swarmctl.protocol import SupervisorFlag
from swarmctl.station.reboot_plan import RebootOutcome, RebootPlan, plan_reboot, reboot_lines
from swarmctl.station.stop_plan import SafetyStopReport, VehicleAtStop, plan_estop

A = (80, DataRate.RATE_2M)
B = (90, DataRate.RATE_2M)
CAN_FLY = int(SupervisorFlag.CAN_BE_ARMED | SupervisorFlag.CAN_FLY)
LOCKED = int(SupervisorFlag.IS_LOCKED)


def report(vehicles: list[VehicleAtStop], acked: tuple[str, ...]) -> SafetyStopReport:
    plan = plan_estop(vehicles, acked)
    return SafetyStopReport(
        vehicles=tuple(v.name for v in vehicles),
        acked=acked,
        unreached=tuple((v.name, "no ack") for v in vehicles if v.name not in acked),
        plan=plan,
        broadcast_pipes=plan.pipes,
        errors=(),
        duration_s=0.02,
        complete=True,
    )


def test_only_the_vehicles_confirmed_landed_and_unlocked_are_rebooted() -> None:
    vehicles = [
        VehicleAtStop("cf1", S.GROUNDED, True, A),
        VehicleAtStop("cf2", S.EMERGENCY, True, A),
        VehicleAtStop("cf3", S.GROUNDED, True, A),
        VehicleAtStop("cf4", S.GROUNDED, False, A),
        VehicleAtStop("cf5", S.HOVER, True, B),
        VehicleAtStop("cf6", S.GROUNDED, True, B),
        VehicleAtStop("cf7", None, False, A),
    ]
    stop = report(vehicles, ("cf1", "cf2", "cf3", "cf5", "cf6"))
    assert stop.plan.latched == ("cf5", "cf6")  # cf5 was in the air: its channel is e-stopped
    infos = [CAN_FLY, LOCKED, LOCKED, None, CAN_FLY, CAN_FLY, None]
    plan = plan_reboot(vehicles, stop, infos)
    assert plan.reboot == ("cf1",)
    assert plan.kept == (
        ("cf2", "its motors were stopped in flight (EMERGENCY)"),
        ("cf3", "its supervisor was already locked (emergency stop)"),
        ("cf4", "not confirmed landed (stop not acked)"),
        ("cf5", "e-stop broadcast on its channel"),
        ("cf6", "e-stop broadcast on its channel"),
        ("cf7", "not confirmed landed (never controlled)"),
    )


def test_a_supervisor_that_does_not_let_the_motors_run_is_left_alone() -> None:
    vehicles = [VehicleAtStop("cf1", S.GROUNDED, True, A)]
    plan = plan_reboot(vehicles, report(vehicles, ("cf1",)), [int(SupervisorFlag.CAN_BE_ARMED)])
    assert plan.reboot == ()
    assert plan.kept == (
        ("cf1", "its supervisor did not let the motors run (tumbled or e-stopped)"),
    )


def test_turned_off_nothing_is_rebooted_and_each_is_named() -> None:
    vehicles = [VehicleAtStop("cf1", S.GROUNDED, True, A), VehicleAtStop("cf2", S.HOVER, True, B)]
    plan = plan_reboot(vehicles, report(vehicles, ("cf1", "cf2")), [None, None], enabled=False)
    assert plan.reboot == ()
    assert plan.kept == (
        ("cf1", "flight.reboot_after_onboard is false"),
        ("cf2", "e-stop broadcast on its channel"),
    )


def test_the_lines_claim_only_what_answered() -> None:
    plan = RebootPlan(("cf1", "cf2", "cf3"), (("cf4", "e-stop broadcast on its channel"),))
    outcome = RebootOutcome(
        plan,
        answered=(("cf1", 1.2), ("cf2", 1.45)),
        failed=(("cf3", "no answer within 5 s"),),
    )
    assert outcome.ready == ("cf1", "cf2")
    assert reboot_lines(outcome) == [
        "cf1, cf2: rebooted, ready for the next flight (answering again 1.20–1.45 s after the "
        "reboot)",
        "cf3: reboot not confirmed (no answer within 5 s): power-cycle it",
        "cf4: not rebooted (e-stop broadcast on its channel): stays locked: power-cycle it",
    ]


def test_an_interrupted_stop_reboots_nothing_and_says_they_stay_locked() -> None:
    outcome = RebootOutcome(RebootPlan(("cf1", "cf2"), ()), skipped="the stop was interrupted")
    assert outcome.ready == ()
    assert reboot_lines(outcome) == [
        "cf1, cf2: not rebooted (the stop was interrupted): stay locked: power-cycle them"
    ]
