"""Coordinate search for ground-side Z and X/Y gains on the seed's Fig. 6.3 step, in lockstep.

Why a search over whole flights and not a linear model: the step goes through the real station
(setpoint shaping, the speed-limited goto, the 100 Hz tick on mocap frames, the radio), and the
simulated Crazyflie runs its own attitude/rate loops, motor lag and mocap latency (sim.md §4–5),
so the closed loop the gains act on is the one the flight files check. Each candidate is one
lockstep flight of ``configs/flights/step.yaml`` (take off at 2.5 s, goto (−0.475, 0.340, 0.750)
at 6 s, ~3 s of CPU), scored from the log with the same metrics as ``swarmctl report``.

Method (docs/seed-gains.md, "Tuned gains"):

1. Start from the ``default`` profile (a working point; the seed's Z loop diverges, so it cannot
   seed a local search).
2. Coordinate search: for each gain in turn (z.kp, z.kd, z.ki, xy.kp, xy.kd, xy.ki), fly the
   current best with that gain × each factor in ``FACTORS`` and keep the best score; sweep the
   gains ``--rounds`` times. Score = worst-axis settling time (5 cm band) of the 6 s step
   + 0.25 × the take-off's settling time (5 s when it has not settled by the goto)
   + 20 × (the goto's + the take-off's overshoot) in metres, + a 100 s penalty for a crash or a
   goto that never settles; 2 cm of overshoot costs as much as 0.4 s of settling. The take-off
   terms stop the search from "winning" with a Z loop so soft that
   the take-off overshoots to the goto height before the goto starts.
3. Check the winner with 30 % uplink loss from 3 s (the ``radio_loss`` step) and with other
   simulator seeds; ``configs/flights/step-tuned.yaml`` pins the result.

The machine is shared, so each flight runs one after the other (no process pool), and a
six-gain sweep with four factors costs ~24 flights (~75 s) per round.

Run: ``.venv/bin/python tools/tune_gains.py [--rounds 2] [--profile NAME] [--loss 30]``.
``--evaluate`` flies the start point only (and prints its metrics), which is how the seed
readings in docs/seed-gains.md were measured, e.g.
``--evaluate --profile seed --set z.i_limit=0.005``.
Not run in CI.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import yaml

from swarmctl.cli import main
from swarmctl.report import analyze_vehicle, load_flight_log

ROOT = Path(__file__).resolve().parents[1]
BASE_CONFIG = ROOT / "configs" / "one.yaml"
#: When the goto of the step flight starts (configs/flights/step.yaml).
STEP_AT_S = 6.0
#: When the step flight quits (and starts to land).
FLIGHT_END_S = 14.0
#: Multipliers tried on one gain per coordinate move.
FACTORS = (0.6, 0.8, 1.25, 1.6)
#: Gains the coordinate search moves, as ``loop.field``.
SEARCH_GAINS = ("z.kp", "z.kd", "z.ki", "xy.kp", "xy.kd", "xy.ki")
#: Seconds of settling-time score that one metre of overshoot costs.
OVERSHOOT_WEIGHT_S_PER_M = 20.0
#: Weight of the take-off's settling time (its 2 s ramp is part of it) against the goto's.
TAKEOFF_WEIGHT = 0.25
#: Take-off settling time counted when it has not settled by the goto (3.4 s after its start).
UNSETTLED_TAKEOFF_S = 5.0
#: Score of a flight whose goto never settles, or that crashes.
FAILED_SCORE = 100.0


@dataclass(frozen=True, slots=True)
class StepResult:
    """What one step flight measured on the 6 s goto (worst axis, and Z alone)."""

    rise_s: float | None
    settling_s: float | None
    """Worst axis, 5 cm band (the score's)."""
    settling_2cm_s: float | None
    """Worst axis, 2 cm band (sim.md §4's band)."""
    overshoot_m: float
    z_rise_s: float | None
    z_settling_s: float | None
    z_overshoot_m: float
    z_peak_to_peak_m: float
    """Z range between the goto and the end of the script (the limit-cycle size)."""
    takeoff_overshoot_m: float
    """Overshoot of the take-off step, which must also be clean (see ``score``)."""
    takeoff_settling_s: float | None
    states: tuple[str, ...]

    @property
    def score(self) -> float:
        """Lower is better: settling + weighted overshoot; a failed flight scores high."""
        if self.settling_s is None or "EMERGENCY" in self.states:
            return FAILED_SCORE + self.z_peak_to_peak_m
        takeoff_settling = (
            UNSETTLED_TAKEOFF_S if self.takeoff_settling_s is None else self.takeoff_settling_s
        )
        overshoot = self.overshoot_m + self.takeoff_overshoot_m
        return (
            self.settling_s
            + TAKEOFF_WEIGHT * takeoff_settling
            + OVERSHOOT_WEIGHT_S_PER_M * overshoot
        )

    def line(self) -> str:
        """One printable line."""
        return (
            f"rise {_s(self.rise_s)}  settle {_s(self.settling_s)} (2 cm: "
            f"{_s(self.settling_2cm_s)})  overshoot {100 * self.overshoot_m:.1f} cm | "
            f"z rise {_s(self.z_rise_s)} settle {_s(self.z_settling_s)} overshoot "
            f"{100 * self.z_overshoot_m:.1f} cm p-p {100 * self.z_peak_to_peak_m:.1f} cm | "
            f"takeoff overshoot {100 * self.takeoff_overshoot_m:.1f} cm "
            f"settle {_s(self.takeoff_settling_s)} | "
            f"{'crashed' if 'EMERGENCY' in self.states else 'ok'}  score {self.score:.2f}"
        )


def _s(value: float | None) -> str:
    return "—" if value is None else f"{value:.2f} s"


def fly_step(
    profile: dict[str, object], workdir: Path, *, loss_percent: float = 0.0, seed: int = 1
) -> StepResult:
    """Fly the step flight with ``profile`` (a YAML custom-profile mapping) and measure it."""
    config = yaml.safe_load(BASE_CONFIG.read_text())
    config["control"] = {"profile": "candidate", "profiles": {"candidate": profile}}
    run_dir = Path(tempfile.mkdtemp(dir=workdir))
    config_path = run_dir / "config.yaml"
    config_path.write_text(yaml.safe_dump(config))
    steps: list[dict[str, object]] = [
        {"at": 2.5, "takeoff": "all"},
        {"at": STEP_AT_S, "goto": [-0.475, 0.340, 0.750], "vehicle": "cf1"},
    ]
    if loss_percent > 0:
        steps.append({"at": 3.0, "radio_loss": "cf1", "percent": loss_percent})
    script = {
        "description": "tuning candidate",
        "config": str(config_path),
        "duration_s": FLIGHT_END_S,
        "seed": seed,
        "steps": steps,
        "expect": [{"no_crash": True}],
    }
    script_path = run_dir / "script.yaml"
    script_path.write_text(yaml.safe_dump(script))
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        main(
            ["fly", "--sim", "--lockstep", "--script", str(script_path), "--log-dir", str(run_dir)]
        )
    log_path = next(p for p in run_dir.glob("flight-*.csv") if not p.name.endswith(".events.csv"))
    return measure(log_path)


def measure(log_path: Path) -> StepResult:
    """Metrics of the 6 s step of a step-flight log (the same analysis as ``swarmctl report``)."""
    log = load_flight_log(log_path)
    ticks = log.ticks_of("cf1")
    report = analyze_vehicle("cf1", ticks)
    narrow = analyze_vehicle("cf1", ticks, band_m=0.02)
    z_after = [t.z_m for t in ticks if STEP_AT_S <= t.t_s <= FLIGHT_END_S and t.z_m is not None]
    peak_to_peak = max(z_after) - min(z_after) if z_after else math.nan
    step = next((s for s in report.steps if s.step.start_s >= STEP_AT_S - 0.1), None)
    step_2cm = next((s for s in narrow.steps if s.step.start_s >= STEP_AT_S - 0.1), None)
    takeoff = next((s for s in report.steps if s.step.start_s < STEP_AT_S - 0.1), None)
    takeoff_overshoot = (takeoff.worst("overshoot_m") or 0.0) if takeoff else 0.0
    takeoff_settling = takeoff.worst("settling_time_s") if takeoff else None
    if step is None or step_2cm is None:
        return StepResult(
            None, None, None, 0.0, None, None, 0.0, peak_to_peak, takeoff_overshoot,
            takeoff_settling, report.states,
        )  # fmt: skip
    z = next(axis for axis in step.axes if axis.axis == "z")
    return StepResult(
        rise_s=step.worst("rise_time_s"),
        settling_s=step.worst("settling_time_s"),
        settling_2cm_s=step_2cm.worst("settling_time_s"),
        overshoot_m=step.worst("overshoot_m") or 0.0,
        z_rise_s=z.rise_time_s,
        z_settling_s=z.settling_time_s,
        z_overshoot_m=z.overshoot_m,
        z_peak_to_peak_m=peak_to_peak,
        takeoff_overshoot_m=takeoff_overshoot,
        takeoff_settling_s=takeoff_settling,
        states=report.states,
    )


def _apply(profile: dict[str, object], gain: str, value: float) -> dict[str, object]:
    """A copy of ``profile`` with ``loop.field`` (or the top-level ``hover_thrust``) set."""
    changed = {k: (dict(v) if isinstance(v, dict) else v) for k, v in profile.items()}
    if gain == "hover_thrust":
        changed[gain] = int(value)
        return changed
    loop, field = gain.split(".")
    loop_table = changed.setdefault(loop, {})
    assert isinstance(loop_table, dict)
    loop_table[field] = value
    return changed


def _current(profile: dict[str, object], gain: str, base_values: dict[str, float]) -> float:
    loop, field = gain.split(".")
    table = profile.get(loop)
    if isinstance(table, dict) and field in table:
        return float(table[field])
    return base_values[gain]


def _base_values(name: str) -> dict[str, float]:
    from swarmctl.config.profiles import BUILTIN_PROFILES

    base = BUILTIN_PROFILES[name]
    return {
        f"{loop}.{field}": float(getattr(getattr(base, loop), field))
        for loop in ("xy", "z", "yaw")
        for field in ("kp", "ki", "kd", "i_limit", "d_filter_hz")
    }


def coordinate_search(
    start: dict[str, object], rounds: int, workdir: Path, base_values: dict[str, float]
) -> tuple[dict[str, object], StepResult]:
    """Sweep each gain by ``FACTORS`` in turn, keeping improvements, for ``rounds`` rounds."""
    best = start
    best_result = fly_step(best, workdir)
    print(f"start: {best_result.line()}")
    for round_number in range(rounds):
        for gain in SEARCH_GAINS:
            centre = _current(best, gain, base_values)
            for factor in FACTORS:
                candidate = _apply(best, gain, round(centre * factor, 3))
                result = fly_step(candidate, workdir)
                marker = ""
                if result.score < best_result.score:
                    best, best_result, marker = candidate, result, "  <- best"
                print(f"round {round_number + 1} {gain} ×{factor}: {result.line()}{marker}")
    return best, best_result


def _parse_set(values: list[str]) -> dict[str, float]:
    parsed = {}
    for item in values:
        key, _, number = item.partition("=")
        parsed[key] = float(number)
    return parsed


def run(argv: list[str]) -> int:
    """Command line: evaluate one profile, or search from it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="default", help="built-in base profile")
    parser.add_argument("--set", action="append", default=[], metavar="LOOP.FIELD=VALUE")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--evaluate", action="store_true", help="fly the start point only")
    parser.add_argument("--loss", type=float, default=30.0, help="loss %% for the final check")
    parser.add_argument("--seeds", type=int, default=3, help="simulator seeds for the check")
    args = parser.parse_args(argv)
    base_values = _base_values(args.profile)
    start: dict[str, object] = {"base": args.profile}
    for gain, value in _parse_set(args.set).items():
        start = _apply(start, gain, value)
    with tempfile.TemporaryDirectory() as workdir:
        work = Path(workdir)
        if args.evaluate:
            best, result = start, fly_step(start, work)
        else:
            best, result = coordinate_search(start, args.rounds, work, base_values)
        print(f"profile: {best}")
        print(f"nominal: {result.line()}")
        for seed in range(1, args.seeds + 1):
            lossy = fly_step(best, work, loss_percent=args.loss, seed=seed)
            print(f"seed {seed}, {args.loss:g} % loss: {lossy.line()}")
    return 0


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
