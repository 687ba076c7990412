"""The ``swarmctl config check`` summary as rich renderables: a pure view of a validated config.

``config_summary`` maps a ``StationConfig`` and its per-dongle radio budget to renderables and
does no IO (design.md lesson 13), so tests render it into a ``StringIO`` console. The budget
records come from ``swarmctl.radio.budget``, but ``ui`` never imports ``radio``: anything with
the attributes of ``BudgetRow`` will do.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from rich import box
from rich.console import Console, Group
from rich.table import Table
from rich.text import Text

if TYPE_CHECKING:
    from collections.abc import Sequence
    from typing import TextIO

    from swarmctl.config.schema import MocapConfig, RadioConfig, StationConfig

__all__ = ["BudgetRow", "OnboardRow", "config_summary", "print_config_summary"]


class OnboardRow(Protocol):
    """What the view needs from a dongle's onboard-mode split (``radio.budget.OnboardLoad``)."""

    @property
    def payload(self) -> str: ...
    @property
    def packets_per_frame(self) -> int: ...
    @property
    def broadcast_packets_per_s(self) -> float: ...
    @property
    def broadcast_share(self) -> float: ...
    @property
    def unicast_share(self) -> float: ...
    @property
    def polls_per_s(self) -> float: ...
    @property
    def telemetry_hz(self) -> float: ...


class BudgetRow(Protocol):
    """What the view needs from one dongle's radio budget (``radio.budget.DongleBudget``)."""

    @property
    def radio_index(self) -> int: ...
    @property
    def model(self) -> str: ...
    @property
    def vehicles(self) -> tuple[str, ...]: ...
    @property
    def packets_per_s(self) -> float: ...
    @property
    def capacity_packets_per_s(self) -> float: ...
    @property
    def utilisation(self) -> float: ...
    @property
    def vehicles_that_fit(self) -> int: ...
    @property
    def warning(self) -> str | None: ...
    @property
    def onboard(self) -> OnboardRow | None: ...


def _table(title: str) -> Table:
    # One space between columns and none at the edges: the vehicle table has eight columns and
    # must still fit the 80 columns a pipe or a CI log gets.
    return Table(
        title=title,
        title_justify="left",
        title_style="bold",
        box=box.SIMPLE_HEAD,
        padding=(0, 0),
        pad_edge=False,
        show_edge=False,
    )


def _radio_name(radio: RadioConfig) -> str:
    return f"{radio.index} (serial {radio.serial})" if radio.serial else str(radio.index)


def _radios(config: StationConfig, budgets: Sequence[BudgetRow]) -> Table:
    models = {budget.radio_index: budget.model for budget in budgets}
    table = _table("Radios")
    for header in ("radio", "model", "power", "ARC", "ARD", "vehicles"):
        table.add_column(header)
    for radio in config.radios:
        table.add_row(
            _radio_name(radio),
            models.get(radio.index, "?"),
            str(radio.power),
            str(radio.arc),
            "auto" if radio.ard_us is None else f"{radio.ard_us} µs",
            ", ".join(v.name for v in config.vehicles_on(radio.index)) or "-",
        )
    return table


def _vehicles(config: StationConfig) -> Table:
    table = _table("Vehicles")
    for header in ("vehicle", "uri", "ch", "rate", "address", "body", "start m", "profile"):
        table.add_column(header, no_wrap=header in ("uri", "start m"), overflow="fold")
    for vehicle in config.vehicles:
        uri = vehicle.uri
        start = " ".join(f"{c:g}" for c in vehicle.start)
        table.add_row(
            vehicle.name,
            str(uri),
            str(uri.channel),
            uri.datarate.label,
            f"{uri.address:010X}",
            vehicle.body,
            start,
            vehicle.gains.name,
        )
    return table


def _mocap(mocap: MocapConfig) -> Text:
    mode = "TCP only" if mocap.tcp_only else "UDP lob + TCP"
    text = Text("Mocap ", style="bold")
    text.append(
        f"{mocap.kind.upper()} {mocap.host}:{mocap.port}, {mode}, {mocap.rate_hz:g} Hz, "
        f"{mocap.up_axis} up [{' '.join(mocap.axes)}], {mocap.body_mode}"
    )
    if mocap.tracker:
        text.append(f" of {mocap.tracker}")
    text.append(f", stale {mocap.stale_after_s:g} s")
    return text


def _gesture(config: StationConfig) -> Text | None:
    gesture = config.flight.gesture
    if gesture is None:
        return None
    text = Text("Gesture ", style="bold")
    text.append(
        f"leader {gesture.body}: take off above {gesture.takeoff_above_m:g} m, "
        f"land below {gesture.land_below_m:g} m"
    )
    return text


def _budget_table(title: str, headers: Sequence[str]) -> Table:
    """A budget table: radio, model and vehicles, then ``headers``, then load and fit."""
    table = _table(title)
    for header in ("radio", "model", "vehicles", *headers, "load", "fit"):
        table.add_column(header, justify="left" if header in ("radio", "model") else "right")
    return table


def _add_budget_row(table: Table, budget: BudgetRow, *cells: str) -> None:
    """One dongle's row of a ``_budget_table``: ``cells`` go under its own ``headers``."""
    load = Text(f"{budget.utilisation:.0%}")
    if budget.warning:
        load.stylize("bold yellow")
    table.add_row(
        str(budget.radio_index),
        budget.model,
        str(len(budget.vehicles)),
        *cells,
        load,
        str(budget.vehicles_that_fit),
    )


def _budget(budgets: Sequence[BudgetRow]) -> Table:
    table = _budget_table("Radio budget (estimate)", ("packets/s", "capacity/s"))
    for budget in budgets:
        _add_budget_row(
            table, budget, f"{budget.packets_per_s:.0f}", f"{budget.capacity_packets_per_s:.0f}"
        )
    return table


def _onboard_budget(budgets: Sequence[BudgetRow], rate_hz: float) -> Table:
    """Onboard mode: the broadcasts per frame and second, and what is left for unicast."""
    payload = next((b.onboard.payload for b in budgets if b.onboard is not None), "positions")
    table = _budget_table(
        f"Radio budget (estimate, onboard: {rate_hz:g} Hz broadcasts of {payload})",
        ("pkts/frame", "pkts/s", "broadcast", "left", "polls/s", "each"),
    )
    for budget in budgets:
        split = budget.onboard
        if split is None:
            continue
        _add_budget_row(
            table,
            budget,
            str(split.packets_per_frame),
            f"{split.broadcast_packets_per_s:.0f}",
            f"{split.broadcast_share:.0%}",
            f"{max(split.unicast_share, 0.0):.0%}",
            f"{split.polls_per_s:.0f}",
            f"{split.telemetry_hz:.1f} Hz",
        )
    return table


def config_summary(config: StationConfig, budgets: Sequence[BudgetRow]) -> Group:
    """The whole summary: a verdict line, radios, vehicles, mocap, budget and any warnings."""
    warnings = [budget.warning for budget in budgets if budget.warning]
    verdict = Text(f"{config.source}: ", style="bold")
    verdict.append("valid", style="bold green")
    verdict.append(
        f" — {len(config.vehicles)} vehicle(s) on {len(config.radios)} radio(s)"
        + (f", {len(warnings)} warning(s)" if warnings else "")
    )
    parts: list[Text | Table] = [verdict, _radios(config, budgets), _vehicles(config)]
    gesture = _gesture(config)
    budget = _onboard_budget(budgets, config.mocap.rate_hz) if config.onboard else _budget(budgets)
    parts += [_mocap(config.mocap), *([gesture] if gesture else []), budget]
    parts += [Text(f"warning: {warning}", style="yellow") for warning in warnings]
    return Group(*parts)


def print_config_summary(
    config: StationConfig, budgets: Sequence[BudgetRow], stream: TextIO, width: int | None = None
) -> None:
    """Render the summary to ``stream`` (colour only when it is a terminal)."""
    console = Console(file=stream, width=width, highlight=False, soft_wrap=False)
    console.print(config_summary(config, budgets))
