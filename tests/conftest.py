"""Suite-wide set-up: numba's compiled kernels go to the user's cache, as ``swarmctl`` does.

Without this, tests that import a kernel directly (not through the command line) would make
numba write its cache into ``src/`` next to the kernels' source. Subprocesses the tests start
(``swarmctl fly``, ``sim exec`` children) inherit the variable.
"""

from __future__ import annotations

import os

from swarmctl.cli.numba_cache import use_numba_cache

use_numba_cache(os.environ)
