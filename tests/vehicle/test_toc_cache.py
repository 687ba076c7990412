"""The on-disk TOC cache: round trip, misses, corruption, atomic writes."""

from __future__ import annotations

import json
import logging
from typing import TYPE_CHECKING

import pytest

from swarmctl.errors import EncodeError
from swarmctl.protocol import LogType, TocItem
from swarmctl.vehicle import Toc, TocCache

if TYPE_CHECKING:
    from pathlib import Path

_HEAD = '{"format": 1, "kind": "log", "crc": 3735928559, "items": '
ITEMS = (
    TocItem(0, LogType.FLOAT, "stabilizer", "roll"),
    TocItem(1, LogType.UINT16, "supervisor", "info"),
)


def test_a_stored_toc_loads_back_by_kind_and_crc(tmp_path: Path) -> None:
    cache = TocCache(tmp_path / "cache")
    cache.store(Toc("log", 0xDEADBEEF, ITEMS))
    loaded = cache.load("log", 0xDEADBEEF, 2)
    assert loaded == Toc("log", 0xDEADBEEF, ITEMS)
    assert loaded is not None
    assert loaded.find("supervisor.info").ident == 1
    assert cache.load("log", 0x12345678, 2) is None  # another CRC: another firmware
    assert cache.load("param", 0xDEADBEEF, 2) is None
    assert (cache.hits, cache.misses) == (1, 2)
    assert [p.name for p in cache.entries()] == ["log-deadbeef.json"]
    assert not list((tmp_path / "cache").glob("*.tmp"))  # written through a temporary file


@pytest.mark.parametrize(
    "text",
    [
        "not json",
        "[]",
        '{"format": 2, "kind": "log", "crc": 3735928559, "items": []}',
        '{"format": 1, "kind": "log", "crc": 3735928559, "items": [[0, 7, "a", "b"]]}',
        _HEAD + '[[1, 7, "a", "b"], [0, 7, "c", "d"]]}',
        _HEAD + '[[0, 7, "a"], [1, 7, "c", "d"]]}',
        _HEAD + '[[0, 999, "a", "b"], [1, 7, "c", "d"]]}',
    ],
    ids=["garbage", "list", "format", "count", "order", "short", "type"],
)
def test_a_corrupt_file_is_a_miss_with_a_warning(
    tmp_path: Path, text: str, caplog: pytest.LogCaptureFixture
) -> None:
    (tmp_path / "log-deadbeef.json").write_text(text, encoding="utf-8")
    with caplog.at_level(logging.WARNING, logger="swarmctl.vehicle"):
        assert TocCache(tmp_path).load("log", 0xDEADBEEF, 2) is None
    assert "ignoring the TOC cache file" in caplog.text


def test_no_directory_means_no_cache(tmp_path: Path) -> None:
    cache = TocCache(None)
    cache.store(Toc("log", 1, ITEMS))
    assert cache.load("log", 1, 2) is None
    assert cache.entries() == ()


def test_an_unwritable_directory_is_only_a_warning(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("", encoding="utf-8")
    with caplog.at_level(logging.WARNING, logger="swarmctl.vehicle"):
        TocCache(blocker / "cache").store(Toc("log", 1, ITEMS))
    assert "could not write" in caplog.text


def test_the_file_is_plain_json(tmp_path: Path) -> None:
    TocCache(tmp_path).store(Toc("param", 7, ITEMS))
    document = json.loads((tmp_path / "param-00000007.json").read_text(encoding="utf-8"))
    assert document == {
        "format": 1,
        "kind": "param",
        "crc": 7,
        "items": [[0, 7, "stabilizer", "roll"], [1, 2, "supervisor", "info"]],
    }


def test_unknown_names_are_an_encode_error() -> None:
    with pytest.raises(EncodeError, match=r"no\.such"):
        Toc("log", 1, ITEMS).find("no.such")
