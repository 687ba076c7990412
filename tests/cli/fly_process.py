"""Run ``swarmctl fly`` as a real subprocess and follow it through its own output.

Waiting is event-driven: ``Fly.wait_for(text)`` blocks in ``select`` on the child's unbuffered
stdout (headless log lines carry the station time) until a line contains ``text``, bounded by
``tests.children.CHILD_BOUND_S``. Scripts (``--script``, docs/scripts.md) make a headless run
take off by itself. Every child :meth:`Fly.start` started is killed and waited for after its
test, passed or failed (``tests/cli/conftest.py`` calls :func:`reap_children`), so a failing
test never leaves a process whose ``ResourceWarning`` fails some later, unrelated test.
"""

from __future__ import annotations

import os
import selectors
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from tests.children import CHILD_BOUND_S, reap_process

REPO = Path(__file__).resolve().parents[2]
SWARMCTL = (sys.executable, "-m", "swarmctl")

_started: list[Fly] = []


def hover_script(
    directory: Path, config: str = "configs/one.yaml", land_at: float | None = None
) -> Path:
    """A script that takes every vehicle off as soon as it can (and lands them at ``land_at``).

    Scripts act at fixed times, and a take-off before the vehicle is ready is refused (the
    readiness rule): on a busy machine the first attempts can come too early, so the script
    asks again every second from 3 s to 9 s. A take-off while already flying is ignored.
    """
    steps = "".join(f"  - {{at: {t}, takeoff: all}}\n" for t in range(3, 10))
    if land_at is not None:
        steps += f"  - {{at: {land_at}, land: all}}\n"
    path = directory / "hover.yaml"
    path.write_text(
        f"description: take off and hover\nconfig: {REPO / config}\nduration_s: 60\nsteps:\n{steps}"
    )
    return path


def child_env(cache: Path) -> dict[str, str]:
    """The environment of a child: unbuffered output, its own TOC cache."""
    env = dict(os.environ)
    env["PYTHONUNBUFFERED"] = "1"
    env["XDG_CACHE_HOME"] = str(cache)
    env["PYTHONPATH"] = str(REPO / "src")
    return env


@dataclass
class Fly:
    """A running ``swarmctl fly`` child process with its output collected so far."""

    process: subprocess.Popen[bytes]
    lines: list[str] = field(default_factory=list)
    _partial: bytes = b""

    @classmethod
    def start(cls, args: list[str], cwd: Path, cache: Path) -> Fly:
        process = subprocess.Popen(
            [*SWARMCTL, "fly", *args],
            cwd=cwd,
            env=child_env(cache),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
        fly = cls(process)
        _started.append(fly)
        return fly

    def wait_for(self, text: str, timeout_s: float = CHILD_BOUND_S) -> str:
        """Block until an output line contains ``text``; return that line."""
        assert self.process.stdout is not None
        deadline = time.monotonic() + timeout_s
        with selectors.DefaultSelector() as selector:
            selector.register(self.process.stdout, selectors.EVENT_READ)
            while True:
                for line in self._take_lines():
                    if text in line:
                        return line
                left = deadline - time.monotonic()
                if left <= 0 or not selector.select(left):
                    raise AssertionError(f"no {text!r} within {timeout_s} s: {self.lines[-5:]}")
                chunk = os.read(self.process.stdout.fileno(), 65536)
                if not chunk:
                    raise AssertionError(f"exited before {text!r}: {self.finish(5)}")
                self._partial += chunk

    def _take_lines(self) -> list[str]:
        *complete, self._partial = self._partial.split(b"\n")
        fresh = [line.decode(errors="replace") for line in complete]
        self.lines.extend(fresh)
        return fresh

    def finish(self, timeout_s: float = CHILD_BOUND_S) -> tuple[int, str, str]:
        """Wait for the exit; the exit code, the rest of stdout and all of stderr."""
        out, err = self.process.communicate(timeout=timeout_s)
        return self.process.returncode, out.decode(errors="replace"), err.decode(errors="replace")

    def reap(self) -> None:
        """Kill the child if it still runs, wait for it and close its pipes."""
        reap_process(self.process)


def reap_children() -> None:
    """Reap every child :meth:`Fly.start` started since the last call."""
    while _started:
        _started.pop().reap()


def station_time(line: str) -> float:
    """The station time of a headless log line ``[    7.001] …``."""
    return float(line.split("]", 1)[0].strip("[ "))
