"""Before take-off: the log directory must be writable and hold a whole flight."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

from swarmctl.errors import ConfigError
from swarmctl.recording.preflight import (
    MIN_FREE_BYTES,
    TICK_ROW_BYTES,
    LogBudget,
    check_log_directory,
)

if TYPE_CHECKING:
    from pathlib import Path

FOUR_FOR_15_MIN = LogBudget(4, 100.0, 900.0, "logging.longest_flight_s")


def test_the_estimate_is_row_size_rate_vehicles_duration() -> None:
    assert FOUR_FOR_15_MIN.needed_bytes == TICK_ROW_BYTES * 100 * 4 * 900
    assert FOUR_FOR_15_MIN.needed_bytes == 115_200_000


def test_a_short_flight_still_needs_the_floor() -> None:
    assert LogBudget(1, 100.0, 3.0, "--duration").needed_bytes == MIN_FREE_BYTES


def test_a_disk_too_full_for_the_flight_is_refused_in_one_line(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as caught:
        check_log_directory(tmp_path, FOUR_FOR_15_MIN, free_bytes=lambda _path: 12_000_000)
    assert str(caught.value) == (
        f"log directory {tmp_path} has 12.0 MB free, a flight needs 115.2 MB (4 vehicles at "
        "100 Hz for 900 s, from logging.longest_flight_s); free some space, use --log-dir, or "
        "fly shorter"
    )


def test_the_floor_applies_to_a_short_flight(tmp_path: Path) -> None:
    short = LogBudget(1, 100.0, 5.0, "--duration")
    with pytest.raises(ConfigError, match=r"has 49\.0 MB free, a flight needs 52\.4 MB"):
        check_log_directory(tmp_path, short, free_bytes=lambda _path: 49_000_000)


def test_enough_room_passes_and_leaves_no_probe_behind(tmp_path: Path) -> None:
    folder = tmp_path / "logs" / "today"
    needed = FOUR_FOR_15_MIN.needed_bytes
    assert check_log_directory(folder, FOUR_FOR_15_MIN, free_bytes=lambda _p: needed) == folder
    assert folder.is_dir()
    assert list(folder.iterdir()) == []


def test_a_directory_that_cannot_be_created_is_refused(tmp_path: Path) -> None:
    blocker = tmp_path / "logs"
    blocker.write_text("")
    with pytest.raises(ConfigError) as caught:
        check_log_directory(blocker / "x", FOUR_FOR_15_MIN, free_bytes=lambda _p: 10**12)
    assert str(caught.value) == f"log directory {blocker / 'x'} is not writable: Not a directory"


def test_a_directory_that_refuses_files_is_refused(tmp_path: Path) -> None:
    # /proc exists and is a directory, but no file can be created in it, not even by root.
    with pytest.raises(ConfigError, match=r"^log directory /proc is not writable: "):
        check_log_directory("/proc", FOUR_FOR_15_MIN, free_bytes=lambda _p: 10**12)


def test_the_real_free_space_is_read(tmp_path: Path) -> None:
    assert check_log_directory(tmp_path, LogBudget(1, 1.0, 1.0, "--duration")) == tmp_path
