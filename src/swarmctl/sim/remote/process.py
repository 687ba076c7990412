"""``fly --sim`` on the wall clock: the simulated world in a process of its own.

Real dongles do not take the station's CPU; a simulated world in the station's process does —
its dongle threads, every vehicle's firmware, the physics and the VRPN server all share the
station's GIL. ``open_world_process`` starts ``python -m swarmctl.sim.remote`` (on the other
core, as the OS schedules it), waits for it to say ``ready``, and hands back a
``RemoteUsbBackend`` and the VRPN address. On exit it closes the world's stdin (its signal to
stop) and waits for it; a world that does not stop is killed, and always reaped.
"""

from __future__ import annotations

import asyncio
import contextlib
import sys
import tempfile
from contextlib import asynccontextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from swarmctl.errors import SwarmctlError
from swarmctl.sim.remote.client import RemoteUsbBackend

if TYPE_CHECKING:
    from collections.abc import AsyncIterator

__all__ = ["WorldProcess", "open_world_process"]

_START_TIMEOUT_S = 120.0
_STOP_TIMEOUT_S = 10.0


@dataclass(frozen=True, slots=True)
class WorldProcess:
    """A running world process."""

    backend: RemoteUsbBackend
    vrpn_host: str
    vrpn_port: int
    pid: int


@asynccontextmanager
async def open_world_process(config_path: str, *, vrpn_port: int) -> AsyncIterator[WorldProcess]:
    """Run CONFIG's world in a child process until the block exits (see the module docstring).

    Raises:
        SwarmctlError: the world did not start (its own error line is in the message).
    """
    with tempfile.TemporaryDirectory(prefix="swarmctl-world-") as private:
        socket = Path(private) / "usb"
        child = await asyncio.create_subprocess_exec(
            sys.executable, "-m", "swarmctl.sim.remote", config_path, str(socket),
            "--vrpn-port", str(vrpn_port),
            stdin=asyncio.subprocess.PIPE, stdout=asyncio.subprocess.PIPE,
        )  # fmt: skip
        try:
            assert child.stdout is not None
            try:
                line = await asyncio.wait_for(child.stdout.readline(), _START_TIMEOUT_S)
            except TimeoutError as exc:
                raise SwarmctlError(
                    f"the simulated world did not start within {_START_TIMEOUT_S:.0f} s"
                ) from exc
            words = line.decode(errors="replace").split(maxsplit=1)
            if len(words) != 2 or words[0] != "ready":
                said = line.decode(errors="replace").strip() or "nothing"
                raise SwarmctlError(f"the simulated world did not start: {said}")
            host, _, port = words[1].strip().rpartition(":")
            backend = RemoteUsbBackend(socket)
            try:
                yield WorldProcess(backend, host, int(port), child.pid)
            finally:
                backend.close()
        finally:
            if child.stdin is not None:
                child.stdin.close()
            try:
                await asyncio.wait_for(child.wait(), _STOP_TIMEOUT_S)
            except TimeoutError:
                with contextlib.suppress(ProcessLookupError):
                    child.kill()
                await child.wait()
