"""Script parsing, validation messages and binding to a configuration."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from swarmctl import commands as cmd
from swarmctl.commands import StartTrajectory
from swarmctl.config import load
from swarmctl.errors import ScriptError
from swarmctl.scripts import (
    CommandStep,
    FaultStep,
    MocapFaultStep,
    bind_script,
    load_script,
    loads_script,
)

ROOT = Path(__file__).resolve().parents[2]
FOUR = str(ROOT / "configs" / "four.yaml")

SCRIPT = f"""
config: {FOUR}
duration_s: 10
seed: 9
steps:
  - {{at: 1, takeoff: all}}
  - {{at: 2, goto: [0.1, 0.2, 0.8], vehicle: cf1, yaw_deg: -30}}
  - {{at: 3, key: q}}
  - {{at: 4, mocap_dropout: cf2, duration_s: 2}}
  - {{at: 4.5, server_stop: 0.5}}
  - {{at: 5, radio_loss: cf3, percent: 30}}
  - {{at: 5, unplug: 1}}
  - {{at: 6, wind: [0.01, 0, 0]}}
  - {{at: 7, follow: on}}
  - at: 1
    hand:
      - {{after: 0, position: [0, -1.5, 1.0]}}
      - {{after: 1, position: [0, -1.5, 1.8], tilt_toward_deg: 10}}
expect:
  - {{settling_time_below: 3, vehicle: cf1, after: 2, band_m: 0.02}}
  - {{state_change: failsafe, vehicles: [cf2], from: 4, until: 4.3}}
  - {{all_landed: true}}
"""


def test_parses_every_step_kind() -> None:
    script = loads_script(SCRIPT, "x.yaml")
    kinds = [type(step) for step in script.steps]
    assert kinds.count(CommandStep) == 4
    assert kinds.count(MocapFaultStep) == 2
    assert kinds.count(FaultStep) == 3
    goto = next(s for s in script.steps if isinstance(s, CommandStep) and s.at == 2)
    assert goto.command == cmd.GoTo(0.1, 0.2, 0.8, "cf1", -30.0)
    assert script.hand[1].at == 2.0
    assert script.hand[1].tilt_toward_deg == 10
    assert script.expectations[1].value == "FAILSAFE"
    assert script.expectations[1].window == (4.0, 4.3)
    assert script.expectations[0].band_m == 0.02


def test_bind_merges_faults_and_seed() -> None:
    script = loads_script(SCRIPT, "x.yaml")
    assert script.config is not None
    config = bind_script(script, load(script.config), origin=100.0)
    assert config.sim.seed == 9
    kinds = {(f.kind, f.at_s) for f in config.sim.faults}
    assert {("uplink_loss", 105.0), ("unplug", 105.0), ("wind", 106.0)} <= kinds


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (
            "steps: [{at: 1, takeof: all}]",
            "steps[0]: unknown key `takeof` — did you mean `takeoff`?",
        ),
        ("steps: [{at: 1}]", "steps[0]: no action; give one of takeoff, land, goto"),
        ("steps: [{at: 1, takeoff: all, land: all}]", "steps[0]: `takeoff` and `land` in one"),
        ("steps: [{at: 1, land: all, vehicle: cf1}]", "steps[0]: unknown key `vehicle`; expected"),
        (
            "expect: [{no_crsh: true}]",
            "expect[0]: unknown key `no_crsh` — did you mean `no_crash`?",
        ),
        (
            "expect: [{all_landed: true, vehicel: cf1}]",
            "expect[0]: unknown key `vehicel` — did you",
        ),
        ("expect: [{vehicle: cf1}]", "expect[0]: no expectation; give one of rise_time_below"),
        (
            "expect: [{final_state: FLYING}]",
            "expect[0].final_state: unknown state `FLYING` — did you mean `LANDING`? (expected one "
            "of GROUNDED, TAKEOFF, HOVER, GOTO, FOLLOW, TRAJECTORY, LANDING, FAILSAFE, EMERGENCY)",
        ),
        ("expect: [{state_change: landng}]", "unknown state `LANDNG` — did you mean `LANDING`?"),
        ("steps: [{at: -1, land: all}]", "steps[0].at: expected a number >= 0"),
        ("steps: [{at: 99, land: all}]", "steps[0]: at 99 s is after duration_s"),
        ("steps: [{at: 1, key: z}]", "steps[0].key: 'z' is not a key of the station; keys: t, l"),
        ("steps: [{at: 1, goto: [1, 2]}]", "steps[0].goto: expected [x, y, z]"),
        ("steps: [{at: 1, mocap_dropout: cf1}]", "steps[0]: mocap_dropout needs duration_s"),
        ("steps: [{at: 1, radio_loss: cf1, percent: 130}]", "steps[0].percent: 130 %"),
        ("expect: [{all_landed: false}]", "expect[0].all_landed: expected true"),
        ("expect: [{state_change: HOVER, from: 5, until: 2}]", "expect[0]: until 2 is before"),
        ("bogus: 1", "unknown key `bogus`; expected one of description, config"),
        ("steps: [{at: 1, hand: [{after: 1, positon: [0, 0, 1]}]}]", "did you mean `position`?"),
    ],
)
def test_errors_name_the_file_and_step(body: str, message: str) -> None:
    with pytest.raises(ScriptError) as caught:
        loads_script(f"duration_s: 10\n{body}\n", "f.yaml")
    text = str(caught.value)
    assert re.match(r"f\.yaml(:2)?: ", text), text  # the line of the step, when it has a path
    assert message in text
    assert "\n" not in text


def test_errors_carry_the_line_of_their_step() -> None:
    text = "duration_s: 10\nsteps:\n  - {at: 1, land: all}\n  - at: 2\n    goto: [1, 2]\n"
    with pytest.raises(ScriptError) as caught:
        loads_script(text, "f.yaml")
    assert str(caught.value) == "f.yaml:5: steps[1].goto: expected [x, y, z], got [1, 2]"


def test_binding_errors_carry_the_line_too() -> None:
    text = "duration_s: 10\nsteps:\n  - {at: 1, land: all}\n  - {at: 2, land: cf9}\n"
    with pytest.raises(ScriptError) as caught:
        bind_script(loads_script(text, "f.yaml"), load(FOUR))
    assert str(caught.value).startswith("f.yaml:4: steps[1]: unknown vehicle 'cf9'")


def test_bind_rejects_unknown_names() -> None:
    config = load(FOUR)
    for body, message in [
        ("steps: [{at: 1, land: cf9}]", "steps[0]: unknown vehicle 'cf9'"),
        ("steps: [{at: 1, mocap_dropout: nose, duration_s: 1}]", "steps[0]: unknown body"),
        ("steps: [{at: 1, unplug: 7}]", "steps[0]: radio 7 is not declared"),
        ("expect: [{no_crash: true, vehicle: cf7}]", "expect[0]: unknown vehicle 'cf7'"),
    ]:
        with pytest.raises(ScriptError, match=message.replace("[", r"\[").replace("]", r"\]")):
            bind_script(loads_script(f"duration_s: 10\n{body}\n", "s.yaml"), config)


def test_every_shipped_flight_loads_and_binds() -> None:
    for path in sorted((ROOT / "configs" / "flights").glob("*.yaml")):
        script = load_script(path)
        assert script.config is not None
        assert script.expectations
        bind_script(script, load(script.config))


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ScriptError, match=r"missing\.yaml: no such file"):
        load_script(tmp_path / "missing.yaml")


def test_a_trajectory_step_reads_and_checks_its_csv_when_the_script_loads(tmp_path: Path) -> None:
    good = tmp_path / "line.csv"
    good.write_text("1" + ",0" * 32 + "\n", encoding="utf-8")
    script = loads_script(
        "duration_s: 10\nsteps:\n  - {at: 2, trajectory: line.csv, reverse: true, time_scale: 2}\n",
        str(tmp_path / "f.yaml"),
    )
    (step,) = script.steps
    assert isinstance(step, CommandStep)
    assert isinstance(step.command, StartTrajectory)
    assert (step.command.reversed, step.command.time_scale, step.command.relative) == (
        True,
        2.0,
        True,
    )
    (tmp_path / "bad.csv").write_text("1,0,0\n", encoding="utf-8")
    for name, problem in (("missing.csv", "missing.csv"), ("bad.csv", "bad.csv:1")):
        with pytest.raises(ScriptError, match=problem):
            loads_script(
                f"duration_s: 10\nsteps:\n  - {{at: 2, trajectory: {name}}}\n",
                str(tmp_path / "f.yaml"),
            )
