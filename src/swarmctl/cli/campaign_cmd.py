"""``swarmctl campaign SCRIPT``: fly a script many times under randomized faults, in parallel.

Run ``i`` gets the seed ``--seed + i`` (the script's ``seed``, or 1, when not given), which
fixes both the faults drawn from the script's ``randomize:`` section and the simulator's noise;
so ``swarmctl campaign SCRIPT --runs 1 --seed S`` (with the same ``--set`` settings) flies run
``S`` again alone, and the summary prints that command for every failed run. Runs are flown in
lockstep by ``--jobs`` worker processes (started with ``spawn``, each loading the numba kernels
from the shared cache once) and judged as they finish; docs/campaigns.md describes the summary.

Ctrl-C (or SIGTERM) stops handing out runs, waits for the ones in flight (seconds each), reaps
every worker and prints the summary of the runs done; the exit code is then 130. Otherwise it
is 0 when every run passed (every expectation, no fly-away) and 1 when any did not.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import sys
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from swarmctl.cli import EXIT_ERROR, EXIT_INTERRUPTED, EXIT_OK, add_common_options

if TYPE_CHECKING:
    import argparse

    from swarmctl.cli.campaign_run import RunJob
    from swarmctl.scripts.campaign import RunResult

__all__ = ["register", "run_campaign"]


def _positive_int(text: str) -> int:
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected 1 or more, got {value}")
    return value


def _seed(text: str) -> int:
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 0 <= value < 2**32:
        raise argparse.ArgumentTypeError(f"expected 0 to 2**32 - 1, got {value}")
    return value


@dataclass(frozen=True, slots=True)
class _Files:
    """The script and configuration as read once at the start, and the first run's seed."""

    script_text: str
    config_path: str
    config_text: str
    first_seed: int


def _check(args: argparse.Namespace) -> _Files:
    """Read and check the script and its configuration once, so a bad file is one line before
    any worker starts (the workers get this text, not the paths).

    Raises:
        SwarmctlError: for a script or configuration that does not load, or names in
            ``randomize`` that the configuration does not have.
    """
    from swarmctl.config import loads
    from swarmctl.config.files import read_small_text
    from swarmctl.errors import ScriptError
    from swarmctl.scripts import bind_script, loads_script

    script_text = read_small_text(args.script, "flight script", ScriptError)
    script = loads_script(script_text, args.script)
    if script.config is None:
        raise ScriptError(f"{args.script}: a campaign script must name its config (config: …)")
    config_text = read_small_text(script.config, "configuration file")
    bind_script(script, loads(config_text, script.config, args.settings))
    seed: int = args.seed if args.seed is not None else 1 if script.seed is None else script.seed
    return _Files(script_text, script.config, config_text, seed)


class _TerminatedError(Exception):
    """SIGTERM in the parent, treated as Ctrl-C."""


def _raise_interrupt(_signum: int, _frame: object) -> None:
    raise _TerminatedError


def _fly_all(args: argparse.Namespace, files: _Files) -> tuple[list[RunResult], bool]:
    """Fly every run on the worker pool; returns the results and whether it was interrupted."""
    from swarmctl.cli.campaign_run import RunJob, fly_run, prepare_worker
    from swarmctl.scripts.campaign import run_seed

    jobs = [
        RunJob(
            args.script,
            files.script_text,
            files.config_path,
            files.config_text,
            tuple(args.settings),
            i,
            run_seed(files.first_seed, i),
            args.log_dir,
        )
        for i in range(args.runs)
    ]
    workers = min(args.jobs, len(jobs))
    context = multiprocessing.get_context("spawn")
    results: list[RunResult] = []
    pending: set[Future[RunResult]] = set()
    submitted: dict[Future[RunResult], RunJob] = {}
    interrupted = False
    queue = list(reversed(jobs))
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    pool = ProcessPoolExecutor(workers, mp_context=context, initializer=prepare_worker)
    try:
        try:
            while queue or pending:
                while queue and len(pending) < 2 * workers:
                    job = queue.pop()
                    future = pool.submit(fly_run, job)
                    submitted[future] = job
                    pending.add(future)
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    results.append(_outcome(future, submitted[future]))
                    _progress(results[-1], len(results), len(jobs))
        except (KeyboardInterrupt, _TerminatedError):
            interrupted = True
            # A second SIGTERM (``timeout`` signals the whole group) must not cut the summary.
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
            print(
                f"swarmctl: interrupted: waiting for the {len(pending)} runs in flight",
                file=sys.stderr,
                flush=True,
            )
            for future in pending:
                future.cancel()
            try:
                results.extend(_outcome(f, submitted[f]) for f in pending if not f.cancelled())
            except KeyboardInterrupt:
                print(
                    "swarmctl: interrupted again: the runs in flight are left out",
                    file=sys.stderr,
                    flush=True,
                )
    finally:
        pool.shutdown(wait=True, cancel_futures=True)  # joins every worker process
        signal.signal(signal.SIGTERM, previous)
    return results, interrupted


def _outcome(future: Future[RunResult], job: RunJob) -> RunResult:
    """The run's result; a worker that died (killed, out of memory) becomes that run's error."""
    from swarmctl.scripts.campaign import RunResult

    try:
        return future.result()
    except BrokenProcessPool as exc:
        error = f"the worker flying this run failed: {type(exc).__name__}: {exc}"
        return RunResult(job.index, job.seed, (), (), (), 0.0, 0.0, error=error)


def _progress(result: RunResult, done: int, total: int) -> None:
    verdict = "pass" if result.passed else "FAIL"
    if result.error is not None:
        verdict = f"error: {result.error}"
    print(
        f"run {done}/{total} (seed {result.seed}): {verdict}, "
        f"{result.sim_s:.1f} s simulated in {result.wall_s:.1f} s",
        file=sys.stderr,
        flush=True,
    )


def run_campaign(args: argparse.Namespace) -> int:
    """Fly the campaign and print its summary; the exit code tells how it went.

    Raises:
        SwarmctlError: for a script or configuration that does not load.
    """
    from swarmctl.scripts.campaign import summary_json, summary_lines

    files = _check(args)
    started = time.perf_counter()
    results, interrupted = _fly_all(args, files)
    summary: dict[str, Any] = summary_json(
        results,
        script=args.script,
        settings=args.settings,
        planned=args.runs,
        interrupted=interrupted,
        wall_s=time.perf_counter() - started,
    )
    summary["jobs"] = min(args.jobs, args.runs)
    summary["first_seed"] = files.first_seed
    if args.json:
        json.dump(summary, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        for line in summary_lines(summary):
            print(line)
    if interrupted:
        return EXIT_INTERRUPTED
    return EXIT_OK if summary["passed"] == summary["runs"] else EXIT_ERROR


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``campaign`` to the top-level parser."""
    parser = subparsers.add_parser(
        "campaign",
        help="fly a script many times under randomized faults (docs/campaigns.md)",
        description=(
            "Fly SCRIPT --runs times in lockstep on --jobs worker processes, each run with its "
            "own seed and the faults drawn from the script's randomize: section, and summarise "
            "pass rates, worst cases and fly-aways, with the command that replays each failed "
            "run alone."
        ),
    )
    add_common_options(parser)
    parser.add_argument("script", metavar="SCRIPT", help="a flight script with randomize:")
    parser.add_argument(
        "--runs", type=_positive_int, default=10, metavar="N", help="how many runs (10)"
    )
    parser.add_argument(
        "--jobs",
        type=_positive_int,
        default=max(1, min(2, os.cpu_count() or 1)),
        metavar="J",
        help="worker processes (default: 2, or 1 on a one-core machine)",
    )
    parser.add_argument(
        "--seed",
        type=_seed,
        metavar="S",
        help="seed of the first run; run i gets S + i (default: the script's seed, or 1)",
    )
    parser.add_argument(
        "--set",
        dest="settings",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="change the configuration for every run, e.g. control.profile=tuned (repeatable)",
    )
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    parser.add_argument("--log-dir", metavar="DIR", help="keep each run's log in DIR/seed-S")
    parser.set_defaults(run=run_campaign)
