"""The operator's pure decisions: selection, follow toggle, two-step quit."""

from __future__ import annotations

from swarmctl import commands as cmd
from swarmctl.flight import states as ev
from swarmctl.station.operator import Operator, QuitMode

NAMES = ("cf1", "cf2", "cf3")


def test_without_a_selection_keys_broadcast_to_all() -> None:
    operator = Operator(NAMES)
    decision = operator.apply(cmd.Takeoff(), None)
    assert decision.broadcast == ev.Takeoff()
    assert decision.events == ()


def test_a_selection_targets_one_vehicle_until_all_is_selected_again() -> None:
    operator = Operator(NAMES)
    assert operator.apply(cmd.Select(2), None).notes == ("keys act on cf2",)
    assert operator.selected_name == "cf2"
    assert operator.apply(cmd.Land(), None).events == ((1, ev.Land()),)
    operator.apply(cmd.Select(None), None)
    assert operator.selected_name is None
    assert operator.apply(cmd.Land(), None).broadcast == ev.Land()


def test_selecting_a_missing_vehicle_keeps_the_selection() -> None:
    operator = Operator(NAMES)
    operator.apply(cmd.Select(1), None)
    assert operator.apply(cmd.Select(4), None).notes == ("there is no vehicle 4",)
    assert operator.selected_name == "cf1"


def test_a_named_vehicle_overrides_the_selection_and_unknown_names_are_noted() -> None:
    operator = Operator(NAMES)
    operator.apply(cmd.Select(1), None)
    assert operator.apply(cmd.Takeoff("cf3"), None).events == ((2, ev.Takeoff()),)
    assert operator.apply(cmd.Takeoff("cf9"), None).notes == ("no vehicle called 'cf9'",)


def test_follow_needs_the_leader_and_toggles() -> None:
    operator = Operator(NAMES)
    assert operator.apply(cmd.ToggleFollow(), None).notes == (
        "follow needs the leader body in view",
    )
    assert not operator.follow
    on = operator.apply(cmd.ToggleFollow(), (0.0, 0.0, 1.0))
    assert operator.follow
    assert on.broadcast == ev.FollowOn((0.0, 0.0, 1.0))
    off = operator.apply(cmd.ToggleFollow(), (0.0, 0.0, 1.0))
    assert not operator.follow
    assert off.broadcast == ev.FollowOff()


def test_first_quit_lands_everything_second_quit_stops_now() -> None:
    operator = Operator(NAMES)
    operator.apply(cmd.Select(2), None)
    first = operator.apply(cmd.Quit(), None)
    assert operator.quit is QuitMode.LANDING
    assert first.broadcast == ev.Land()  # every vehicle, whatever is selected
    second = operator.apply(cmd.Quit(), None)
    assert operator.quit is QuitMode.NOW
    assert second.broadcast is None
    assert second.events == ()


def test_an_immediate_quit_stops_at_once() -> None:
    operator = Operator(NAMES)
    operator.apply(cmd.Quit(immediate=True), None)
    assert operator.quit is QuitMode.NOW


def test_once_quitting_only_land_stop_select_and_quit_act() -> None:
    operator = Operator(["cf1", "cf2"])
    operator.apply(cmd.Quit(), None)
    for command in (cmd.Takeoff(), cmd.GoTo(0.0, 0.0, 1.0), cmd.Nudge(dz=0.1), cmd.ToggleFollow()):
        refused = operator.apply(command, (0.0, 0.0, 1.0))
        assert refused.broadcast is None
        assert refused.events == ()
        assert refused.notes == (f"quitting: {type(command).__name__} refused",)
    assert operator.apply(cmd.Land(), None).broadcast is not None
    assert operator.apply(cmd.Select(2), None).notes == ("keys act on cf2",)
    assert operator.apply(cmd.EmergencyStop(), None).events == ((1, ev.EmergencyStop()),)
