"""``swarmctl fly … | tee log``: stdout a pipe, stdin the operator's terminal — keys still work.

The child's stdin and stderr are the slave side of a pty that is its controlling terminal (as
in a shell), its stdout a pipe. It says in one line that it prints log lines instead of the
live view, takes ``t`` and ``q`` from the terminal, and leaves the terminal as it found it.
"""

from __future__ import annotations

import fcntl
import os
import pty
import subprocess
import termios
from typing import TYPE_CHECKING

from tests.cli.fly_process import REPO, SWARMCTL, Fly, child_env

if TYPE_CHECKING:
    from pathlib import Path


def _take_the_terminal() -> None:
    """In the child, after setsid: make stdin (the pty) the controlling terminal."""
    fcntl.ioctl(0, termios.TIOCSCTTY, 0)


def _drain(master: int) -> str:
    """Everything the child wrote to the terminal so far (without blocking)."""
    os.set_blocking(master, False)
    data = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except (BlockingIOError, OSError):
            break
        if not chunk:
            break
        data += chunk
    return data.decode(errors="replace")


def test_keys_from_the_terminal_while_stdout_is_a_pipe(tmp_path: Path) -> None:
    master, slave = pty.openpty()
    before = termios.tcgetattr(slave)
    process = subprocess.Popen(
        [*SWARMCTL, "fly", "configs/one.yaml", "--sim", "--log-dir", str(tmp_path / "logs")],
        cwd=REPO,
        env=child_env(tmp_path / "cache"),
        stdin=slave,
        stdout=subprocess.PIPE,
        stderr=slave,
        start_new_session=True,
        preexec_fn=_take_the_terminal,
    )
    fly = Fly(process)
    try:
        fly.wait_for("cf1 ready to take off", timeout_s=90.0)
        os.write(master, b"t")
        fly.wait_for("cf1 state GROUNDED -> TAKEOFF", timeout_s=60.0)
        os.write(master, b"q")  # no --duration: only the q key can end this flight with 0
        assert process.wait(60) == 0
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        assert process.stdout is not None
        process.stdout.close()
        stderr = _drain(master)
        # The session leader's exit hung the slave up; the master side shows its settings.
        after = termios.tcgetattr(master)
        os.close(master)
        os.close(slave)
    assert after[3] & termios.ECHO, "the terminal was left without echo"
    assert after == before
    notice = (
        "swarmctl: stdout is not a terminal: log lines instead of the live view; keys still work"
    )
    assert notice in stderr


def test_no_terminal_at_all_says_there_are_no_keys(tmp_path: Path) -> None:
    logs = str(tmp_path / "logs")
    result = subprocess.run(
        [*SWARMCTL, "fly", "configs/one.yaml", "--sim", "--duration", "0.5", "--log-dir", logs],
        cwd=REPO,
        env=child_env(tmp_path / "cache"),
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stderr.splitlines() if "not a terminal" in line]
    assert lines == [
        "swarmctl: stdout is not a terminal: log lines instead of the live view; stdin is not a "
        "terminal either, so no keys (end with --duration, Ctrl-C or kill)"
    ]
