"""A text stream over a raw binary file that only ever holds whole lines.

A write that fails part-way (disk full, ``EFBIG`` past a file-size limit, an I/O error) may
already have put some of its bytes in the file: a torn row a reader would trip over. The sink
hands :class:`LineFile` whole lines per ``write``; when the write fails, the file is truncated
back to where the last successful write ended, so the file always ends on a line boundary.
Only if that truncation fails too (the device is gone) can a torn line remain, and the reader
(report/log.py) copes with it.
"""

from __future__ import annotations

import errno
import io
from typing import TYPE_CHECKING, Protocol

from swarmctl.errors import ConfigError

if TYPE_CHECKING:
    from pathlib import Path

__all__ = ["LineFile", "RawFile", "create_line_file", "open_line_pair"]


class RawFile(Protocol):
    """The part of ``io.FileIO`` a :class:`LineFile` uses (tests inject failing ones)."""

    def write(self, data: memoryview, /) -> int | None: ...

    def truncate(self, size: int, /) -> int: ...

    def seek(self, offset: int, /) -> int: ...

    def close(self) -> None: ...


class LineFile:
    """``write(text)`` puts all of ``text`` in the file, or none of it (see the module doc)."""

    def __init__(self, raw: RawFile, *, offset: int = 0) -> None:
        """``offset``: where the file ends now (0 for a new file)."""
        self._raw = raw
        self._end = offset

    def write(self, text: str) -> int:
        """Write ``text`` (whole lines); on failure, undo the part already written.

        Raises:
            OSError: the error of the failed write (the file is back at its previous end).
        """
        data = memoryview(text.encode("utf-8"))
        done = 0
        try:
            while done < len(data):
                count = self._raw.write(data[done:])
                if not count:
                    raise OSError(errno.EIO, "the file accepted no bytes")
                done += count
        except OSError:
            self._rewind()
            raise
        self._end += done
        return len(text)

    def _rewind(self) -> None:
        try:
            self._raw.truncate(self._end)
            self._raw.seek(self._end)
        except OSError:
            pass  # the device is gone: a torn last line may remain, readers warn about it

    def flush(self) -> None:
        """Nothing to do: every write went straight to the operating system."""

    def close(self) -> None:
        """Close the raw file."""
        self._raw.close()

    @property
    def size(self) -> int:
        """Bytes of whole lines in the file."""
        return self._end


def create_line_file(path: Path) -> LineFile:
    """Create ``path`` exclusively (``FileExistsError`` when it exists) as a :class:`LineFile`.

    Raises:
        OSError: when the file exists or cannot be created.
    """
    return LineFile(io.FileIO(path, "xb"))


def open_line_pair(tick_path: Path, event_path: Path) -> tuple[LineFile, LineFile] | None:
    """Create both files of a flight exclusively; None when either name is taken.

    Raises:
        ConfigError: when the directory refuses the files for any other reason.
    """
    try:
        ticks = create_line_file(tick_path)
    except FileExistsError:
        return None
    except OSError as exc:
        raise ConfigError(f"logging.directory: cannot create {tick_path}: {exc}") from exc
    try:
        events = create_line_file(event_path)
    except OSError as exc:
        ticks.close()
        tick_path.unlink()
        if isinstance(exc, FileExistsError):
            return None
        raise ConfigError(f"logging.directory: cannot create {event_path}: {exc}") from exc
    return ticks, events
