"""The command line as a user runs it: ``python -m swarmctl …`` in a subprocess."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

from swarmctl import __version__
from tests.cli.commands import FOUR, swarmctl

if TYPE_CHECKING:
    from pathlib import Path


def test_version() -> None:
    result = swarmctl("--version")
    assert (result.returncode, result.stdout, result.stderr) == (0, f"swarmctl {__version__}\n", "")


def test_help_lists_the_config_command() -> None:
    result = swarmctl("--help")
    assert result.returncode == 0
    assert result.stdout.startswith("usage: swarmctl")
    assert "config" in result.stdout


def test_no_arguments_prints_help_and_exits_2() -> None:
    result = swarmctl()
    assert result.returncode == 2
    assert result.stdout.startswith("usage: swarmctl")
    assert result.stderr == ""


def test_unknown_subcommand() -> None:
    result = swarmctl("frobnicate")
    assert result.returncode == 2
    assert "invalid choice: 'frobnicate'" in result.stderr
    assert "Traceback" not in result.stderr


def test_config_without_action_prints_its_help() -> None:
    result = swarmctl("config")
    assert result.returncode == 2
    assert result.stdout.startswith("usage: swarmctl config")
    assert "check" in result.stdout


def test_check_a_good_file() -> None:
    result = swarmctl("config", "check", "configs/four.yaml")
    assert (result.returncode, result.stderr) == (0, "")
    lines = result.stdout.splitlines()
    assert lines[0] == "configs/four.yaml: valid — 4 vehicle(s) on 2 radio(s)"
    for name in ("cf1", "cf2", "cf3", "cf4"):
        assert any(line.startswith(f"{name} ") and "radio://" in line for line in lines)
    assert any(line.startswith("Mocap VRPN 127.0.0.1:3883, TCP only") for line in lines)
    assert "warning" not in result.stdout


def test_check_warns_about_an_over_budget_dongle_but_passes(tmp_path: Path) -> None:
    text = FOUR.read_text(encoding="utf-8")
    path = tmp_path / "crowded.yaml"
    # All four vehicles on radio 0.
    path.write_text(text.replace("radio://1/90/", "radio://0/80/"), encoding="utf-8")
    result = swarmctl("config", "check", path)
    assert result.returncode == 0
    assert "1 warning(s)" in result.stdout
    assert "warning: radio 0 (PA) is over budget" in " ".join(result.stdout.split())


@pytest.mark.parametrize(
    ("original", "broken", "problem"),
    [
        (
            "radio://1/90/2M/E7E7E7E703",
            "radio://1/130/2M/E7E7E7E703",
            "vehicles[2].uri: channel 130 is out of range 0-125",
        ),
        ("    arc: 3 ", "    arcs: 3 ", "radios[0].arcs: unknown key (did you mean 'arc'?)"),
        (
            "gesture: {body: hand,",
            "gesture: {body: cf1,",
            "flight.gesture.body: 'cf1' is the body of vehicle cf1; the gesture leader must be a "
            "separate rigid body, such as a hand",
        ),
    ],
)
def test_check_a_bad_file(tmp_path: Path, original: str, broken: str, problem: str) -> None:
    text = FOUR.read_text(encoding="utf-8")
    assert original in text
    path = tmp_path / "bad.yaml"
    text = text.replace(original, broken, 1)
    path.write_text(text, encoding="utf-8")
    line = text[: text.index(broken)].count("\n") + 1
    result = swarmctl("config", "check", path)
    assert result.returncode == 1
    assert result.stdout == ""
    assert result.stderr.splitlines() == [f"swarmctl: error: {path}:{line}: {problem}"]


def test_check_a_missing_file() -> None:
    result = swarmctl("config", "check", "configs/nope.yaml")
    assert result.returncode == 1
    assert result.stderr == "swarmctl: error: configs/nope.yaml: no such file\n"


def test_check_a_file_with_a_yaml_syntax_error(tmp_path: Path) -> None:
    path = tmp_path / "syntax.yaml"
    path.write_text("radios:\n  - index: 0\n   arc: 3\n", encoding="utf-8")
    result = swarmctl("config", "check", path)
    assert result.returncode == 1
    assert len(result.stderr.splitlines()) == 1
    assert result.stderr.startswith(f"swarmctl: error: {path}:3:4: YAML syntax error: ")
    assert "Traceback" not in result.stderr


def test_debug_shows_the_traceback() -> None:
    result = swarmctl("config", "check", "configs/nope.yaml", "--debug")
    assert result.returncode == 1
    assert "Traceback" in result.stderr
    assert "ConfigError: configs/nope.yaml: no such file" in result.stderr
