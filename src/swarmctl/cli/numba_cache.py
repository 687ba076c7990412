"""Where numba keeps the compiled flight kernels: the user's cache, never the package.

numba's default puts its machine code in a ``__pycache__`` next to each kernel's source, which
is the source tree of a checkout or ``site-packages`` of an install (often read-only, and never
ours to write). ``NUMBA_CACHE_DIR`` moves it, but numba reads the variable once, when it is
first imported. So the command line sets it first thing, before any subcommand imports a
kernel; ``sim exec`` children and the test suite inherit it through the environment. A
``NUMBA_CACHE_DIR`` the user set already is kept.

Removing the directory is always safe: the next run compiles again (20–30 s) and refills it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Mapping, MutableMapping

__all__ = ["NUMBA_CACHE_VARIABLE", "numba_cache_directory", "use_numba_cache"]

#: numba's own variable for its on-disk cache.
NUMBA_CACHE_VARIABLE = "NUMBA_CACHE_DIR"


def numba_cache_directory(environ: Mapping[str, str]) -> Path:
    """``$NUMBA_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/swarmctl/numba`` (``~/.cache``).

    A relative ``XDG_CACHE_HOME`` is ignored, as the XDG base-directory rules say.
    """
    chosen = environ.get(NUMBA_CACHE_VARIABLE)
    if chosen:
        return Path(chosen)
    xdg = environ.get("XDG_CACHE_HOME", "")
    base = Path(xdg) if xdg and os.path.isabs(xdg) else Path(os.path.expanduser("~")) / ".cache"
    return base / "swarmctl" / "numba"


def use_numba_cache(environ: MutableMapping[str, str]) -> Path:
    """Point numba at :func:`numba_cache_directory` in ``environ``; return the directory.

    Must run before numba is imported to take effect in this process; child processes started
    with ``environ`` get it either way.
    """
    directory = numba_cache_directory(environ)
    environ[NUMBA_CACHE_VARIABLE] = str(directory)
    return directory
