"""The swarm at a glance: one line per dongle, and the vehicles that need the operator now.

With 49 vehicles the table no longer fits a terminal, so the live view pages it
(``ui.pager``); these lines are what stays on screen whatever page is shown. Each dongle's line
counts its vehicles per state, its link health (mean and worst ack rate), whether the station
has found it saturated, and how many of its vehicles need attention; the attention line names
them, worst first (``attention``).

Which dongle serves which vehicle is configuration, not snapshot: ``SwarmLayout.from_config``
reads it once (with each dongle's budgeted load from ``radio.budget``). Saturation is what the
station says in its alerts (``radio.saturation``: ``radio 0 saturated: …``), so the line and
the alerts panel never disagree. Pure: snapshot and layout in, values and ``Text`` out.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import TYPE_CHECKING

from rich.text import Text

from swarmctl.alerts import REPEAT_WINDOW_S
from swarmctl.ui.views import ViewThresholds, state_word

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.config.schema import StationConfig
    from swarmctl.model import SwarmSnapshot, VehicleSnapshot

__all__ = [
    "DongleGroup",
    "DongleSummary",
    "SwarmLayout",
    "attention",
    "attention_text",
    "dongle_summaries",
    "summary_lines",
]

#: A dongle counts as saturated while its last saturation alert is this recent: a lasting
#: condition is shown again at least once per repeat window (``swarmctl.alerts``), checked
#: once a second (``radio.saturation.CHECK_EVERY_S``), so two checks of slack.
SATURATED_FOR_S = REPEAT_WINDOW_S + 2.0

#: Label of the group that holds vehicles no configured dongle serves (or all, with no layout).
UNGROUPED = "swarm"

#: Why a vehicle needs attention, worst first: the attention line sorts by this order.
REASONS = ("EMERGENCY", "LOST", "STALE", "NO MOCAP", "LOW BAT", "WEAK LINK")


@dataclass(frozen=True, slots=True)
class DongleGroup:
    """One dongle: its label (as the station's alerts spell it), vehicles and budgeted load."""

    label: str
    vehicles: tuple[str, ...]
    budget: float | None = None
    """Share of the dongle's time its vehicles need by ``radio.budget`` (None: not known)."""


@dataclass(frozen=True, slots=True)
class SwarmLayout:
    """Which dongle serves which vehicle (configuration order), for the per-dongle lines."""

    dongles: tuple[DongleGroup, ...] = ()

    @classmethod
    def from_config(cls, config: StationConfig) -> SwarmLayout:
        """The dongles of a station configuration, with their budgeted load."""
        from swarmctl.radio.budget import estimate_budget

        budgets = {budget.radio_index: budget.utilisation for budget in estimate_budget(config)}
        return cls(
            tuple(
                DongleGroup(
                    f"radio {radio.index}",
                    tuple(vehicle.name for vehicle in config.vehicles_on(radio.index)),
                    budgets.get(radio.index),
                )
                for radio in config.radios
            )
        )


def attention(vehicle: VehicleSnapshot, thresholds: ViewThresholds) -> str | None:
    """Why ``vehicle`` needs the operator now (one of ``REASONS``), or None.

    A vehicle still connecting is not a problem yet: only a ready or lost link is judged.
    """
    if vehicle.state == "EMERGENCY":
        return "EMERGENCY"
    if vehicle.link == "lost":
        return "LOST"
    if vehicle.link != "ready":
        return None
    if vehicle.mocap_age_ms is None:
        return "NO MOCAP"
    if vehicle.mocap_age_ms > thresholds.stale_mocap_ms:
        return "STALE"
    if vehicle.vbat_v is not None and vehicle.vbat_v < thresholds.low_battery_v:
        return "LOW BAT"
    if vehicle.ack_rate is not None and vehicle.ack_rate < thresholds.poor_ack_rate:
        return "WEAK LINK"
    return None


@dataclass(frozen=True, slots=True)
class DongleSummary:
    """What one dongle's line says."""

    label: str
    vehicles: int
    states: tuple[tuple[str, int], ...]
    """(state word, vehicles in it), most vehicles first; ``LOST`` and ``connecting`` are
    link states, the others as the table's state column says them."""
    ack_mean: float | None
    ack_min: float | None
    attention: int
    saturated: bool
    budget: float | None


def _word(vehicle: VehicleSnapshot) -> str:
    if vehicle.link == "lost":
        return "LOST"
    if vehicle.link == "connecting":
        return "connecting"
    return state_word(vehicle)


def _saturated_labels(snapshot: SwarmSnapshot) -> set[str]:
    since = snapshot.t_s - SATURATED_FOR_S
    return {
        alert.text.split(" saturated", 1)[0]
        for alert in snapshot.alerts
        if alert.t_s >= since and " saturated" in alert.text
    }


def _summary(
    group: DongleGroup,
    vehicles: Sequence[VehicleSnapshot],
    saturated: set[str],
    thresholds: ViewThresholds,
) -> DongleSummary:
    words = Counter(_word(vehicle) for vehicle in vehicles)
    acks = [v.ack_rate for v in vehicles if v.ack_rate is not None and v.link != "connecting"]
    return DongleSummary(
        label=group.label,
        vehicles=len(vehicles),
        states=tuple(words.most_common()),
        ack_mean=sum(acks) / len(acks) if acks else None,
        ack_min=min(acks) if acks else None,
        attention=sum(attention(vehicle, thresholds) is not None for vehicle in vehicles),
        saturated=group.label in saturated,
        budget=group.budget,
    )


def dongle_summaries(
    snapshot: SwarmSnapshot, layout: SwarmLayout, thresholds: ViewThresholds | None = None
) -> tuple[DongleSummary, ...]:
    """One summary per dongle of ``layout`` (in its order), then one for vehicles it lacks."""
    thresholds = thresholds or ViewThresholds()
    by_name = {vehicle.name: vehicle for vehicle in snapshot.vehicles}
    saturated = _saturated_labels(snapshot)
    summaries = []
    placed: set[str] = set()
    for group in layout.dongles:
        vehicles = [by_name[name] for name in group.vehicles if name in by_name]
        placed.update(group.vehicles)
        summaries.append(_summary(group, vehicles, saturated, thresholds))
    rest = [vehicle for vehicle in snapshot.vehicles if vehicle.name not in placed]
    if rest:
        summaries.append(_summary(DongleGroup(UNGROUPED, ()), rest, saturated, thresholds))
    return tuple(summaries)


def _percent(value: float | None) -> str:
    return "-" if value is None else f"{value * 100:.0f}%"


def summary_lines(
    summaries: Sequence[DongleSummary], thresholds: ViewThresholds | None = None
) -> Text:
    """One line per dongle; the lines never wrap (a narrow terminal cuts their ends).

    Attention and saturation come first, so a narrow terminal cuts the state counts, not them:
    ``radio 0   17 cf  ! 2  SATURATED  ack 97% min 72%  budget 64%  14 HOVER 2 ready 1 LOST``.
    """
    thresholds = thresholds or ViewThresholds()
    width = max((len(summary.label) for summary in summaries), default=0)
    text = Text(no_wrap=True, overflow="ellipsis")
    for position, summary in enumerate(summaries):
        if position:
            text.append("\n")
        text.append(f"{summary.label:<{width}} {summary.vehicles:>3} cf", style="bold")
        if summary.attention:
            text.append(f"  ! {summary.attention}", style="bold red")
        if summary.saturated:
            text.append("  SATURATED", style="bold red")
        weak = summary.ack_min is not None and summary.ack_min < thresholds.poor_ack_rate
        text.append(f"  ack {_percent(summary.ack_mean)} min ")
        text.append(_percent(summary.ack_min), style="yellow" if weak else "")
        if summary.budget is not None:
            text.append(
                f"  budget {summary.budget:.0%}", style="yellow" if summary.budget > 1 else ""
            )
        for word, count in summary.states:
            style = "bold red" if word in REASONS else ("green" if word == "ready" else "")
            text.append(f"  {count} ")
            text.append(word, style=style)
    return text


def attention_text(
    snapshot: SwarmSnapshot, thresholds: ViewThresholds | None = None, *, shown: int = 6
) -> Text:
    """``attention 3: cf4 LOST, cf17 STALE, cf30 EMERGENCY``, worst first, at most ``shown``
    names then ``+N more``; ``attention: none`` in dim when every vehicle is fine."""
    thresholds = thresholds or ViewThresholds()
    found = []
    for index, vehicle in enumerate(snapshot.vehicles):
        reason = attention(vehicle, thresholds)
        if reason is not None:
            found.append((REASONS.index(reason), index, vehicle.name, reason))
    text = Text(no_wrap=True, overflow="ellipsis")
    if not found:
        text.append("attention: none", style="dim")
        return text
    found.sort()
    text.append(f"attention {len(found)}:", style="bold red")
    for position, (_, _, name, reason) in enumerate(found[:shown]):
        text.append("," if position else "")
        text.append(f" {name} ")
        text.append(reason, style="bold red")
    if len(found) > shown:
        text.append(f", +{len(found) - shown} more")
    return text
