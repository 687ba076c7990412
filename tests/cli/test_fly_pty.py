"""``swarmctl fly`` in a real pseudo-terminal: ``t`` takes off, ``q`` lands and exits 0.

The child's stdin/stdout/stderr are the slave side of a pty with a real window size, so the
full-screen UI runs as it would for an operator. Waiting is on the child's screen output
(``select`` on the master side) with the flight log checked whenever the screen refreshes.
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

from tests.children import CHILD_BOUND_S
from tests.cli.fly_process import REPO, child_env
from tests.station.flying import read_csv

if TYPE_CHECKING:
    from collections.abc import Callable
    from pathlib import Path


def test_t_then_q_in_a_real_terminal(tmp_path: Path) -> None:
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    logs = tmp_path / "logs"
    env = child_env(tmp_path / "cache")
    env["TERM"] = "xterm"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "swarmctl",
            "fly",
            "configs/one.yaml",
            "--sim",
            "--log-dir",
            str(logs),
        ],
        cwd=REPO,
        env=env,
        stdin=slave,
        stdout=slave,
        stderr=slave,
        start_new_session=True,
    )
    os.close(slave)
    screen = bytearray()

    def pump_until(done: Callable[[], bool], what: str, timeout_s: float = CHILD_BOUND_S) -> None:
        deadline = time.monotonic() + timeout_s
        with selectors.DefaultSelector() as selector:
            selector.register(master, selectors.EVENT_READ)
            while not done():
                left = deadline - time.monotonic()
                assert left > 0, f"timed out waiting for {what}: {sorted(set(states()))}"
                if selector.select(min(left, 1.0)):
                    try:
                        screen.extend(os.read(master, 65536))
                    except OSError:  # the child closed the terminal
                        return

    def rows() -> list[dict[str, str]]:
        ticks = [p for p in logs.glob("flight-*.csv") if not p.name.endswith(".events.csv")]
        return read_csv(ticks[0])[1] if ticks else []

    def states() -> list[str]:
        return [row["state"] for row in rows()]

    def ready() -> bool:
        """Yaw synced (so connected, telemetry flowing) and a pose in the newest row."""
        last = rows()[-1:]
        return bool(last) and last[0]["yaw_offset_deg"] != "" and last[0]["x_m"] != ""

    try:
        pump_until(ready, "the vehicle ready")
        os.write(master, b"t")
        pump_until(lambda: "TAKEOFF" in states(), "TAKEOFF (airborne) in the flight log")
        os.write(master, b"q")
        pump_until(lambda: process.poll() is not None, "the exit")
        assert process.wait(30) == 0, bytes(screen[-600:])
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        os.close(master)
    final = states()
    assert "TAKEOFF" in final
    assert final[-1] == "GROUNDED"
