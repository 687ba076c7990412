"""Real-time ``fly --sim`` hovers: late control ticks and radio saturation warnings.

Runs ``swarmctl fly CONFIG --sim --headless --script HOVER`` as a child process for each
configuration (by default configs/four.yaml, 4 vehicles on 2 Crazyradio PA, and
configs/sixteen.yaml, 16 vehicles on 4 Crazyradio 2.0): take off at 2.5 s, hover, land at the
end. From the child's log lines it reports the control loop's tick count and late ticks (the
last ``status`` line's ``late=``, against ticks at 100 Hz over the flight), the loop period
mean/p99 and how many "radio N saturated" warnings the schedulers logged. Record the machine's
load with the figures: on a shared machine other work takes the same cores.

Run: ``.venv/bin/python tools/bench/bench_fly_sim.py [--hover 25] [CONFIG ...]``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DEFAULTS = [ROOT / "configs" / "four.yaml", ROOT / "configs" / "sixteen.yaml"]
_TIMING = re.compile(r"loop=(?P<mean>[\d.]+)/(?P<p99>[\d.]+)ms compute=\d+us late=(?P<late>\d+)")


def _hover(config: Path, hover_s: float, directory: Path) -> dict[str, object]:
    script = directory / f"hover-{config.stem}.yaml"
    duration = 2.5 + hover_s + 5.0
    script.write_text(
        f"description: hover\nconfig: {config}\nduration_s: {duration}\nseed: 1\n"
        f"steps:\n  - {{at: 2.5, takeoff: all}}\n  - {{at: {2.5 + hover_s}, land: all}}\n",
        encoding="utf-8",
    )
    command = [sys.executable, "-m", "swarmctl", "fly", "--sim", "--headless",
               "--script", str(script), "--log-dir", str(directory)]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, timeout=duration + 120)
    text = done.stdout + done.stderr
    timings = list(_TIMING.finditer(text))
    last = timings[-1] if timings else None
    late = int(last["late"]) if last else None
    ticks = round(duration * 100)
    return {
        "config": config.name,
        "exit": done.returncode,
        "ticks_at_100hz": ticks,
        "late_ticks": late,
        "late_percent": None if late is None else round(100 * late / ticks, 2),
        "period_mean_ms": float(last["mean"]) if last else None,
        "period_p99_ms": float(last["p99"]) if last else None,
        "saturation_warnings": text.count(" saturated: "),
        "load_average": os.getloadavg()[0],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("configs", nargs="*", type=Path, default=DEFAULTS)
    parser.add_argument("--hover", type=float, default=25.0, help="seconds of hover")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="swarmctl-bench-") as private:
        for config in args.configs:
            print(json.dumps(_hover(config.resolve(), args.hover, Path(private))), flush=True)


if __name__ == "__main__":
    main()
