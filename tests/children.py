"""Child processes in tests: one generous time bound, and reaping that never leaks a child.

A test that runs ``python -m swarmctl …`` waits on the child's output or exit, never on a fixed
sleep, and every wait is bounded by :data:`CHILD_BOUND_S`. That is a bound for a hang, not a
speed: a healthy child answers in 1–15 s on an idle 2-core machine, a cold numba compile adds
20–30 s (``.ci/run`` compiles the kernels before the tests, so CI does not pay it), and a
machine loaded 3× (two CPU hogs beside the suite, as ``.ci/run``'s second pass has) triples
all of it. The per-test ``timeout`` of ``pyproject.toml`` is above it, so a hung child fails
with a message saying what it was waiting for.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import subprocess

__all__ = ["CHILD_BOUND_S", "reap_process"]

CHILD_BOUND_S = 120.0


def reap_process(process: subprocess.Popen[bytes] | subprocess.Popen[str]) -> None:
    """Kill ``process`` if it still runs, wait for it and close its pipes.

    Call it from a ``finally`` (or a fixture's teardown): a child left running is killed by
    nobody, and its ``Popen`` raises a ``ResourceWarning`` (an error under this suite's
    ``filterwarnings``) in whichever later test the garbage collector happens to run.
    """
    if process.poll() is None:
        process.kill()
    process.wait()
    for pipe in (process.stdin, process.stdout, process.stderr):
        if pipe is not None:
            pipe.close()
