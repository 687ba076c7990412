"""Benchmark the simulated swarm: compiled (numba) kernel against the pure-NumPy baseline.

Runs 1, 4, 16 and 49 vehicles hovering for a few simulated seconds, streaming one RPYT setpoint
per vehicle every 10 ms as a ground station would, and prints simulated-time / wall-time
ratios. "kernel" counts only ``SimSwarm.advance`` (dynamics + onboard control); "loop" adds
the Python setpoint calls. Each figure is the best of ``--repeat`` runs, so that other load on
the machine does not hide what the code can do. Targets (docs/sim.md): 4 vehicles ≥ 200× and
49 vehicles ≥ 20× real time for the kernel on one core.

Usage: ``.venv/bin/python tools/bench/bench_sim.py [--seconds 3] [--sizes 1 4 16 49]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from swarmctl.sim.kernels import compiled_runner
from swarmctl.sim.params import VehicleParams
from swarmctl.sim.swarm import SimSwarm

STEP = 0.01  # the station's 100 Hz setpoint period


def run(n: int, seconds: float, compiled: bool) -> tuple[float, float, float]:
    """Hover ``n`` vehicles for ``seconds``; returns (kernel ×RT, loop ×RT, worst z error)."""
    params = VehicleParams()
    side = int(np.ceil(np.sqrt(n)))
    grid = np.array([(i % side, i // side, 1.0) for i in range(n)], dtype=float)
    swarm = SimSwarm(params, grid, compiled=compiled)
    hover = round(params.hover_command)
    for i in range(n):
        swarm.spawn_hovering(i)
    kernel = 0.0
    start = time.perf_counter()
    for k in range(round(seconds / STEP) + 1):
        now = k * STEP
        before = time.perf_counter()
        swarm.advance(now)
        kernel += time.perf_counter() - before
        for i in range(n):
            swarm.set_attitude_setpoint(i, 0.0, 0.0, 0.0, hover, now)
    loop = time.perf_counter() - start
    worst = float(np.max(np.abs(swarm.position[:, 2] - 1.0)))
    return swarm.t / kernel, swarm.t / loop, worst


def main() -> int:
    """Print the table; exit 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="simulated seconds per run")
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 4, 16, 49])
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure (best is kept)")
    args = parser.parse_args()
    started = time.perf_counter()
    compiled_runner()
    SimSwarm(VehicleParams(), [[0.0, 0.0, 0.0]]).advance(0.01)  # compile or load the cache
    print(f"numba kernel ready in {time.perf_counter() - started:.1f} s (includes compile/load)")
    print(
        f"{'vehicles':>8} | {'numba kernel':>13} {'numba loop':>11} | {'numpy kernel':>13} | "
        f"{'speed-up':>8} | {'max |dz| m':>10}"
    )
    for n in args.sizes:
        fast = [run(n, args.seconds, compiled=True) for _ in range(args.repeat)]
        slow = [run(n, min(args.seconds, 1.0), compiled=False) for _ in range(args.repeat)]
        fast_kernel, fast_loop = max(r[0] for r in fast), max(r[1] for r in fast)
        slow_kernel, worst = max(r[0] for r in slow), max(r[2] for r in fast)
        print(
            f"{n:>8} | {fast_kernel:>12.0f}× {fast_loop:>10.0f}× | {slow_kernel:>12.2f}× | "
            f"{fast_kernel / slow_kernel:>7.0f}× | {worst:>10.4f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
