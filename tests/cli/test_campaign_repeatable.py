"""A lockstep run is a function of its seed: flown twice, it logs the same ticks and events.

``swarmctl campaign`` prints ``--runs 1 --seed S`` as the way to see a failed run again
(docs/campaigns.md), which only holds if nothing but the seed decides what a run does. The
flight below restarts the VRPN server twice, so the mocap client redials (with its jittered
backoff) and the moment the poses come back shows in every later tick. Both runs are flown in
this process through the campaign's own run function, one after the other.

The one column left out is ``compute_us``: the core's stopwatch, wall-clock time by design
(docs/campaigns.md), logged and never used to decide anything.
"""

from __future__ import annotations

import csv
from typing import TYPE_CHECKING

from swarmctl.cli.campaign_run import RunJob, fly_run
from tests.cli.fly_process import REPO

if TYPE_CHECKING:
    from pathlib import Path

#: Columns measured on the wall clock (the only ones allowed to differ between two runs).
WALL_CLOCK_COLUMNS = frozenset({"compute_us"})

SCRIPT = """\
description: four vehicles take off while the VRPN server restarts twice
config: ../four.yaml
duration_s: 4
seed: 5
steps:
  - {at: 0.5, takeoff: all}
  - {at: 1.5, server_stop: 0.3}
  - {at: 2.6, server_stop: 0.25}
  - {at: 3.4, land: all}
"""


def _fly(log_dir: Path) -> tuple[list[dict[str, str]], list[list[str]]]:
    config_path = REPO / "configs" / "four.yaml"
    job = RunJob(
        script=str(REPO / "configs" / "flights" / "restart-twice.yaml"),
        script_text=SCRIPT,
        config_path=str(config_path),
        config_text=config_path.read_text(),
        settings=(),
        index=0,
        seed=5,
        log_dir=str(log_dir),
    )
    result = fly_run(job)
    assert result.error is None, result.error
    (tick_path,) = (p for p in (log_dir / "seed-5").glob("*.csv") if ".events" not in p.name)
    (event_path,) = (log_dir / "seed-5").glob("*.events.csv")
    with tick_path.open(newline="") as f:
        ticks = [
            {k: v for k, v in row.items() if k not in WALL_CLOCK_COLUMNS}
            for row in csv.DictReader(f)
        ]
    with event_path.open(newline="") as f:
        events = list(csv.reader(f))
    return ticks, events


def _first_difference(a: list[dict[str, str]], b: list[dict[str, str]]) -> str:
    for i, (x, y) in enumerate(zip(a, b, strict=False)):
        if x != y:
            changed = {k: (x[k], y.get(k)) for k in x if x[k] != y.get(k)}
            return f"tick row {i} (t_s {x.get('t_s')}, {x.get('vehicle')}): {changed}"
    return f"{len(a)} tick rows against {len(b)}"


def test_a_faulted_lockstep_run_flown_twice_logs_the_same_ticks(tmp_path: Path) -> None:
    first_ticks, first_events = _fly(tmp_path / "first")
    second_ticks, second_events = _fly(tmp_path / "second")
    assert len(first_ticks) > 300  # four vehicles for 4 s at 100 Hz, minus the connect
    assert any("mocap server stops" in " ".join(row) for row in first_events)
    assert first_ticks == second_ticks, _first_difference(first_ticks, second_ticks)
    assert first_events == second_events
