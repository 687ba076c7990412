"""``swarmctl doctor CONFIG --sim`` as a user runs it: GO on the four-vehicle lab, each ✘ from a
simulated fault, ``--json`` and ``--fix``, through ``python -m swarmctl`` in a subprocess."""

from __future__ import annotations

import json
import os
from typing import TYPE_CHECKING

import pytest

from swarmctl.cli.numba_cache import numba_cache_directory
from tests.cli.commands import FOUR, swarmctl

if TYPE_CHECKING:
    import subprocess
    from pathlib import Path


def doctor(config: Path, cache: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    """Run the doctor with its TOC cache in ``cache`` (the numba kernels stay where they are)."""
    env = {
        **os.environ,
        "XDG_CACHE_HOME": str(cache),
        "NUMBA_CACHE_DIR": str(numba_cache_directory(os.environ)),
        "COLUMNS": "100",
    }
    return swarmctl("doctor", config, "--sim", *extra, env=env)


def with_faults(tmp_path: Path, *faults: str) -> Path:
    """configs/four.yaml with ``sim.faults`` set to ``faults`` (YAML flow mappings)."""
    text = FOUR.read_text(encoding="utf-8")
    assert "  faults: []" in text
    path = tmp_path / "four-faulty.yaml"
    path.write_text(text.replace("  faults: []", f"  faults: [{', '.join(faults)}]"), "utf-8")
    return path


def failed_lines(stdout: str) -> list[tuple[str, str]]:
    """Each ✘ line with the fix line under it."""
    lines = stdout.splitlines()
    return [
        (line, lines[i + 1].strip())
        for i, line in enumerate(lines)
        if line.startswith("✘") and i + 1 < len(lines)
    ]


def test_the_four_vehicle_lab_is_go_and_the_second_run_has_a_warm_toc_cache(
    tmp_path: Path,
) -> None:
    first = doctor(FOUR, tmp_path)
    assert first.returncode == 0, first.stdout + first.stderr
    assert "TOC cache cold" in first.stdout
    assert first.stdout.splitlines()[-1].startswith("GO: ")
    second = doctor(FOUR, tmp_path)
    assert second.returncode == 0, second.stdout + second.stderr
    out = second.stdout
    for name in ("cf1", "cf2", "cf3", "cf4"):
        assert f"✔ vehicles  {name} TOC cache warm" in out
        assert f"✔ vehicles  {name} supervisor ready to fly" in out
    assert "✔ usb       radio 1: Crazyradio PA" in out
    assert "✔ mocap     body hand (gesture)" in out
    assert "✘" not in out
    assert "TOC cache cold" not in out
    # (no assertion on warnings: on a loaded machine a rate or a ping can be late, a ⚠)
    assert out.splitlines()[-1].startswith("GO: ")


def test_json_is_one_object_with_the_checks_and_the_verdict(tmp_path: Path) -> None:
    result = doctor(with_faults(tmp_path, "{kind: silent, vehicle: cf2}"), tmp_path, "--json")
    assert result.returncode == 1, result.stdout + result.stderr
    report = json.loads(result.stdout)
    assert (report["verdict"], report["go"]) == ("NO-GO", False)
    failed = [c for c in report["checks"] if c["status"] == "fail"]
    assert [(c["section"], c["detail"]) for c in failed] == [
        ("vehicles", "cf2 on radio://0/80/2M/E7E7E7E702 does not answer")
    ]
    assert failed[0]["fix"].startswith("switch cf2 on")
    assert {c["section"] for c in report["checks"]} == {"usb", "mocap", "vehicles", "radio"}


@pytest.mark.parametrize(
    ("fault", "failure", "fix"),
    [
        (
            "{kind: mocap_dropout, body: hand, duration_s: 3600}",
            "✘ mocap     body hand (gesture) is not streamed",
            "fix: name a rigid body 'hand' in the mocap software",
        ),
        (
            "{kind: mocap_up_axis, axis: y}",
            "✘ mocap     frame cf1: at (-0.50, ",
            "fix: the mocap streams y up, not z: set mocap.up_axis: y",
        ),
        (
            "{kind: silent, vehicle: cf2}",
            "✘ vehicles  cf2 on radio://0/80/2M/E7E7E7E702 does not answer",
            "fix: switch cf2 on",
        ),
        (
            "{kind: weak_battery, vehicle: cf3, voltage_v: 3.3}",
            "✘ vehicles  cf3 battery 3.",
            "fix: charge or swap cf3's battery",
        ),
        (
            "{kind: supervisor_locked, vehicle: cf4}",
            "✘ vehicles  cf4 supervisor locked: it heard an emergency stop earlier",
            "fix: power-cycle cf4 (or run 'swarmctl doctor CONFIG --fix'",
        ),
        (
            "{kind: unplug, radio: 1}",
            "✘ usb       radio 1 is not plugged in (found: 0: CAFE000000)",
            "fix: plug in the Crazyradio for radio 1",
        ),
    ],
    ids=["missing-body", "wrong-up-axis", "powered-off", "low-battery", "latched", "unplugged"],
)
def test_each_simulated_fault_is_a_failure_with_its_fix_and_no_go(
    tmp_path: Path, fault: str, failure: str, fix: str
) -> None:
    result = doctor(with_faults(tmp_path, fault), tmp_path)
    assert result.returncode == 1, result.stdout + result.stderr
    failures = failed_lines(result.stdout)
    assert any(line.startswith(failure) and hint.startswith(fix) for line, hint in failures), (
        result.stdout
    )
    assert result.stdout.splitlines()[-1].startswith("NO-GO: ")
    assert "Traceback" not in result.stderr


def test_fix_reboots_a_latched_vehicle_over_the_radio_and_it_is_go(tmp_path: Path) -> None:
    result = doctor(
        with_faults(tmp_path, "{kind: supervisor_locked, vehicle: cf4}"), tmp_path, "--fix"
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "✔ vehicles  cf4 supervisor ready to fly: was locked, rebooted over the radio" in (
        result.stdout
    )
