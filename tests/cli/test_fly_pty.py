"""``swarmctl fly`` in a real pseudo-terminal: ``t`` takes off, ``q`` lands and exits 0, Ctrl-C
lands and exits 130 (the signal rule, as in headless mode).

The child's stdin/stdout/stderr are the slave side of a pty with a real window size, so the
full-screen UI runs as it would for an operator. Waiting is on the child's screen output
(``select`` on the master side) with the flight log checked whenever the screen refreshes;
the bounds are generous (a loaded 2-core machine, maybe a kernel compile), and the child is
killed and reaped even when the test fails.
"""

from __future__ import annotations

import fcntl
import os
import pty
import selectors
import struct
import subprocess
import sys
import termios
import time
from typing import TYPE_CHECKING

import pytest

from tests.children import CHILD_BOUND_S, reap_process
from tests.cli.fly_process import REPO, child_env
from tests.station.flying import read_csv

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator
    from pathlib import Path

#: Per test: start-up, a take-off and the exit, each bounded by ``CHILD_BOUND_S``.
pytestmark = pytest.mark.timeout(4 * CHILD_BOUND_S)
START_S = STEP_S = CHILD_BOUND_S


class Terminal:
    """A ``swarmctl fly configs/one.yaml --sim`` child on a pty, and its flight log."""

    def __init__(self, tmp_path: Path) -> None:
        self.logs = tmp_path / "logs"
        self.master, slave = pty.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
        env = child_env(tmp_path / "cache")
        env["TERM"] = "xterm"
        command = [sys.executable, "-m", "swarmctl", "fly", "configs/one.yaml", "--sim"]
        self.process = subprocess.Popen(
            [*command, "--log-dir", str(self.logs)],
            cwd=REPO,
            env=env,
            stdin=slave,
            stdout=slave,
            stderr=slave,
            start_new_session=True,
        )
        os.close(slave)
        self.screen = bytearray()

    def pump_until(self, done: Callable[[], bool], what: str, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        with selectors.DefaultSelector() as selector:
            selector.register(self.master, selectors.EVENT_READ)
            while not done():
                left = deadline - time.monotonic()
                assert left > 0, f"timed out waiting for {what}: {sorted(set(self.states()))}"
                if selector.select(min(left, 1.0)):
                    try:
                        self.screen.extend(os.read(self.master, 65536))
                    except OSError:  # the child closed the terminal
                        return

    def rows(self) -> list[dict[str, str]]:
        ticks = [p for p in self.logs.glob("flight-*.csv") if not p.name.endswith(".events.csv")]
        return read_csv(ticks[0])[1] if ticks else []

    def states(self) -> list[str]:
        return [row["state"] for row in self.rows()]

    def notes(self) -> list[str]:
        (events,) = self.logs.glob("flight-*.events.csv")
        return [row["text"] for row in read_csv(events)[1] if row["kind"] == "note"]

    def ready(self) -> bool:
        """Yaw synced (so connected, telemetry flowing) and a pose in the newest row."""
        last = self.rows()[-1:]
        return bool(last) and last[0]["yaw_offset_deg"] != "" and last[0]["x_m"] != ""

    def take_off(self) -> None:
        self.pump_until(self.ready, "the vehicle ready", START_S)
        os.write(self.master, b"t")
        self.pump_until(lambda: "HOVER" in self.states(), "HOVER in the flight log", STEP_S)

    def exit_code(self) -> int:
        self.pump_until(lambda: self.process.poll() is not None, "the exit", STEP_S)
        return self.process.wait(STEP_S)

    def close(self) -> None:
        reap_process(self.process)
        os.close(self.master)


@pytest.fixture
def terminal(tmp_path: Path) -> Iterator[Terminal]:
    term = Terminal(tmp_path)
    try:
        yield term
    finally:
        term.close()


def test_t_then_q_in_a_real_terminal(terminal: Terminal) -> None:
    terminal.take_off()
    os.write(terminal.master, b"q")
    assert terminal.exit_code() == 0, bytes(terminal.screen[-600:])
    final = terminal.states()
    assert "TAKEOFF" in final
    assert final[-1] == "GROUNDED"
    assert any(n.startswith("safety stop: no e-stop broadcast") for n in terminal.notes())


def test_ctrl_c_in_a_real_terminal_lands_and_exits_130(terminal: Terminal) -> None:
    terminal.take_off()
    os.write(terminal.master, b"\x03")  # raw mode: a key press, handed to the signal rule
    assert terminal.exit_code() == 130, bytes(terminal.screen[-600:])
    assert terminal.states()[-1] == "GROUNDED"
    notes = terminal.notes()
    assert "SIGINT: landing (at most 5 s)" in notes
    assert any(n.startswith("safety stop: stop setpoints acked by cf1 (1 of 1)") for n in notes)
    assert any(n.startswith("safety stop: no e-stop broadcast") for n in notes)
