"""Rich tables for ``swarmctl report`` and for the verdicts of a scripted flight.

Pure views from analysis results to renderables (design.md lesson 13); rich is imported only
under ``ui/``. The step columns are the seed's Fig. 6.3 figures (seed.md): rise time, settling
time, overshoot, steady-state error — for each step, the worst axis.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rich.console import Console
from rich.table import Table
from rich.text import Text

if TYPE_CHECKING:
    from collections.abc import Sequence
    from typing import TextIO

    from swarmctl.report.analysis import StepReport, VehicleReport
    from swarmctl.report.tracking import FormationTracking
    from swarmctl.scripts.expectations import ExpectationResult

__all__ = [
    "expectation_table",
    "print_expectations",
    "print_report",
    "print_tracking",
    "report_table",
    "tracking_table",
]


def _fmt(value: float | None, scale: float = 1.0, digits: int = 3) -> str:
    return "—" if value is None else f"{value * scale:.{digits}f}"


def _step_cells(step: StepReport | None) -> list[str]:
    if step is None:
        return ["—"] * 6
    axes = "".join(axis.axis for axis in step.axes)
    return [
        f"{step.step.start_s:.2f} s {axes} {step.step.size_m:.2f} m",
        _fmt(step.worst("rise_time_s"), digits=2),
        _fmt(step.worst("settling_time_s"), digits=2),
        _fmt(step.worst("overshoot_m"), 100.0, 1),
        _fmt(step.worst("steady_state_error_m"), 1000.0, 1),
        ", ".join(f"{a.axis} {a.overshoot_pct:.0f}%" for a in step.axes),
    ]


def report_table(reports: Sequence[VehicleReport], band_m: float) -> Table:
    """One row per vehicle and setpoint step: step metrics, tracking, loop and link health."""
    table = Table(title=f"flight report (settling band {band_m * 100:g} cm)")
    for header in (
        "vehicle",
        "step",
        "rise s",
        "settle s",
        "overshoot cm",
        "ss err mm",
        "overshoot %",
        "rms err cm",
        "tick ms mean/p99",
        "ack rate",
        "mocap age ms mean/p99",
    ):
        table.add_column(header, justify="left" if header in ("vehicle", "step") else "right")
    for report in reports:
        tick = report.tick_period_ms
        age = report.mocap_age_ms
        common = [
            _fmt(report.rms_tracking_error_m, 100.0, 2),
            f"{_fmt(tick.mean, digits=2)}/{_fmt(tick.p99, digits=2)}",
            _fmt(report.ack_rate, digits=3),
            f"{_fmt(age.mean, digits=1)}/{_fmt(age.p99, digits=1)}",
        ]
        steps: Sequence[StepReport | None] = report.steps or [None]
        for number, step in enumerate(steps):
            name = report.vehicle if number == 0 else ""
            table.add_row(name, *_step_cells(step), *(common if number == 0 else [""] * 4))
    return table


def tracking_table(tracking: FormationTracking) -> Table:
    """Position-to-setpoint distance during trajectory flight: each vehicle, then all pooled."""
    window = "trajectory events" if tracking.source == "events" else "TRAJECTORY rows"
    table = Table(title=f"trajectory tracking ({window})")
    for header in ("vehicle", "samples", "rms cm", "p95 cm", "max cm"):
        table.add_column(header, justify="left" if header == "vehicle" else "right")
    for figures in (*tracking.vehicles, tracking.formation):
        table.add_row(
            figures.name,
            str(figures.samples),
            _fmt(figures.rms_m, 100.0, 2),
            _fmt(figures.p95_m, 100.0, 2),
            _fmt(figures.max_m, 100.0, 2),
        )
    return table


def expectation_table(results: Sequence[ExpectationResult]) -> Table:
    """Pass/fail and the measured value of every expectation of a scripted flight."""
    passed = sum(result.passed for result in results)
    table = Table(title=f"expectations: {passed}/{len(results)} passed")
    table.add_column("#", justify="right")
    table.add_column("result")
    table.add_column("expectation")
    table.add_column("measured")
    for number, result in enumerate(results, start=1):
        verdict = Text("PASS", style="green") if result.passed else Text("FAIL", style="bold red")
        table.add_row(str(number), verdict, result.description, result.measured)
    return table


def print_report(
    reports: Sequence[VehicleReport], band_m: float, stream: TextIO, width: int | None = None
) -> None:
    """Render the report table to ``stream`` (colour only on a terminal; 160 columns in files)."""
    if width is None and not stream.isatty():
        width = 160
    Console(file=stream, width=width, highlight=False).print(report_table(reports, band_m))


def print_tracking(tracking: FormationTracking, stream: TextIO, width: int | None = None) -> None:
    """Render the trajectory tracking table to ``stream`` (160 columns when not a terminal)."""
    if width is None and not stream.isatty():
        width = 160
    Console(file=stream, width=width, highlight=False).print(tracking_table(tracking))


def print_expectations(
    results: Sequence[ExpectationResult], stream: TextIO, width: int | None = None
) -> None:
    """Render the expectation table to ``stream`` (120 columns when not a terminal)."""
    if width is None and not stream.isatty():
        width = 120
    Console(file=stream, width=width, highlight=False).print(expectation_table(results))
