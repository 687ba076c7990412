"""``python -m swarmctl …`` as a child process, the way the CLI tests run it.

One place for how a command is started (the repository as working directory, an 80+ column
terminal without colour, the ``tests.children`` bound) and for ``swarmctl sim vrpn`` on a free
port, so that the tests of different commands cannot drift apart in how they run them.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from tests.children import CHILD_BOUND_S, reap_process

if TYPE_CHECKING:
    from collections.abc import Iterator, Mapping

__all__ = ["ENV", "FOUR", "ROOT", "STARTS", "json_bodies", "sim_vrpn", "swarmctl"]

ROOT = Path(__file__).resolve().parents[2]
FOUR = ROOT / "configs" / "four.yaml"
ENV = {**os.environ, "COLUMNS": "100", "NO_COLOR": "1"}
#: The bodies of configs/four.yaml at their start positions.
STARTS = {
    "cf1": (-0.5, -0.5, 0.0),
    "cf2": (0.5, -0.5, 0.0),
    "cf3": (-0.5, 0.5, 0.0),
    "cf4": (0.5, 0.5, 0.0),
    "hand": (0.0, -1.5, 1.0),
}
#: The first line ``swarmctl sim vrpn`` prints, live or replaying: where it listens.
_BANNER = re.compile(
    r"(simulated VRPN server|replaying \S+) on (?P<address>127\.0\.0\.1:\d+) \(classic\) "
    r"and tcp://(?P=address): "
)


def swarmctl(
    *args: str | Path, env: Mapping[str, str] = ENV, timeout: float = CHILD_BOUND_S
) -> subprocess.CompletedProcess[str]:
    """Run ``python -m swarmctl ARGS`` to its end and capture its output."""
    return subprocess.run(
        [sys.executable, "-m", "swarmctl", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=timeout,
        check=False,
    )


@contextlib.contextmanager
def sim_vrpn(*args: str) -> Iterator[tuple[subprocess.Popen[str], str]]:
    """Run ``swarmctl sim vrpn ARGS --port 0``: the process and the address it prints.

    The process is reaped on the way out, whatever happened inside.
    """
    process = subprocess.Popen(
        [sys.executable, "-m", "swarmctl", "sim", "vrpn", *args, "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        env=ENV,
    )
    try:
        assert process.stdout is not None
        banner = process.stdout.readline()  # blocks until the server is up
        match = _BANNER.match(banner)
        assert match is not None, banner + (process.stderr.read() if process.stderr else "")
        yield process, match["address"]
    finally:
        reap_process(process)


def json_bodies(stdout: str) -> dict[str, dict[str, object]]:
    """``swarmctl mocap --json`` output: each line's record by body name."""
    return {record["name"]: record for record in map(json.loads, stdout.splitlines())}
