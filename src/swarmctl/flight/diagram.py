"""Render ``docs/flight-states.md`` from ``TRANSITIONS``: a mermaid diagram and guard tables.

The diagram and the guard-per-state table are generated, so they cannot drift from the code;
the explanations of *why* each guard does what it does are written here, next to the
generator, and a test fails when the committed document differs from ``render()``.
"""

from __future__ import annotations

from swarmctl.flight.guards import BATTERY_HOLD_S, GEOFENCE_HOLD_S, TRACKING_HOLD_S
from swarmctl.flight.machine import (
    ARRIVE_TOLERANCE_M,
    FAILSAFE_THRUST_FACTOR,
    FLOOR_TIMEOUT_S,
    TRANSITIONS,
)
from swarmctl.flight.plans import GEOFENCE_MARGIN_M
from swarmctl.flight.states import (
    FlightEvent,
    FlightState,
    GeofenceBreach,
    LinkDropped,
    LowBattery,
    MocapFresh,
    MocapLost,
    MocapResumed,
    MocapStale,
    TrackingErrorTooLarge,
)

__all__ = ["GUARD_EVENTS", "render"]

#: Guard events in the order the guards report them (most urgent first).
GUARD_EVENTS: tuple[type[FlightEvent], ...] = (
    LinkDropped,
    GeofenceBreach,
    TrackingErrorTooLarge,
    MocapFresh,
    MocapResumed,
    MocapStale,
    MocapLost,
    LowBattery,
)

_STATE_SETPOINTS = {
    FlightState.GROUNDED: "zero setpoint (motors off; also clears the firmware's thrust lock)",
    FlightState.TAKEOFF: "position: start spot, height on a minimum-jerk ramp",
    FlightState.HOVER: "position: the hover target",
    FlightState.GOTO: "position: a straight line at ≤ `goto_max_speed_mps`",
    FlightState.FOLLOW: "position: leader + offset, moving at ≤ `goto_max_speed_mps`",
    FlightState.TRAJECTORY: "position: the trajectory's point (onboard: the vehicle's planner)",
    FlightState.LANDING: "position: descending at `landing_speed_mps`",
    FlightState.FAILSAFE: (
        f"level attitude, yaw rate 0, thrust {FAILSAFE_THRUST_FACTOR:g} × `hover_thrust`"
    ),
    FlightState.EMERGENCY: "zero setpoint, locked until Reset",
}

_GUARD_WHY = {
    LinkDropped: (
        "`link_lost_after` unacknowledged packets in a row. Whatever we send no longer arrives: "
        "the firmware levels out after 500 ms and locks itself after 2 s (sim.md §3). In the air "
        "the vehicle goes to EMERGENCY (stop sent, in case a packet still gets through) so the "
        "operator sees it locked, as the vehicle itself will be. On the floor it changes nothing, "
        "but TAKEOFF is refused while the link is lost."
    ),
    GeofenceBreach: (
        f"the pose stays outside `geofence` for {GEOFENCE_HOLD_S:g} s. A vehicle outside the box "
        "is out of control or was sent there; both call for motors off (EMERGENCY), the usual "
        "lab rule with nets or padding. Setpoints are kept "
        f"{GEOFENCE_MARGIN_M:g} m inside the box so an ordinary overshoot never trips it. On the "
        "floor it is ignored, but TAKEOFF outside the box is refused."
    ),
    TrackingErrorTooLarge: (
        f"the vehicle stays more than `max_tracking_error_m` from its setpoint for "
        f"{TRACKING_HOLD_S:g} s. That is a mis-assigned rigid body (the loop is flying the "
        "wrong vehicle), a dead motor, a collision or a vehicle that never spun up. Landing "
        "would use the same wrong pose, so it goes to EMERGENCY. Not judged without a fresh "
        "pose."
    ),
    MocapStale: (
        "no pose for `mocap_hold_after_s`. In the air the position loop has nothing to close "
        "on, so the vehicle goes to FAILSAFE: level attitude and a little under hover thrust, "
        "a gentle blind descent. On the floor and in EMERGENCY it changes nothing, but TAKEOFF "
        "is refused until poses are fresh."
    ),
    MocapFresh: (
        "poses are fresh again. Only FAILSAFE cares, and only for a vehicle that went blind "
        "while landing: it finishes the landing from where it is (LANDING)."
    ),
    MocapResumed: (
        "poses are fresh again for a vehicle that went blind while flying (the machine raises "
        "it instead of MocapFresh). A gap shorter than `mocap_land_after_s` — an occlusion, a "
        "stalled mocap PC — must not end the flight, so the vehicle flies back, at "
        "`goto_max_speed_mps`, to the point it was holding or heading for (GOTO, then HOVER "
        "on arrival; a follow ends there). The operator is told; a longer gap is MocapLost."
    ),
    MocapLost: (
        "no pose for `mocap_land_after_s` while in FAILSAFE. Descending blind any longer "
        "risks drifting into people or walls, so the motors stop (EMERGENCY); the vehicle "
        "falls from at most ≈15 cm lower than where it lost tracking."
    ),
    LowBattery: (
        f"the battery stays under `low_battery_v` for {BATTERY_HOLD_S:g} s (the firmware's "
        "debounce, so the sag of a climb is ignored). In flight the vehicle lands (LANDING); "
        "while landing, in FAILSAFE or on the floor it changes nothing, except that from then "
        "on TAKEOFF is refused until a new session (a new battery means a power cycle)."
    ),
}


def _event_name(event: type[FlightEvent]) -> str:
    return event.__name__


def _diagram() -> list[str]:
    lines = ["```mermaid", "stateDiagram-v2", "    [*] --> GROUNDED"]
    edges: dict[tuple[FlightState, FlightState], list[str]] = {}
    for (source, event), target in TRANSITIONS.items():
        edges.setdefault((source, target), []).append(_event_name(event))
    order = list(FlightState)
    for (source, target), names in sorted(
        edges.items(), key=lambda item: (order.index(item[0][0]), order.index(item[0][1]))
    ):
        lines.append(f"    {source.name} --> {target.name}: {', '.join(names)}")
    lines.append("```")
    return lines


def _guard_table() -> list[str]:
    header = "| state | setpoint | " + " | ".join(_event_name(g) for g in GUARD_EVENTS) + " |"
    rule = "|---|---|" + "---|" * len(GUARD_EVENTS)
    lines = [header, rule]
    for state in FlightState:
        cells = []
        for guard in GUARD_EVENTS:
            target = TRANSITIONS.get((state, guard))
            cells.append("—" if target is None else f"→ {target.name}")
        lines.append(f"| {state.name} | {_STATE_SETPOINTS[state]} | " + " | ".join(cells) + " |")
    return lines


def _operator_table() -> list[str]:
    guard_set = set(GUARD_EVENTS)
    events: list[type[FlightEvent]] = []
    for _, event in TRANSITIONS:
        if event not in guard_set and event not in events:
            events.append(event)
    lines = [
        "| event | legal in → new state |",
        "|---|---|",
    ]
    for event in events:
        moves = [
            f"{source.name} → {target.name}"
            for (source, kind), target in TRANSITIONS.items()
            if kind is event
        ]
        lines.append(f"| {_event_name(event)} | {'; '.join(moves)} |")
    return lines


def render() -> str:
    """The full text of ``docs/flight-states.md``."""
    parts = [
        "# Flight states",
        "",
        "<!-- Generated by tools/gen_state_diagram.py from swarmctl.flight.machine.TRANSITIONS;"
        " do not edit by hand. -->",
        "",
        "Every vehicle has one `FlightMachine`. The table `TRANSITIONS` in",
        "`src/swarmctl/flight/machine.py` is the only description of which event moves which",
        "state where; any other (state, event) pair raises `IllegalTransition` and changes",
        "nothing. Operator events come from keys, scripts and gestures; progress events and",
        "guard reports are raised by `FlightMachine.update(now, pose, …)` every tick.",
        "",
        *_diagram(),
        "",
        "## Events and where they are legal",
        "",
        *_operator_table(),
        "",
        "Take-off also needs a fresh mocap pose, a live link, a battery that has not been",
        "reported low, and a start spot inside the geofence; otherwise it is refused with a",
        "message. Progress: TakeoffDone when the ramp ends; Landed when the measured height is",
        f"under `cutoff_height_m` (or {FLOOR_TIMEOUT_S:g} s after the descent reached the floor);",
        f"Arrived when a goto's setpoint is at its target and the vehicle within "
        f"{ARRIVE_TOLERANCE_M:g} m.",
        "",
        "## Guards per state",
        "",
        "Guards are level-triggered reports; each state reacts only to those it has an entry",
        "for (→ new state), and ignores the rest (—).",
        "",
        *_guard_table(),
        "",
        "## What each guard does, and why",
        "",
    ]
    parts.extend(f"- **{_event_name(guard)}**: {_GUARD_WHY[guard]}" for guard in GUARD_EVENTS)
    parts += [
        "",
        "## What the operator can expect",
        "",
        "- **Emergency stop is legal everywhere** and repeating it is harmless; only Reset",
        "  leaves EMERGENCY, and it leads to GROUNDED, never straight back into the air.",
        "- **Land on a vehicle that is not flying is refused**, not ignored: the station's",
        '  "land all" uses `SwarmPilot.broadcast`, which skips the vehicles that cannot land.',
        "- **Take-off while landing** aborts the landing and climbs back from the current",
        "  setpoint; take-off from FAILSAFE is refused (there is no pose to climb on).",
        "- **GoTo and nudges** are clamped into the geofence (with an alert for a GoTo), so a",
        "  typo cannot send a vehicle through a wall; a GoTo is only accepted while hovering,",
        "  on a goto, or following — not during take-off or landing.",
        "- **Follow** keeps the offset each vehicle had from the leader when it started; the",
        "  formation moves no faster than `goto_max_speed_mps`, so a glitch of the leader body",
        "  cannot fling it, and it holds still while the leader is not tracked.",
        "- **After FAILSAFE** the vehicle lands rather than resuming: a lab user who lost",
        "  tracking wants the vehicle down, and can take off again once it is grounded.",
        "",
        "## Gestures",
        "",
        "With `flight.gesture` set, a tracked hand commands every vehicle at once",
        "(`swarmctl.flight.gestures`). The operator stands on the **−x side of the flight area,",
        "facing +x**. Hand above `takeoff_above_m`: take off; below `land_below_m`: land; back",
        "of the hand tilted at least `tilt_threshold_deg` toward the operator (toward −x, a",
        "pitch about world y): follow-the-leader; tilted left or right (toward ±y): emergency",
        "stop. Priority when several hold: emergency stop, land, follow, take-off. A gesture",
        "must hold for 5 consecutive poses and fires once until the hand shows something else.",
        "",
    ]
    return "\n".join(parts)
