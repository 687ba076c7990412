"""What a fault campaign found: one record per run, and the summary over all of them (pure).

A run is judged twice. The script's expectations read the station's log, as ``swarmctl fly
--script`` does; the fly-away check reads the simulator's *true* state, so it also covers what
the station could not see (a body hidden from the mocap, a dongle unplugged). A vehicle flew
away when it was ever more than :data:`FLY_AWAY_M` outside the geofence, or when at the end of
the run it was not on the floor with every motor stopped. docs/campaigns.md shows the output.
"""

from __future__ import annotations

import math
import shlex
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.model import Vec3

__all__ = [
    "FLY_AWAY_M",
    "RunResult",
    "VehicleOutcome",
    "box_excursion",
    "replay_command",
    "run_seed",
    "summary_json",
    "summary_lines",
]

#: Further than this outside the geofence is a fly-away (issue #16).
FLY_AWAY_M = 0.3
_WORST = (
    ("max_tracking_error_m", "max tracking error", "m"),
    ("geofence_excursion_m", "deepest geofence excursion", "m"),
    ("touchdown_speed_mps", "hardest touchdown", "m/s"),
)


def run_seed(campaign_seed: int, index: int) -> int:
    """The seed of run ``index``: ``campaign_seed + index``, so that ``--runs 1 --seed`` of it
    replays that run alone (its draws and its simulator noise depend on this seed only)."""
    return campaign_seed + index


def box_excursion(point: Vec3, low: Vec3, high: Vec3) -> float:
    """How far ``point`` is outside the box (0 inside or on a face), in metres."""
    return math.sqrt(
        sum(max(lo - p, 0.0, p - hi) ** 2 for p, lo, hi in zip(point, low, high, strict=True))
    )


@dataclass(frozen=True, slots=True)
class VehicleOutcome:
    """One vehicle of one run, from the simulator's true state (tracking error: the log)."""

    name: str
    geofence_excursion_m: float
    touchdown_speed_mps: float
    """The fastest downward speed at a touchdown (sampled every 10 ms of simulated time)."""
    grounded: bool
    motors_off: bool
    max_tracking_error_m: float | None
    """Largest position-setpoint distance in HOVER/GOTO/FOLLOW rows (None: never tracked)."""

    def fly_away(self) -> str | None:
        """Why this vehicle counts as a fly-away, or None."""
        if self.geofence_excursion_m > FLY_AWAY_M:
            return f"{self.name} {self.geofence_excursion_m:.2f} m outside the geofence"
        if not self.grounded or not self.motors_off:
            where = "on the floor" if self.grounded else "in the air"
            motors = "motors off" if self.motors_off else "motors running"
            return f"{self.name} ended {where} with {motors}"
        return None


@dataclass(frozen=True, slots=True)
class RunResult:
    """One run: its seed and faults, the verdict on each expectation, what each vehicle did."""

    index: int
    seed: int
    faults: tuple[str, ...]
    verdicts: tuple[tuple[str, bool, str], ...]
    """(expectation, passed, measured), in the script's order."""
    vehicles: tuple[VehicleOutcome, ...]
    sim_s: float
    wall_s: float
    error: str | None = None
    """The one-line error of a run that could not fly or be judged."""

    def fly_aways(self) -> tuple[str, ...]:
        """One line per vehicle that flew away."""
        return tuple(reason for v in self.vehicles if (reason := v.fly_away()) is not None)

    @property
    def passed(self) -> bool:
        """No error, every expectation held, no fly-away."""
        ok = all(passed for _text, passed, _measured in self.verdicts)
        return self.error is None and ok and not self.fly_aways()

    def problems(self) -> tuple[str, ...]:
        """What went wrong, one phrase each (empty when the run passed)."""
        failed = tuple(f"{text}: {measured}" for text, ok, measured in self.verdicts if not ok)
        error = () if self.error is None else (self.error,)
        return error + tuple(f"fly-away: {r}" for r in self.fly_aways()) + failed


def replay_command(script: str, seed: int, settings: Sequence[str]) -> str:
    """The one-line command that flies one run again alone (same seed: same faults)."""
    words = ["swarmctl", "campaign", script, "--runs", "1", "--seed", str(seed)]
    for setting in settings:
        words += ["--set", setting]
    return shlex.join(words)


def _worst(results: Sequence[RunResult], field: str) -> dict[str, Any] | None:
    best: tuple[float, RunResult, str] | None = None
    for result in results:
        for vehicle in result.vehicles:
            value = getattr(vehicle, field)
            if value is not None and (best is None or value > best[0]):
                best = (value, result, vehicle.name)
    if best is None:
        return None
    value, result, name = best
    return {"value": round(value, 4), "vehicle": name, "run": result.index, "seed": result.seed}


def _run_json(result: RunResult) -> dict[str, Any]:
    """One run in the JSON summary: its seed, faults, verdict and its own worst values."""
    worst: dict[str, float | None] = {}
    for field, _label, _unit in _WORST:
        values = [getattr(v, field) for v in result.vehicles if getattr(v, field) is not None]
        worst[field] = round(max(values), 4) if values else None
    return {
        "run": result.index,
        "seed": result.seed,
        "passed": result.passed,
        "faults": list(result.faults),
        "problems": list(result.problems()),
        **worst,
        "simulated_s": round(result.sim_s, 2),
        "wall_s": round(result.wall_s, 2),
    }


def summary_json(
    results: Sequence[RunResult],
    *,
    script: str,
    settings: Sequence[str],
    planned: int,
    interrupted: bool,
    wall_s: float,
) -> dict[str, Any]:
    """The campaign as one JSON object (docs/campaigns.md lists the keys)."""
    ordered = sorted(results, key=lambda r: r.index)
    rates: dict[str, float] = {}
    if ordered:
        judged = [r for r in ordered if r.verdicts]
        for k, (text, _ok, _measured) in enumerate(judged[0].verdicts if judged else ()):
            held = sum(1 for r in judged if r.verdicts[k][1])
            rates[text] = round(held / len(judged), 4)
    sim_s = sum(r.sim_s for r in ordered)
    return {
        "script": script,
        "settings": list(settings),
        "planned": planned,
        "runs": len(ordered),
        "interrupted": interrupted,
        "passed": sum(1 for r in ordered if r.passed),
        "errors": sum(1 for r in ordered if r.error is not None),
        "fly_aways": sum(len(r.fly_aways()) for r in ordered),
        "expectations": rates,
        "worst": {field: _worst(ordered, field) for field, _label, _unit in _WORST},
        "failed": [
            {
                "run": r.index,
                "seed": r.seed,
                "faults": list(r.faults),
                "problems": list(r.problems()),
                "command": replay_command(script, r.seed, settings),
            }
            for r in ordered
            if not r.passed
        ],
        "results": [_run_json(r) for r in ordered],
        "wall_s": round(wall_s, 2),
        "simulated_s": round(sim_s, 1),
        "lockstep_factor_per_worker": round(sim_s / max(sum(r.wall_s for r in ordered), 1e-9), 2),
    }


def summary_lines(summary: dict[str, Any]) -> list[str]:
    """The terminal summary of :func:`summary_json`'s object, as plain lines."""
    runs, planned = summary["runs"], summary["planned"]
    head = f"campaign {summary['script']}"
    if summary["settings"]:
        head += " with " + " ".join(f"--set {s}" for s in summary["settings"])
    stopped = f" (interrupted: {runs} of {planned} runs)" if summary["interrupted"] else ""
    lines = [
        head + stopped,
        f"runs {runs}, passed {summary['passed']}, fly-aways {summary['fly_aways']}, "
        f"errors {summary['errors']}",
        "",
        f"{'pass rate':>9}  expectation",
    ]
    lines += [f"{rate * 100:8.1f}%  {text}" for text, rate in summary["expectations"].items()]
    lines += ["", "worst case"]
    for field, label, unit in _WORST:
        worst = summary["worst"][field]
        if worst is None:
            lines.append(f"  {label:<28} -")
        else:
            value = f"{worst['value']:.3f} {unit}"
            lines.append(f"  {label:<28} {value:>10}  {worst['vehicle']}, seed {worst['seed']}")
    for failed in summary["failed"]:
        lines += ["", f"FAILED run {failed['run']} (seed {failed['seed']})"]
        lines += [f"  fault: {fault}" for fault in failed["faults"]]
        lines += [f"  problem: {problem}" for problem in failed["problems"]]
        lines.append(f"  replay: {failed['command']}")
    lines += [
        "",
        f"{summary['simulated_s']:.0f} s simulated in {summary['wall_s']:.1f} s wall; "
        f"lockstep {summary['lockstep_factor_per_worker']:.1f}x real time per worker",
    ]
    return lines
