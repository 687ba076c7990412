"""Before take-off: is there room for the whole flight's log where it is going?

A flight that runs out of disk keeps flying (the sink stops recording and raises an alert), but
the operator then flies blind in the log. ``check_log_directory`` refuses such a flight before
anything starts: the directory must be writable (proved by creating and removing a probe file,
since permission bits do not tell the whole story: read-only mounts, root, ACLs) and must have
the free space a whole flight needs, estimated as

    TICK_ROW_BYTES × rate × vehicles × longest flight, but at least MIN_FREE_BYTES.

``TICK_ROW_BYTES`` is measured: a hovering vehicle's tick row is about 270 bytes; 320 leaves room
for longer numbers (far positions, large PID terms). The longest flight is ``--duration`` or the
script's ``duration_s`` when given, else ``logging.longest_flight_s`` of the configuration.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from swarmctl.errors import ConfigError

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = ["MIN_FREE_BYTES", "TICK_ROW_BYTES", "LogBudget", "check_log_directory"]

#: Bytes of one tick row, with headroom (a hovering vehicle's row is about 270 bytes).
TICK_ROW_BYTES = 320
#: Never fly with less free space than this, however short the flight.
MIN_FREE_BYTES = 50 * 1024 * 1024


@dataclass(frozen=True, slots=True)
class LogBudget:
    """What one flight will write: the inputs of the estimate, kept for the message."""

    vehicles: int
    rate_hz: float
    duration_s: float
    """The longest the flight may last."""
    duration_from: str
    """Where ``duration_s`` came from (``--duration``, ``logging.longest_flight_s`` …)."""

    @property
    def needed_bytes(self) -> int:
        """The estimate, floored at :data:`MIN_FREE_BYTES`."""
        estimate = TICK_ROW_BYTES * self.rate_hz * self.vehicles * self.duration_s
        return max(MIN_FREE_BYTES, int(estimate))


def _free_bytes(path: Path) -> int:
    return shutil.disk_usage(path).free


def check_log_directory(
    directory: str | os.PathLike[str],
    budget: LogBudget,
    *,
    free_bytes: Callable[[Path], int] = _free_bytes,
) -> Path:
    """Create the log directory if needed; refuse it when it is not writable or too full.

    ``free_bytes`` reports the free space of a directory (``shutil.disk_usage``; tests inject
    a full disk). Returns the directory.

    Raises:
        ConfigError: one line naming the directory and what is wrong with it.
    """
    folder = Path(directory)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        descriptor, probe = tempfile.mkstemp(prefix=".swarmctl-probe-", dir=folder)
        os.close(descriptor)
        os.unlink(probe)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ConfigError(f"log directory {folder} is not writable: {reason}") from exc
    try:
        free = free_bytes(folder)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ConfigError(f"log directory {folder}: cannot read its free space: {reason}") from exc
    needed = budget.needed_bytes
    if free < needed:
        raise ConfigError(
            f"log directory {folder} has {_megabytes(free)} free, a flight needs "
            f"{_megabytes(needed)} ({budget.vehicles} vehicles at {budget.rate_hz:g} Hz for "
            f"{budget.duration_s:g} s, from {budget.duration_from}); free some space, use "
            "--log-dir, or fly shorter"
        )
    return folder


def _megabytes(count: int) -> str:
    return f"{count / 1e6:.1f} MB"
