"""Configuration files and flight scripts are checked before they are parsed: a regular file of
at most 1 MB. ``/dev/zero`` used to grow the station to 1.9 GB, a fifo blocked it forever and a
5 MB file took 31 s."""

from __future__ import annotations

import os
import threading
from typing import TYPE_CHECKING

import pytest

from swarmctl.config import load
from swarmctl.config.files import MAX_FILE_BYTES
from swarmctl.errors import ConfigError, ScriptError, SwarmctlError
from swarmctl.scripts import load_script

if TYPE_CHECKING:
    from collections.abc import Callable
    from pathlib import Path

LOADERS: list[tuple[Callable[[str], object], type[SwarmctlError], str]] = [
    (load, ConfigError, "configuration file"),
    (load_script, ScriptError, "flight script"),
]
IDS = ["config", "script"]


@pytest.mark.parametrize(("loader", "error", "what"), LOADERS, ids=IDS)
def test_a_character_device_is_refused_unread(
    loader: Callable[[str], object], error: type[SwarmctlError], what: str
) -> None:
    with pytest.raises(error) as caught:
        loader("/dev/zero")
    assert str(caught.value) == f"/dev/zero: is a character device, not a {what}"


@pytest.mark.parametrize(("loader", "error", "what"), LOADERS, ids=IDS)
def test_a_fifo_is_refused_without_blocking(
    tmp_path: Path, loader: Callable[[str], object], error: type[SwarmctlError], what: str
) -> None:
    fifo = tmp_path / "config.yaml"
    os.mkfifo(fifo)
    outcome: list[BaseException] = []

    def attempt() -> None:
        try:
            loader(str(fifo))
        except BaseException as exc:  # noqa: BLE001 - handed to the test thread
            outcome.append(exc)

    worker = threading.Thread(target=attempt, daemon=True)
    worker.start()
    worker.join(timeout=30)
    if worker.is_alive():  # unblock the reader so the thread ends, then fail
        with fifo.open("w"):
            pass
        worker.join(timeout=30)
        pytest.fail("reading the fifo blocked")
    (exc,) = outcome
    assert isinstance(exc, error)
    assert str(exc) == f"{fifo}: is a fifo, not a {what}"


@pytest.mark.parametrize(("loader", "error", "what"), LOADERS, ids=IDS)
def test_a_directory_is_refused(
    tmp_path: Path, loader: Callable[[str], object], error: type[SwarmctlError], what: str
) -> None:
    with pytest.raises(error) as caught:
        loader(str(tmp_path))
    assert str(caught.value) == f"{tmp_path}: is a directory, not a {what}"


@pytest.mark.parametrize(("loader", "error", "what"), LOADERS, ids=IDS)
def test_a_file_over_1_mb_is_refused_before_parsing(
    tmp_path: Path, loader: Callable[[str], object], error: type[SwarmctlError], what: str
) -> None:
    big = tmp_path / "big.yaml"
    line = "# " + "x" * 97 + "\n"
    big.write_text(line * (MAX_FILE_BYTES // len(line) + 1))
    with pytest.raises(error) as caught:
        loader(str(big))
    assert str(caught.value) == (
        f"{big}: more than 1 MB, too big for a {what} (real ones are a few kB)"
    )


def test_a_file_of_exactly_1_mb_is_parsed(tmp_path: Path) -> None:
    path = tmp_path / "padded.yaml"
    text = "radios: [{index: 0}]\n"
    path.write_text(text + "#" * (MAX_FILE_BYTES - len(text) - 1) + "\n")
    assert path.stat().st_size == MAX_FILE_BYTES
    with pytest.raises(ConfigError, match="missing required key"):  # parsed, not refused
        load(path)


@pytest.mark.parametrize(("loader", "error", "what"), LOADERS, ids=IDS)
def test_not_utf8(
    tmp_path: Path, loader: Callable[[str], object], error: type[SwarmctlError], what: str
) -> None:
    path = tmp_path / "latin.yaml"
    path.write_bytes("description: d\xe9j\xe0 vu\n".encode("latin-1"))
    with pytest.raises(error) as caught:
        loader(str(path))
    assert str(caught.value) == f"{path}: not UTF-8 text (byte 14)"
