"""A campaign's verdicts: fly-aways, pass rates, worst cases and the replay command (pure)."""

from __future__ import annotations

import json
import shlex

import pytest

from swarmctl.scripts.campaign import (
    FLY_AWAY_M,
    RunResult,
    VehicleOutcome,
    box_excursion,
    replay_command,
    run_seed,
    summary_json,
    summary_lines,
)


def _vehicle(name: str = "cf1", **changes: object) -> VehicleOutcome:
    values: dict[str, object] = {
        "name": name,
        "geofence_excursion_m": 0.0,
        "touchdown_speed_mps": 0.8,
        "grounded": True,
        "motors_off": True,
        "max_tracking_error_m": 0.05,
    }
    values.update(changes)
    return VehicleOutcome(**values)  # type: ignore[arg-type]


def _run(index: int, *vehicles: VehicleOutcome, held: bool = True) -> RunResult:
    verdicts = (("expect[0] no_crash (all)", held, "ok" if held else "EMERGENCY at 7.1 s"),)
    faults = (f"unplug radio 1 at {5 + index}.00 s",)
    return RunResult(index, run_seed(40, index), faults, verdicts, vehicles or (_vehicle(),), 20, 4)


def test_box_excursion_is_the_distance_outside_the_box() -> None:
    low, high = (-2.0, -2.0, -0.1), (2.0, 2.0, 2.0)
    assert box_excursion((0.0, 0.0, 1.0), low, high) == 0.0
    assert box_excursion((2.0, 0.0, 1.0), low, high) == 0.0
    assert box_excursion((2.3, 0.0, 2.4), low, high) == pytest.approx(0.5)


@pytest.mark.parametrize(
    ("changes", "reason"),
    [
        ({"geofence_excursion_m": FLY_AWAY_M + 0.01}, "cf1 0.31 m outside the geofence"),
        ({"grounded": False}, "cf1 ended in the air with motors off"),
        ({"motors_off": False}, "cf1 ended on the floor with motors running"),
    ],
)
def test_fly_aways(changes: dict[str, object], reason: str) -> None:
    assert _vehicle(**changes).fly_away() == reason
    assert _vehicle(geofence_excursion_m=FLY_AWAY_M).fly_away() is None


def test_a_run_passes_only_with_every_expectation_and_no_fly_away() -> None:
    assert _run(0).passed
    assert not _run(0, held=False).passed
    assert not _run(0, _vehicle(grounded=False)).passed
    failed = RunResult(0, 40, (), (), (), 0.0, 1.0, error="x.yaml: no such file")
    assert not failed.passed
    assert failed.problems() == ("x.yaml: no such file",)


def test_the_replay_command_is_one_line_that_parses_back() -> None:
    command = replay_command("my flights/c.yaml", 47, ["control.profile=tuned"])
    assert shlex.split(command) == [
        "swarmctl",
        "campaign",
        "my flights/c.yaml",
        "--runs",
        "1",
        "--seed",
        "47",
        "--set",
        "control.profile=tuned",
    ]


def test_summary_gives_rates_worst_cases_and_the_failed_runs() -> None:
    results = [
        _run(2, _vehicle("cf1", touchdown_speed_mps=3.1), _vehicle("cf2"), held=False),
        _run(0, _vehicle("cf1", max_tracking_error_m=0.2)),
        _run(1, _vehicle("cf3", geofence_excursion_m=0.4)),
        _run(3),
    ]
    summary = summary_json(
        results, script="c.yaml", settings=[], planned=5, interrupted=True, wall_s=9.0
    )
    json.dumps(summary)  # plain JSON types only
    assert (summary["runs"], summary["planned"], summary["passed"]) == (4, 5, 2)
    assert summary["fly_aways"] == 1
    assert summary["expectations"] == {"expect[0] no_crash (all)": 0.75}
    worst = summary["worst"]
    assert worst["max_tracking_error_m"] == {"value": 0.2, "vehicle": "cf1", "run": 0, "seed": 40}
    assert worst["geofence_excursion_m"]["seed"] == 41
    assert worst["touchdown_speed_mps"]["value"] == 3.1
    assert [f["seed"] for f in summary["failed"]] == [41, 42]
    first = summary["failed"][0]
    assert first["faults"] == ["unplug radio 1 at 6.00 s"]
    assert first["command"] == "swarmctl campaign c.yaml --runs 1 --seed 41"
    assert first["problems"] == ["fly-away: cf3 0.40 m outside the geofence"]
    assert [r["seed"] for r in summary["results"]] == [40, 41, 42, 43]
    assert summary["lockstep_factor_per_worker"] == 5.0
    text = "\n".join(summary_lines(summary))
    assert "(interrupted: 4 of 5 runs)" in text
    assert "75.0%  expect[0] no_crash (all)" in text
    assert "replay: swarmctl campaign c.yaml --runs 1 --seed 42" in text
