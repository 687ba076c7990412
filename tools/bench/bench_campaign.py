"""Fault-campaign throughput: N runs of the 20 s four-vehicle flight on J worker processes.

Run ``.venv/bin/python tools/bench/bench_campaign.py [--runs 100] [--jobs 2] [--quick]``. It
flies ``swarmctl campaign configs/campaigns/faults-4.yaml --runs N --jobs J --json`` through
the command line, as a user would, and reports:

- wall time and runs per minute (target, issue #16: 100 runs in ≤ 5 min on a 2-core machine);
- the lockstep factor per worker: simulated seconds per wall second of each run (the JSON's
  ``lockstep_factor_per_worker``), start-up of each worker excluded;
- CPU seconds per run (the children's user + system time over the runs), and from it the wall
  time the campaign would take on J otherwise idle cores — on a shared machine the wall time
  mostly measures the other load;
- the baseline in the same run: the same flights one after another on one worker
  (``--baseline-runs``, default 4), and the speed-up of J workers over it in runs per minute.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[2]
CAMPAIGN = "configs/campaigns/faults-4.yaml"
TARGET_RUNS, TARGET_S = 100, 300.0


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _campaign(runs: int, jobs: int, seed: int) -> tuple[float, float, dict[str, Any]]:
    """(wall s, CPU s of the campaign's processes, the JSON summary)."""
    cpu, started = _children_cpu(), time.perf_counter()
    command = [sys.executable, "-m", "swarmctl", "campaign", CAMPAIGN, "--runs", str(runs)]
    done = subprocess.run(
        [*command, "--jobs", str(jobs), "--seed", str(seed), "--json"],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=False,
    )
    wall = time.perf_counter() - started
    if not done.stdout.strip():
        sys.exit(f"bench_campaign: the campaign printed no summary:\n{done.stderr}")
    return wall, _children_cpu() - cpu, json.loads(done.stdout)


def _report(label: str, runs: int, jobs: int, wall: float, cpu: float, summary: Any) -> float:
    rate = runs / wall * 60.0
    factor = summary["lockstep_factor_per_worker"]
    print(
        f"{label}: {runs} runs on {jobs} worker(s) in {wall:.1f} s wall = {rate:.1f} runs/min; "
        f"lockstep {factor:.1f}x real time per worker; {cpu / runs:.2f} CPU s per run; "
        f"passed {summary['passed']}/{summary['runs']}, fly-aways {summary['fly_aways']}"
    )
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=TARGET_RUNS)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--baseline-runs", type=int, default=4)
    parser.add_argument("--quick", action="store_true", help="10 runs, a 2-run baseline")
    args = parser.parse_args()
    runs, base_runs = (10, 2) if args.quick else (args.runs, args.baseline_runs)
    wall1, cpu1, summary1 = _campaign(base_runs, 1, seed=1000)
    rate1 = _report("baseline", base_runs, 1, wall1, cpu1, summary1)
    wall, cpu, summary = _campaign(runs, args.jobs, seed=1)
    rate = _report("campaign", runs, args.jobs, wall, cpu, summary)
    print(f"speed-up of {args.jobs} workers over 1: {rate / rate1:.2f}x runs/min")
    idle = cpu / runs * TARGET_RUNS / args.jobs
    measured = wall / runs * TARGET_RUNS
    print(
        f"{TARGET_RUNS} runs: {measured:.0f} s at this run's wall rate, {idle:.0f} s from CPU "
        f"time on {args.jobs} idle cores (target {TARGET_S:.0f} s)"
    )


if __name__ == "__main__":
    main()
