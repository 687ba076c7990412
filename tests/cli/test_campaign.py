"""``swarmctl campaign`` end to end: the shipped fault campaign, replaying a run, Ctrl-C.

The ten-run campaign is issue #16's CI check: ten runs of ``configs/campaigns/faults-4.yaml``
on two workers, no fly-away and every expectation held. It costs about a minute of CPU on each
of two cores, so ``.ci/run`` leaves this file out of its second pass beside the CPU hogs.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

from tests.children import CHILD_BOUND_S, reap_process
from tests.cli.fly_process import REPO, SWARMCTL, child_env

if TYPE_CHECKING:
    from collections.abc import Sequence

CAMPAIGN = "configs/campaigns/faults-4.yaml"
#: Ten 20 s flights on two workers: ~30 s on an idle 2-core machine, several times that on a
#: busy one. A bound for a hang only (pyproject.toml's 180 s is for single flights).
TEN_RUNS_BOUND_S = 600.0


def _campaign(cache: Path, *args: str, bound: float = CHILD_BOUND_S) -> tuple[int, Any, str]:
    process = subprocess.Popen(
        [*SWARMCTL, "campaign", CAMPAIGN, *args, "--json"],
        cwd=REPO,
        env=child_env(cache),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        out, err = process.communicate(timeout=bound)
    finally:
        reap_process(process)
    return process.returncode, json.loads(out) if out.strip() else None, err


@pytest.fixture(scope="module")
def ten_runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[int, Any, str, Path]:
    cache = tmp_path_factory.mktemp("cache")
    code, summary, err = _campaign(cache, "--runs", "10", "--jobs", "2", bound=TEN_RUNS_BOUND_S)
    return code, summary, err, cache


@pytest.mark.timeout(TEN_RUNS_BOUND_S + 60)
def test_ten_runs_of_the_shipped_campaign_keep_every_vehicle_safe(
    ten_runs: tuple[int, Any, str, Path],
) -> None:
    code, summary, err, _cache = ten_runs
    assert code == 0, err
    assert summary["runs"] == 10
    assert summary["passed"] == 10
    assert summary["fly_aways"] == 0
    assert summary["failed"] == []
    assert summary["expectations"]
    assert set(summary["expectations"].values()) == {1.0}
    assert [r["seed"] for r in summary["results"]] == list(range(1, 11))
    for key in ("max_tracking_error_m", "geofence_excursion_m", "touchdown_speed_mps"):
        worst = summary["worst"][key]
        assert set(worst) == {"value", "vehicle", "run", "seed"}
        assert worst["value"] >= 0
    assert summary["worst"]["geofence_excursion_m"]["value"] <= 0.3
    assert all(r["faults"] for r in summary["results"])  # every run drew its radio loss at least
    assert err.count("run ") >= 10


@pytest.mark.timeout(TEN_RUNS_BOUND_S + 60)
def test_runs_one_with_its_seed_replays_a_run_exactly(
    ten_runs: tuple[int, Any, str, Path],
) -> None:
    _code, summary, _err, cache = ten_runs
    original = summary["results"][7]
    code, replay, err = _campaign(cache, "--runs", "1", "--seed", str(original["seed"]))
    assert code == 0, err
    (again,) = replay["results"]
    for result in (original, again):
        result.pop("wall_s")
        result.pop("run")
    assert again == original


def _workers(pid: int) -> list[int]:
    """The worker processes of ``pid`` (multiprocessing's resource tracker, which ends when
    its parent's pipe closes, is not one of them)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                command = (entry / "cmdline").read_bytes()
            except OSError:
                continue
            if int(fields[1]) == pid and b"spawn_main" in command:
                found.append(int(entry.name))
    return found


def _running(pids: Sequence[int]) -> list[int]:
    alive = []
    for pid in pids:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            alive.append(pid)
    return alive


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads worker processes from /proc")
@pytest.mark.parametrize("whole_group", [False, True], ids=["sigint", "sigterm-to-the-group"])
def test_ctrl_c_stops_with_a_partial_summary_and_reaps_every_worker(
    tmp_path: Path, whole_group: bool
) -> None:
    """A Ctrl-C, or a SIGTERM to the whole process group as ``timeout`` sends it (the workers
    die with the parent, and a second SIGTERM arrives while the parent waits), both end with the
    partial summary."""
    process = subprocess.Popen(
        [*SWARMCTL, "campaign", CAMPAIGN, "--runs", "8", "--jobs", "1", "--json"],
        cwd=REPO,
        env=child_env(tmp_path),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=whole_group,
    )
    try:
        assert process.stderr is not None
        lines = []
        for line in process.stderr:  # bounded by the test's timeout
            lines.append(line)
            if line.startswith("run 1/8"):
                break
        else:
            pytest.fail(f"no run finished: {''.join(lines)}")
        workers = _workers(process.pid)
        assert workers, "the campaign runs its flights in worker processes"
        if whole_group:
            os.killpg(process.pid, signal.SIGTERM)
            os.kill(process.pid, signal.SIGTERM)
        else:
            os.kill(process.pid, signal.SIGINT)
        out, rest = process.communicate(timeout=CHILD_BOUND_S)
    finally:
        reap_process(process)
    assert process.returncode == 130, rest
    summary = json.loads(out)
    assert summary["interrupted"] is True
    assert 1 <= summary["runs"] < 8
    assert summary["planned"] == 8
    assert "interrupted: waiting for the" in rest
    assert _running(workers) == []


def test_a_worker_that_dies_fails_its_run_with_a_line() -> None:
    from concurrent.futures import Future
    from concurrent.futures.process import BrokenProcessPool

    from swarmctl.cli.campaign_cmd import _outcome
    from swarmctl.cli.campaign_run import RunJob

    future: Future[Any] = Future()
    future.set_exception(BrokenProcessPool("a child process terminated abruptly"))
    job = RunJob(CAMPAIGN, "", "four.yaml", "", (), index=3, seed=4)
    result = _outcome(future, job)
    assert (result.index, result.seed, result.passed) == (3, 4, False)
    assert result.problems() == (
        "the worker flying this run failed: BrokenProcessPool: a child process terminated abruptly",
    )
