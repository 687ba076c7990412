"""PNG plots of a flight log: position against setpoint per axis, and the tick-period histogram.

The axis plots are the seed's Fig. 6.3 / Fig. 5.1 (seed.md, "Results to reproduce"): each
vehicle's measured x, y, z over time with its setpoint dashed. The histogram shows how regular
the 100 Hz loop was. matplotlib runs headless (the Agg backend, no display needed); this is the
only module that imports it (tests/test_architecture.py).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib as mpl

mpl.use("Agg")

import matplotlib.pyplot as plt

from swarmctl.errors import ConfigError
from swarmctl.report.metrics import AXES

if TYPE_CHECKING:
    from pathlib import Path

    from swarmctl.report.log import FlightLog

__all__ = ["plot_flight"]


def plot_flight(log: FlightLog, path: str | Path) -> None:
    """Write the axis plots and the tick-period histogram of ``log`` to a PNG at ``path``.

    Raises:
        ConfigError: when the file cannot be written.
    """
    figure, panels = plt.subplots(len(AXES) + 1, 1, figsize=(9, 11), constrained_layout=True)
    for vehicle in log.vehicles:
        ticks = log.ticks_of(vehicle)
        times = [tick.t_s for tick in ticks]
        for panel, axis in zip(panels, AXES, strict=False):
            measured = [_nan(getattr(tick, f"{axis}_m")) for tick in ticks]
            setpoint = [_nan(getattr(tick, f"sp_{axis}_m")) for tick in ticks]
            (line,) = panel.plot(times, measured, label=f"{vehicle} {axis}")
            panel.plot(times, setpoint, "--", color=line.get_color(), label=f"{vehicle} setpoint")
    for panel, axis in zip(panels, AXES, strict=False):
        panel.set_ylabel(f"{axis} (m)")
        panel.set_xlabel("station time (s)")
        panel.grid(visible=True, alpha=0.3)
        panel.legend(fontsize="small", ncols=2)
    periods = [
        tick.tick_period_ms
        for tick in log.ticks
        if tick.tick_period_ms is not None and tick.tick_period_ms == tick.tick_period_ms
    ]
    histogram = panels[-1]
    histogram.hist(periods, bins=50)
    histogram.set_xlabel("tick period (ms)")
    histogram.set_ylabel("ticks")
    histogram.set_yscale("log")
    figure.suptitle(log.path)
    try:
        figure.savefig(path, dpi=90)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot write the plot: {exc.strerror}") from exc
    finally:
        plt.close(figure)


def _nan(value: float | None) -> float:
    return float("nan") if value is None else value
