"""CPU cost of one control tick per vehicle: the swarm pilot, the controller, a naive baseline.

Measures, for 4, 16 and 49 hovering vehicles (fresh noisy poses every tick):

- ``pilot``: ``SwarmPilot.tick`` — every flight machine's guards and progress checks plus the
  ``CascadeController`` — what the station pays per 100 Hz tick;
- ``controller``: ``CascadeController.step`` alone (one compiled numba call for the swarm,
  compiled or loaded from its cache by the pilot's untimed first tick);
- ``naive``: the same four PIDs (X, Y, Z, yaw with the heading rotation) written as a plain
  per-vehicle Python loop over scalar PID objects, the in-process baseline (how the seed's C++
  callback was structured, one vehicle after the other).

The target is ≤ 20 µs per vehicle-tick for pilot + logging. Run:
``.venv/bin/python tools/bench/bench_control.py [--ticks 2000]``.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass

import numpy as np

from swarmctl.config.schema import FlightConfig, GainProfile, PidGains
from swarmctl.control import CascadeController
from swarmctl.flight import PoseSample, SwarmPilot, TakeoffDone, TakeoffRequested

PROFILE = GainProfile(
    name="default",
    xy=PidGains(kp=20.0, ki=10.0, kd=22.0, i_limit=1.0, out_limit=20.0, d_filter_hz=10.0),
    z=PidGains(kp=10000.0, ki=3000.0, kd=6000.0, i_limit=1.0, d_filter_hz=10.0),
    yaw=PidGains(kp=3.0, ki=0.0, kd=0.0, out_limit=90.0),
    hover_thrust=38800,
)
SIZES = (4, 16, 49)


@dataclass
class ScalarPid:
    """One Appendix A PID with a filtered derivative, as a per-vehicle object would be written."""

    gains: PidGains
    integ: float = 0.0
    prev: float = 0.0
    deriv: float = 0.0
    primed: bool = False

    def step(self, error: float, dt: float) -> float:
        g = self.gains
        self.integ = min(max(self.integ + error * dt, -g.i_limit), g.i_limit)
        raw = (error - self.prev) / dt if self.primed else 0.0
        if g.d_filter_hz > 0 and self.primed:
            tau = 1.0 / (2.0 * math.pi * g.d_filter_hz)
            self.deriv += dt / (dt + tau) * (raw - self.deriv)
        else:
            self.deriv = raw
        self.prev, self.primed = error, True
        out = g.kp * error + g.ki * self.integ + g.kd * self.deriv
        if g.out_limit > 0:
            out = min(max(out, -g.out_limit), g.out_limit)
        return out


def naive_tick(pids: list[list[ScalarPid]], pos: np.ndarray, yaw: np.ndarray, sp: np.ndarray):
    """The four loops of every vehicle, one vehicle after the other."""
    commands = []
    for i, (px, py, pz, pyaw) in enumerate(pids):
        ux = px.step(float(sp[i, 0] - pos[i, 0]), 0.01)
        uy = py.step(float(sp[i, 1] - pos[i, 1]), 0.01)
        uz = pz.step(float(sp[i, 2] - pos[i, 2]), 0.01)
        yaw_error = (0.0 - math.degrees(float(yaw[i])) + 180.0) % 360.0 - 180.0
        uyaw = pyaw.step(yaw_error, 0.01)
        c, s = math.cos(float(yaw[i])), math.sin(float(yaw[i]))
        pitch = min(max(ux * c + uy * s, -20.0), 20.0)
        roll = min(max(ux * s - uy * c, -20.0), 20.0)
        thrust = min(max(round(38800 + uz), 0), 60000)
        commands.append((roll, pitch, -uyaw, thrust))
    return commands


def _per_vehicle_us(total_s: float, ticks: int, n: int) -> float:
    return total_s / ticks / n * 1e6


def bench(n: int, ticks: int, rng: np.random.Generator) -> dict[str, float]:
    """Microseconds per vehicle-tick for the three variants with ``n`` vehicles."""
    grid = np.array([[x, y, 0.5] for x in range(7) for y in range(7)][:n], dtype=float) * 0.4
    grid[:, 2] = 0.5
    noise = rng.normal(0.0, 0.0005, size=(ticks, n, 3))
    yaws = rng.uniform(-math.pi, math.pi, size=n)

    pilot = SwarmPilot([f"cf{i}" for i in range(n)], [PROFILE] * n, FlightConfig())
    ground = [
        PoseSample((float(p[0]), float(p[1]), 0.02), float(y), 0.0)
        for p, y in zip(grid, yaws, strict=True)
    ]
    pilot.tick(0.0, ground)
    pilot.broadcast(TakeoffRequested(), 0.0)
    pilot.broadcast(TakeoffDone(), 0.0)
    frames = [
        [PoseSample(tuple(grid[i] + noise[k, i]), float(yaws[i]), (k + 1) * 0.01) for i in range(n)]
        for k in range(ticks)
    ]
    start = time.perf_counter()
    for k in range(ticks):
        pilot.tick((k + 1) * 0.01, frames[k])
    pilot_s = time.perf_counter() - start

    controller = CascadeController([PROFILE] * n)
    active = np.ones(n, dtype=bool)
    sp_yaw = np.zeros(n)
    positions = grid + noise
    start = time.perf_counter()
    for k in range(ticks):
        controller.step(positions[k], yaws, grid, sp_yaw, active, 0.01)
    controller_s = time.perf_counter() - start

    pids = [
        [ScalarPid(PROFILE.xy), ScalarPid(PROFILE.xy), ScalarPid(PROFILE.z), ScalarPid(PROFILE.yaw)]
        for _ in range(n)
    ]
    start = time.perf_counter()
    for k in range(ticks):
        naive_tick(pids, positions[k], yaws, grid)
    naive_s = time.perf_counter() - start

    return {
        "pilot": _per_vehicle_us(pilot_s, ticks, n),
        "controller": _per_vehicle_us(controller_s, ticks, n),
        "naive": _per_vehicle_us(naive_s, ticks, n),
    }


def main(argv: list[str] | None = None) -> int:
    """Print a table of µs per vehicle-tick."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=2000, help="ticks per measurement")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    print(f"µs per vehicle-tick ({args.ticks} ticks each, best of 3)")
    print(f"{'N':>4} {'pilot':>10} {'controller':>12} {'naive loop':>12} {'pilot/tick':>12}")
    for n in SIZES:
        runs = [bench(n, args.ticks, rng) for _ in range(3)]
        best = {key: min(run[key] for run in runs) for key in runs[0]}
        per_tick_ms = best["pilot"] * n / 1000.0
        print(
            f"{n:>4} {best['pilot']:>10.1f} {best['controller']:>12.2f} {best['naive']:>12.2f}"
            f" {per_tick_ms:>10.3f}ms"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
