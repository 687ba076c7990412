"""The operator's pure decisions: selection, follow toggle, two-step quit."""

from __future__ import annotations

from swarmctl.commands import (
    EmergencyStop,
    GoTo,
    Land,
    Nudge,
    Quit,
    Select,
    SelectStep,
    Takeoff,
    ToggleFollow,
    parse_key,
)
from swarmctl.core.operator import Operator, QuitMode
from swarmctl.flight.states import (
    EmergencyStopRequested,
    FollowOff,
    FollowOn,
    GoToRequested,
    LandRequested,
    NudgeRequested,
    TakeoffRequested,
)

NAMES = ("cf1", "cf2", "cf3")


def test_without_a_selection_keys_broadcast_to_all() -> None:
    operator = Operator(NAMES)
    decision = operator.apply(Takeoff(), None)
    assert decision.broadcast == TakeoffRequested()
    assert decision.events == ()


def test_a_selection_targets_one_vehicle_until_all_is_selected_again() -> None:
    operator = Operator(NAMES)
    assert operator.apply(Select(2), None).notes == ("keys act on cf2",)
    assert operator.selected_name == "cf2"
    assert operator.apply(Land(), None).events == ((1, LandRequested()),)
    operator.apply(Select(None), None)
    assert operator.selected_name is None
    assert operator.apply(Land(), None).broadcast == LandRequested()


def test_selecting_a_missing_vehicle_keeps_the_selection() -> None:
    operator = Operator(NAMES)
    operator.apply(Select(1), None)
    assert operator.apply(Select(4), None).notes == ("there is no vehicle 4",)
    assert operator.selected_name == "cf1"


def test_a_named_vehicle_overrides_the_selection_and_unknown_names_are_noted() -> None:
    operator = Operator(NAMES)
    operator.apply(Select(1), None)
    assert operator.apply(Takeoff("cf3"), None).events == ((2, TakeoffRequested()),)
    assert operator.apply(Takeoff("cf9"), None).notes == ("no vehicle called 'cf9'",)


def test_follow_needs_the_leader_and_toggles() -> None:
    operator = Operator(NAMES)
    assert operator.apply(ToggleFollow(), None).notes == ("follow needs the leader body in view",)
    assert not operator.follow
    on = operator.apply(ToggleFollow(), (0.0, 0.0, 1.0))
    assert operator.follow
    assert on.broadcast == FollowOn((0.0, 0.0, 1.0))
    off = operator.apply(ToggleFollow(), (0.0, 0.0, 1.0))
    assert not operator.follow
    assert off.broadcast == FollowOff()


def test_first_quit_lands_everything_second_quit_stops_now() -> None:
    operator = Operator(NAMES)
    operator.apply(Select(2), None)
    first = operator.apply(Quit(), None)
    assert operator.quit is QuitMode.LANDING
    assert first.broadcast == LandRequested()  # every vehicle, whatever is selected
    second = operator.apply(Quit(), None)
    assert operator.quit is QuitMode.NOW
    assert second.broadcast is None
    assert second.events == ()


def test_an_immediate_quit_stops_at_once() -> None:
    operator = Operator(NAMES)
    operator.apply(Quit(immediate=True), None)
    assert operator.quit is QuitMode.NOW


def test_once_quitting_only_land_stop_select_and_quit_act() -> None:
    operator = Operator(["cf1", "cf2"])
    operator.apply(Quit(), None)
    for command in (Takeoff(), GoTo(0.0, 0.0, 1.0), Nudge(dz=0.1), ToggleFollow()):
        refused = operator.apply(command, (0.0, 0.0, 1.0))
        assert refused.broadcast is None
        assert refused.events == ()
        assert refused.notes == (f"quitting: {type(command).__name__} refused",)
    assert operator.apply(Land(), None).broadcast is not None
    assert operator.apply(Select(2), None).notes == ("keys act on cf2",)
    assert operator.apply(EmergencyStop(), None).events == ((1, EmergencyStopRequested()),)


def test_once_quitting_a_gesture_may_land_or_stop_but_not_fly() -> None:
    operator = Operator(NAMES)
    moves = (TakeoffRequested(), GoToRequested((0.0, 0.0, 1.0), None), NudgeRequested(0, 0, 0.1))
    everything = (*moves, FollowOn((0.0, 0.0, 1.0)), LandRequested(), EmergencyStopRequested())
    assert all(operator.allows(event) for event in everything)
    operator.apply(Quit(), None)
    assert not any(operator.allows(event) for event in (*moves, FollowOn((0.0, 0.0, 1.0))))
    assert operator.allows(LandRequested())
    assert operator.allows(EmergencyStopRequested())
    assert operator.allows(FollowOff())


def test_tab_and_shift_tab_step_through_every_vehicle_and_wrap() -> None:
    operator = Operator(NAMES)
    assert parse_key("tab") == SelectStep(1)
    assert parse_key("s-tab") == SelectStep(-1)
    picked = [operator.apply(SelectStep(1), None) and operator.selected_name for _ in range(4)]
    assert picked == ["cf1", "cf2", "cf3", "cf1"]
    operator.apply(Select(None), None)
    operator.apply(SelectStep(-1), None)
    assert operator.selected_name == "cf3"
    assert operator.apply(Land(), None).events == ((2, LandRequested()),)


def test_stepping_reaches_vehicles_past_the_number_keys() -> None:
    names = tuple(f"cf{i}" for i in range(1, 50))
    operator = Operator(names)
    for _ in range(12):
        operator.apply(SelectStep(1), None)
    assert operator.selected_name == "cf12"
