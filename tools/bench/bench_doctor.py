"""Wall time of ``swarmctl doctor CONFIG --sim`` with a warm TOC cache, against start-up alone.

Issue #16 asks for ``doctor`` on the simulated four-vehicle lab in 5 s or less with a warm TOC
cache. This runs ``swarmctl config check CONFIG`` (the baseline: interpreter, imports and
config loading, no probe) and ``swarmctl doctor CONFIG --sim`` as child processes, ``--runs``
times each, with one TOC cache directory for the whole run, warmed by one doctor run first. It
prints the median wall times, their ratio, the doctor's own probe time (its verdict line) and
the load average: on a shared machine other work takes the same cores. The numba kernels come
from the user's cache as usual (a first-ever run compiles them once, before the timing).

Run: ``.venv/bin/python tools/bench/bench_doctor.py [--runs 5] [CONFIG]``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FOUR = ROOT / "configs" / "four.yaml"
_PROBE = re.compile(r"failed in (?P<seconds>[\d.]+) s")


def _run(arguments: list[str], env: dict[str, str]) -> tuple[float, str]:
    started = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "swarmctl", *arguments],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )
    return time.perf_counter() - started, done.stdout


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", nargs="?", default=str(FOUR))
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    from swarmctl.cli.numba_cache import numba_cache_directory

    with tempfile.TemporaryDirectory() as cache:
        env = {
            **os.environ,
            "XDG_CACHE_HOME": cache,
            "NUMBA_CACHE_DIR": str(numba_cache_directory(os.environ)),
        }
        _run(["doctor", args.config, "--sim"], env)  # warms the TOC cache (and the kernels)
        baseline = [_run(["config", "check", args.config], env)[0] for _ in range(args.runs)]
        doctor = []
        probes = []
        for _ in range(args.runs):
            seconds, out = _run(["doctor", args.config, "--sim"], env)
            doctor.append(seconds)
            match = _PROBE.search(out)
            if match:
                probes.append(float(match["seconds"]))
    result = {
        "config": Path(args.config).name,
        "runs": args.runs,
        "config_check_wall_s": round(statistics.median(baseline), 2),
        "doctor_wall_s": round(statistics.median(doctor), 2),
        "doctor_probe_s": round(statistics.median(probes), 2) if probes else None,
        "ratio_doctor_to_config_check": round(
            statistics.median(doctor) / statistics.median(baseline), 2
        ),
        "target_s": 5.0,
        "load_average": round(os.getloadavg()[0], 2),
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
