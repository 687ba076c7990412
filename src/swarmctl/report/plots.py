"""PNG plots of a flight log: position against setpoint per axis, and the tick-period histogram.

The axis plots are the seed's Fig. 6.3 / Fig. 5.1 (seed.md, "Results to reproduce"): each
vehicle's measured x, y, z over time with its setpoint dashed. Further logs (``compare``) are
drawn on the same axes, labelled by file name, so two gain profiles flying the same script can
be compared in one figure (docs/seed-gains.md). The histogram shows how regular
the 100 Hz loop was. matplotlib runs headless (the Agg backend, no display needed); this is the
only module that imports it (tests/test_architecture.py).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib as mpl

mpl.use("Agg")

import matplotlib.pyplot as plt

from swarmctl.errors import ConfigError
from swarmctl.report.metrics import AXES

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.report.log import FlightLog

__all__ = ["plot_flight"]


def plot_flight(log: FlightLog, path: str | Path, compare: Sequence[FlightLog] = ()) -> None:
    """Write the axis plots and the tick-period histogram of ``log`` to a PNG at ``path``.

    Every log in ``compare`` is drawn on the same axes; with any, each line is labelled with
    its log's file name, and the histogram counts the ticks of all of them.

    Raises:
        ConfigError: when the file cannot be written.
    """
    figure, panels = plt.subplots(len(AXES) + 1, 1, figsize=(9, 11), constrained_layout=True)
    logs = (log, *compare)
    for each in logs:
        prefix = f"{Path(each.path).stem} " if compare else ""
        for vehicle in each.vehicles:
            ticks = each.ticks_of(vehicle)
            times = [tick.t_s for tick in ticks]
            for panel, axis in zip(panels, AXES, strict=False):
                measured = [_nan(getattr(tick, f"{axis}_m")) for tick in ticks]
                setpoint = [_nan(getattr(tick, f"sp_{axis}_m")) for tick in ticks]
                (line,) = panel.plot(times, measured, label=f"{prefix}{vehicle} {axis}")
                panel.plot(
                    times,
                    setpoint,
                    "--",
                    color=line.get_color(),
                    label=f"{prefix}{vehicle} setpoint",
                )
    for panel, axis in zip(panels, AXES, strict=False):
        panel.set_ylabel(f"{axis} (m)")
        panel.set_xlabel("station time (s)")
        panel.grid(visible=True, alpha=0.3)
        panel.legend(fontsize="small", ncols=2)
    periods = [
        tick.tick_period_ms
        for each in logs
        for tick in each.ticks
        if tick.tick_period_ms is not None and tick.tick_period_ms == tick.tick_period_ms
    ]
    histogram = panels[-1]
    histogram.hist(periods, bins=50)
    histogram.set_xlabel("tick period (ms)")
    histogram.set_ylabel("ticks")
    histogram.set_yscale("log")
    figure.suptitle(" vs ".join(each.path for each in logs))
    try:
        figure.savefig(path, dpi=90)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot write the plot: {exc.strerror}") from exc
    finally:
        plt.close(figure)


def _nan(value: float | None) -> float:
    return float("nan") if value is None else value
