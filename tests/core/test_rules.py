"""The swarm's flight rules on the pure core: events in, outputs out, no event loop.

``configs/four.yaml`` (four vehicles, the ``hand`` leader body) drives a ``SwarmCore`` with
plain numbers: link states, telemetry readings and mocap frames at 100 Hz, keys as commands.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from swarmctl.commands import GoTo, Land, Quit, Select, Takeoff, ToggleFollow
from swarmctl.config import load
from swarmctl.core import (
    Finish,
    GestureReading,
    LinkStatus,
    OperatorCommand,
    PoseFrame,
    PublishSnapshot,
    RaiseAlert,
    ScriptStep,
    SendSetpoints,
    SnapshotDue,
    SwarmCore,
    TelemetryReading,
    WriteRecord,
)
from swarmctl.flight import HandPose
from swarmctl.flight.states import FlightState
from swarmctl.mocap.bodies import BodyPose
from swarmctl.protocol import SupervisorFlag
from swarmctl.recording import EventKind, EventRecord

if TYPE_CHECKING:
    from swarmctl.config.schema import StationConfig
    from swarmctl.core import Event, Output

FOUR = Path(__file__).resolve().parents[2] / "configs" / "four.yaml"
PERIOD = 0.01
NAMES = ("cf1", "cf2", "cf3", "cf4")


class Flight:
    """A core, the newest pose of every body, and every output it gave, on a virtual clock."""

    def __init__(self, config: StationConfig | None = None) -> None:
        self.config = config or load(FOUR)
        self.core = SwarmCore(self.config, 0.0, itertools.count().__next__)
        self.now = 0.0
        self.ticks = 0
        self.positions = {v.body: v.start for v in self.config.vehicles}
        self.hidden: set[str] = set()
        self.outputs: list[Output] = []

    def give(self, event: Event) -> list[Output]:
        out = self.core.handle(event, self.now)
        self.outputs += out
        return out

    def key(self, command: object) -> list[Output]:
        return self.give(OperatorCommand(command))  # type: ignore[arg-type]

    def connect(self, *indices: int) -> None:
        """Link up and telemetry flowing (yaw 0, like the mocap) for these vehicles."""
        for i in indices or range(len(self.config.vehicles)):
            self.give(LinkStatus(i, "ready", ""))
            self.give(TelemetryReading(i, (3.9, 0.0, 0.0, 0.0)))

    def run(self, seconds: float) -> None:
        """Frames at 100 Hz for ``seconds``: each body where it is told to be, unless hidden."""
        for _ in range(round(seconds / PERIOD)):
            self.ticks += 1
            self.now = round(self.ticks * PERIOD, 9)
            poses = {}
            for body, position in self.positions.items():
                if body not in self.hidden:
                    poses[body] = BodyPose(
                        body, position, (0.0, 0.0, 0.0, 1.0), 0.0, self.now, self.now, self.ticks
                    )
            self.give(PoseFrame(poses))
            self.follow_setpoints()

    def follow_setpoints(self) -> None:
        """Each airborne vehicle is where its setpoint is (a perfect plant)."""
        tick = self.core.last_tick
        if tick is None:
            return
        for i, vehicle in enumerate(self.config.vehicles):
            target = getattr(tick.setpoints[i], "target", None)
            if target is not None:
                self.positions[vehicle.body] = target

    def states(self) -> dict[str, str]:
        return self.core.final_states()

    def alerts(self) -> list[tuple[str | None, str]]:
        return [(o.alert.vehicle, o.alert.text) for o in self.outputs if isinstance(o, RaiseAlert)]

    def events(self, kind: EventKind) -> list[EventRecord]:
        return [
            o.record
            for o in self.outputs
            if isinstance(o, WriteRecord)
            and isinstance(o.record, EventRecord)
            and o.record.kind is kind
        ]


def ready_flight() -> Flight:
    flight = Flight()
    flight.connect()
    flight.run(0.1)
    assert flight.core.ready
    return flight


def test_takeoff_before_ready_is_refused_naming_what_it_waits_for() -> None:
    flight = Flight()
    flight.run(0.1)
    flight.key(Takeoff())
    assert flight.alerts() == [(name, "not ready to fly: radio") for name in NAMES]
    flight.connect(0)
    flight.run(0.02)
    flight.outputs.clear()
    flight.key(Takeoff("cf1"))
    flight.key(Takeoff("cf2"))
    assert flight.alerts() == [("cf2", "not ready to fly: radio")]
    flight.run(0.01)
    assert flight.states()["cf1"] == "TAKEOFF"


def test_a_stale_body_is_named_and_the_others_take_off() -> None:
    flight = ready_flight()
    flight.hidden.add("cf1")
    flight.run(0.2)  # mocap_hold_after_s is 0.1 s
    flight.key(Takeoff())
    assert flight.alerts() == [("cf1", "not ready to fly: mocap body 'cf1' is not fresh")]
    flight.run(0.01)
    assert list(flight.states().values()) == ["GROUNDED", "TAKEOFF", "TAKEOFF", "TAKEOFF"]


def test_readiness_waits_for_telemetry_and_the_yaw_sync() -> None:
    flight = Flight()
    flight.give(LinkStatus(0, "ready", ""))
    assert flight.core.vehicles[0].progress == "telemetry"
    flight.give(TelemetryReading(0, (3.9, 0.0, 0.0, 0.0)))
    assert flight.core.vehicles[0].progress == "yaw sync"
    flight.run(0.01)
    assert flight.core.vehicles[0].progress == ""
    assert not flight.core.ready  # the other three are not connected
    flight.connect(1, 2, 3)
    flight.run(0.01)
    assert flight.core.ready


def test_a_swarm_wide_takeoff_skips_the_vehicles_in_the_air_quietly() -> None:
    flight = ready_flight()
    flight.key(Takeoff("cf1"))
    flight.run(0.5)
    flight.outputs.clear()
    flight.key(Takeoff())
    assert flight.alerts() == []
    flight.run(0.01)
    assert set(flight.states().values()) == {"TAKEOFF"}
    assert [e.vehicle for e in flight.events(EventKind.STATE)] == ["cf2", "cf3", "cf4"]


def test_a_takeoff_of_one_vehicle_in_the_air_says_why_not() -> None:
    flight = ready_flight()
    flight.key(Takeoff("cf1"))
    flight.run(0.1)
    flight.key(Takeoff("cf1"))
    assert flight.alerts()[-1] == ("cf1", "TakeoffRequested is not allowed in TAKEOFF")


def test_a_swarm_wide_goto_during_takeoff_is_refused_with_an_alert() -> None:
    flight = ready_flight()
    flight.key(Takeoff("cf1"))
    flight.key(Takeoff("cf2"))
    flight.run(0.5)
    flight.outputs.clear()
    flight.key(GoTo(0.0, 0.0, 1.0))
    # the two taking off say why, as they would for a goto of their own; the grounded two
    # are not concerned
    assert flight.alerts() == [
        ("cf1", "GoToRequested is not allowed in TAKEOFF"),
        ("cf2", "GoToRequested is not allowed in TAKEOFF"),
    ]
    one = flight.alerts()[0]
    flight.outputs.clear()
    flight.key(GoTo(0.0, 0.0, 1.0, vehicle="cf1"))
    assert flight.alerts() == [one]  # the per-vehicle form says the same


def test_a_swarm_wide_goto_flies_every_hovering_vehicle() -> None:
    flight = ready_flight()
    flight.key(Takeoff())
    flight.run(2.2)
    assert set(flight.states().values()) == {"HOVER"}
    flight.key(GoTo(0.0, 0.0, 1.0))
    flight.run(0.01)
    assert set(flight.states().values()) == {"GOTO"}
    assert flight.alerts() == []


def test_a_selection_takes_off_one_vehicle() -> None:
    flight = ready_flight()
    flight.key(Select(2))
    flight.key(Takeoff())
    flight.run(0.01)
    assert list(flight.states().values()) == ["GROUNDED", "TAKEOFF", "GROUNDED", "GROUNDED"]
    commands = [e.text for e in flight.events(EventKind.COMMAND)]
    assert commands == ["Select", "Takeoff"]


def test_q_lands_then_finishes_once_everything_is_on_the_floor() -> None:
    flight = ready_flight()
    flight.key(Takeoff())
    flight.run(2.2)
    out = flight.key(Quit())
    assert not any(isinstance(o, Finish) for o in out)
    landing = "quit: landing everything; quit again (q, or the signal again) to stop now"
    assert (None, landing) in flight.alerts()
    assert set(flight.states().values()) == {"HOVER"}  # the states change at the next tick
    for _ in range(2000):
        flight.run(0.01)
        if any(isinstance(o, Finish) for o in flight.outputs):
            break
    assert set(flight.states().values()) == {"GROUNDED"}
    assert sum(isinstance(o, Finish) for o in flight.outputs) == 1


def test_a_second_q_finishes_at_once() -> None:
    flight = ready_flight()
    flight.key(Takeoff())
    flight.run(2.2)
    flight.key(Quit())
    flight.run(0.1)
    assert set(flight.states().values()) == {"LANDING"}
    assert any(isinstance(o, Finish) for o in flight.key(Quit()))


def test_follow_needs_the_leader_and_the_toggle_follows_what_flies() -> None:
    flight = ready_flight()
    flight.key(ToggleFollow())
    assert flight.alerts()[-1] == (None, "follow needs the leader body in view")
    flight.positions["hand"] = (0.0, 0.0, 1.0)
    flight.key(Takeoff())
    flight.run(2.2)
    flight.key(ToggleFollow())
    flight.run(0.01)
    assert flight.alerts()[-1] == (None, "follow on")
    assert set(flight.states().values()) == {"FOLLOW"}
    assert flight.core.operator.follow
    flight.key(ToggleFollow())
    flight.run(0.01)
    assert set(flight.states().values()) == {"HOVER"}


def test_a_follow_script_step_toggles_only_when_the_mode_differs() -> None:
    flight = ready_flight()
    flight.give(ScriptStep(ToggleFollow(), follow=False))
    # follow is off: toggle on (no leader in view: refused), then the step's own toggle
    assert [e.text for e in flight.events(EventKind.COMMAND)] == ["ToggleFollow", "ToggleFollow"]
    flight.outputs.clear()
    flight.core.operator.follow = True
    flight.give(ScriptStep(ToggleFollow(), follow=True))
    assert flight.outputs == []


def test_a_gesture_is_a_swarm_wide_key_that_sees_the_readiness_rule() -> None:
    flight = Flight()
    flight.connect(0, 1, 2)
    flight.run(0.05)
    hand = HandPose((0.0, 0.0, 2.0), (0.0, 0.0, 0.0, 1.0))  # above takeoff_above_m
    for _ in range(10):
        flight.give(GestureReading(hand))
    assert [e.text for e in flight.events(EventKind.COMMAND)] == ["gesture TAKEOFF"]
    assert flight.alerts() == [("cf4", "not ready to fly: radio")]
    flight.run(0.01)
    assert flight.states()["cf1"] == "TAKEOFF"


def test_a_take_off_gesture_during_a_quits_landing_is_refused_and_the_landing_goes_on() -> None:
    flight = ready_flight()
    flight.key(Takeoff())
    flight.run(2.2)
    flight.key(Quit())
    flight.run(0.1)
    assert set(flight.states().values()) == {"LANDING"}
    flight.outputs.clear()
    hand = HandPose((0.0, 0.0, 2.0), (0.0, 0.0, 0.0, 1.0))  # the take-off gesture
    for _ in range(10):
        flight.give(GestureReading(hand))
    assert [e.text for e in flight.events(EventKind.COMMAND)] == ["gesture TAKEOFF"]
    assert flight.alerts() == [(None, "quitting: gesture TAKEOFF refused")]
    flight.run(0.01)
    assert set(flight.states().values()) == {"LANDING"}
    assert set(flight.core.flight_states().values()) == {"LANDING"}


def test_keys_during_a_quits_landing_may_land_and_stop_but_not_fly() -> None:
    flight = ready_flight()
    flight.key(Takeoff())
    flight.run(2.2)
    flight.key(Quit())
    flight.run(0.1)
    flight.outputs.clear()
    flight.key(Takeoff())
    flight.key(GoTo(0.0, 0.0, 1.5))
    flight.give(ScriptStep(ToggleFollow(), follow=True))
    assert flight.alerts() == [
        (None, "quitting: Takeoff refused"),
        (None, "quitting: GoTo refused"),
        (None, "quitting: ToggleFollow refused"),
    ]
    flight.run(0.01)
    assert set(flight.core.flight_states().values()) == {"LANDING"}
    flight.key(Select(2))
    flight.key(Quit())  # the second quit: stop now
    assert any(isinstance(o, Finish) for o in flight.outputs)


def test_the_safety_stop_sees_who_left_the_ground_and_the_states_after_the_last_command() -> None:
    flight = ready_flight()
    assert flight.core.at_stop() == ((FlightState.GROUNDED, False),) * 4
    flight.key(Takeoff("cf2"))
    # The machine moved at once; the last tick has not seen it yet.
    assert flight.core.flight_states()["cf2"] == "TAKEOFF"
    assert flight.states()["cf2"] == "GROUNDED"
    flight.run(2.2)
    flight.key(Land("cf2"))
    for _ in range(1000):
        flight.run(0.01)
        if flight.core.flight_states()["cf2"] == "GROUNDED":
            break
    at_stop = flight.core.at_stop()
    assert at_stop[1] == (FlightState.GROUNDED, True)
    assert [flew for _state, flew in at_stop] == [False, True, False, False]


def test_a_locked_supervisor_is_not_ready_to_fly_and_says_power_cycle_it() -> None:
    flight = Flight()
    flight.connect()
    locked = int(SupervisorFlag.CAN_BE_ARMED | SupervisorFlag.IS_LOCKED)
    can_not_fly = int(SupervisorFlag.CAN_BE_ARMED)
    flight.give(TelemetryReading(0, (3.9, 0.0, 0.0, 0.0), locked))
    flight.give(TelemetryReading(1, (3.9, 0.0, 0.0, 0.0), can_not_fly))
    flight.give(TelemetryReading(2, (3.9, 0.0, 0.0, 0.0), int(SupervisorFlag.CAN_FLY)))
    flight.run(0.1)
    flight.key(Takeoff())
    alerts = flight.alerts()
    locked_text = "not ready to fly: its supervisor is locked (emergency stop): power-cycle it"
    assert ("cf1", locked_text) in alerts
    assert any(v == "cf2" and "does not let the motors run" in t for v, t in alerts)
    assert not any(v in ("cf3", "cf4") for v, _t in alerts)
    flight.run(0.01)
    assert flight.core.flight_states() == {
        "cf1": "GROUNDED",
        "cf2": "GROUNDED",
        "cf3": "TAKEOFF",
        "cf4": "TAKEOFF",
    }


def test_each_tick_sends_one_setpoint_per_vehicle() -> None:
    flight = ready_flight()
    sends = [o for o in flight.outputs if isinstance(o, SendSetpoints)]
    assert len(sends) == flight.ticks
    assert {len(s.packets) for s in sends} == {4}


def test_a_link_state_change_is_logged_and_shown() -> None:
    flight = Flight()
    flight.give(LinkStatus(1, "connecting", "TOC 12/152"))
    assert flight.events(EventKind.LINK) == []  # still connecting: no change
    flight.give(LinkStatus(1, "lost", "link lost: no acks"))
    assert [(e.vehicle, e.text) for e in flight.events(EventKind.LINK)] == [("cf2", "lost")]
    snap = next(o for o in flight.give(SnapshotDue(())) if isinstance(o, PublishSnapshot))
    assert (snap.snapshot.vehicles[1].link, snap.snapshot.vehicles[1].progress) == (
        "lost",
        "link lost: no acks",
    )


def test_the_fallback_deadline_follows_the_last_tick() -> None:
    flight = Flight()
    assert flight.core.next_deadline() == 1.5 * PERIOD
    flight.run(0.03)
    deadline = flight.core.next_deadline()
    assert deadline is not None
    assert math.isclose(deadline, 0.03 + 1.5 * PERIOD)


def test_land_on_a_grounded_vehicle_is_refused_by_name() -> None:
    flight = ready_flight()
    flight.key(Land("cf3"))
    assert flight.alerts() == [("cf3", "LandRequested is not allowed in GROUNDED")]


def test_without_a_gesture_body_no_gesture_is_read() -> None:
    config = load(FOUR)
    flight = Flight(replace(config, flight=replace(config.flight, gesture=None)))
    flight.connect()
    for _ in range(10):
        flight.give(GestureReading(HandPose((0.0, 0.0, 2.0), (0.0, 0.0, 0.0, 1.0))))
    assert flight.events(EventKind.COMMAND) == []
