"""Read a YAML file the user names (a configuration, a flight script) without being fooled by it.

Checked before a single byte is parsed: the path must be a regular file (``/dev/zero`` once grew
the station to 1.9 GB in 15 s, a fifo blocked it forever) of at most :data:`MAX_FILE_BYTES`
(a 5 MB file took 31 s to parse; the biggest real configuration is a few kB). At most that many
bytes are read, so a file that grows while it is read cannot get past the limit either.
"""

from __future__ import annotations

import os
import stat

from swarmctl.errors import ConfigError, SwarmctlError

__all__ = ["MAX_FILE_BYTES", "read_small_text"]

#: Largest configuration or script accepted (1 MB is plenty: real ones are a few kB).
MAX_FILE_BYTES = 1_000_000

_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a fifo"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def read_small_text(
    path: str | os.PathLike[str],
    what: str,
    error: type[SwarmctlError] = ConfigError,
) -> str:
    """The UTF-8 text of a regular file of at most :data:`MAX_FILE_BYTES`.

    ``what`` names the file in messages ("configuration file", "flight script").

    Raises:
        SwarmctlError: ``error`` with one line ``<path>: <problem>``.
    """
    source = os.fspath(path)
    try:
        mode = os.stat(source).st_mode
        if not stat.S_ISREG(mode):
            kind = next((name for test, name in _KINDS if test(mode)), "not a regular file")
            raise error(f"{source}: is {kind}, not a {what}")
        with open(source, "rb") as stream:
            data = stream.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError as exc:
        raise error(f"{source}: no such file") from exc
    except OSError as exc:
        raise error(f"{source}: cannot read: {exc.strerror or exc}") from exc
    if len(data) > MAX_FILE_BYTES:
        raise error(
            f"{source}: more than {MAX_FILE_BYTES // 1_000_000} MB, too big for a {what} "
            "(real ones are a few kB)"
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{source}: not UTF-8 text (byte {exc.start})") from exc
