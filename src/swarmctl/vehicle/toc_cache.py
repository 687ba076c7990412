"""TOCs and their on-disk cache, keyed by the CRC the vehicle reports (crtp.md §7, §8).

A Crazyflie's log and param TOCs only change with its firmware, and each TOC info reply carries
a CRC of the whole table, so — as cflib does — a TOC fetched once is kept in a file and reused
whenever a vehicle reports the same CRC and count. Fetching a TOC item by item costs two or more
radio transactions per item (hundreds per vehicle); a cache hit costs none. One JSON file per
(kind, CRC) in a directory the caller chooses; a file that cannot be read or does not describe
the TOC it is named after is ignored with a logged warning and fetched again.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from swarmctl.errors import EncodeError
from swarmctl.protocol import TocItem

if TYPE_CHECKING:
    import asyncio
    from collections.abc import Iterator, Mapping, Sequence

__all__ = ["CACHE_FORMAT", "Toc", "TocCache"]

_log = logging.getLogger("swarmctl.vehicle")

#: Version of the JSON layout; a file with another version is treated as a miss.
CACHE_FORMAT = 1


@dataclass(frozen=True, slots=True)
class Toc:
    """One vehicle's log or param table of contents, by id and by ``group.name``."""

    kind: str
    """``"log"`` or ``"param"``."""
    crc: int
    items: tuple[TocItem, ...]
    _by_name: Mapping[str, TocItem] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        by_name = {item.complete_name: item for item in self.items}
        object.__setattr__(self, "_by_name", by_name)

    def __len__(self) -> int:
        return len(self.items)

    def __iter__(self) -> Iterator[TocItem]:
        return iter(self.items)

    def __contains__(self, complete_name: object) -> bool:
        return complete_name in self._by_name

    def find(self, complete_name: str) -> TocItem:
        """The item called ``group.name``.

        Raises:
            EncodeError: when the vehicle has no such entry (nothing can be sent for it).
        """
        try:
            return self._by_name[complete_name]
        except KeyError:
            raise EncodeError(
                f"{self.kind} {complete_name!r} is not in the vehicle's {self.kind} TOC"
            ) from None


def _item_from_json(entry: object) -> TocItem:
    if not (isinstance(entry, list) and len(entry) == 4):
        raise TypeError(f"expected [id, type, group, name], got {entry!r}")
    ident, type_byte, group, name = entry
    if not (isinstance(ident, int) and isinstance(type_byte, int)):
        raise TypeError(f"expected integer id and type, got {entry!r}")
    if not (isinstance(group, str) and isinstance(name, str)):
        raise TypeError(f"expected text group and name, got {entry!r}")
    item = TocItem(ident, type_byte, group, name)
    item.encode()  # a value no vehicle could have sent is corruption, not a TOC
    return item


class TocCache:
    """A directory of cached TOCs (see the module docstring); ``None`` disables caching."""

    def __init__(self, directory: str | Path | None) -> None:
        """Cache in ``directory`` (created on first store), or nowhere when None."""
        self.directory = Path(directory) if directory is not None else None
        self.hits = 0
        self.misses = 0
        self.fetching: dict[tuple[str, int], asyncio.Future[Toc | None]] = {}
        """TOCs one vehicle is downloading now, by (kind, CRC): another vehicle that reports
        the same waits for that download instead of fetching the same items again (49
        vehicles on three dongles otherwise spend 20 s on one table). None: it failed."""

    def _path(self, kind: str, crc: int) -> Path | None:
        if self.directory is None:
            return None
        return self.directory / f"{kind}-{crc:08x}.json"

    def load(self, kind: str, crc: int, count: int) -> Toc | None:
        """The cached TOC for (``kind``, ``crc``) with ``count`` items, or None on a miss."""
        path = self._path(kind, crc)
        if path is None or not path.exists():
            self.misses += 1
            return None
        try:
            document = json.loads(path.read_text(encoding="utf-8"))
            toc = self._parse(document, kind, crc, count)
        except (OSError, ValueError, TypeError, EncodeError) as exc:
            _log.warning("ignoring the TOC cache file %s (%s); fetching again", path, exc)
            self.misses += 1
            return None
        self.hits += 1
        return toc

    @staticmethod
    def _parse(document: object, kind: str, crc: int, count: int) -> Toc:
        if not isinstance(document, dict):
            raise TypeError("expected a JSON object")
        header = (document.get("format"), document.get("kind"), document.get("crc"))
        if header != (CACHE_FORMAT, kind, crc):
            raise ValueError(f"expected format {CACHE_FORMAT}, {kind}, CRC {crc:#x}, got {header}")
        entries = document.get("items")
        if not isinstance(entries, list):
            raise TypeError("expected an item list")
        items = tuple(_item_from_json(entry) for entry in entries)
        if [item.ident for item in items] != list(range(count)):
            raise ValueError(f"expected items 0..{count - 1}, got {len(items)} items")
        return Toc(kind, crc, items)

    def store(self, toc: Toc) -> None:
        """Write ``toc`` (atomically: a crash never leaves half a file behind)."""
        path = self._path(toc.kind, toc.crc)
        if path is None:
            return
        document = {
            "format": CACHE_FORMAT,
            "kind": toc.kind,
            "crc": toc.crc,
            "items": [[i.ident, i.type_byte, i.group, i.name] for i in toc.items],
        }
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            partial = path.with_suffix(".tmp")
            partial.write_text(json.dumps(document, separators=(",", ":")), encoding="utf-8")
            partial.replace(path)
        except OSError as exc:
            _log.warning("could not write the TOC cache file %s: %s", path, exc)

    def entries(self) -> Sequence[Path]:
        """The cache files present (for tests and ``--clear-cache`` style tools)."""
        if self.directory is None or not self.directory.is_dir():
            return ()
        return sorted(self.directory.glob("*.json"))
