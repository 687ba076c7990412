"""Suite-wide set-up: the kernels' cache, and no test failing because the machine is busy or
because of how the suite was started.

numba's compiled kernels go to the user's cache, as ``swarmctl`` does. Without this, tests that
import a kernel directly (not through the command line) would make numba write its cache into
``src/`` next to the kernels' source. Subprocesses the tests start (``swarmctl fly``, ``sim
exec`` children) inherit the variable.

Hypothesis gives every example a 200 ms deadline and fails a test whose data is slow to
generate: both are speed assertions, and on a loaded 2-core CI machine both fire on correct
code. The suite's profile drops them; speed is measured in ``tools/bench/``.

A non-interactive shell starts a background job (``pytest &``) with SIGINT and SIGQUIT
ignored, and an ignored signal stays ignored in every child: a ``swarmctl`` child would then
never see the Ctrl-C a test sends it, and the test would wait for an exit that cannot come.
So the suite restores the default dispositions, which its children inherit as the default.
"""

from __future__ import annotations

import os
import signal

from hypothesis import HealthCheck, settings

from swarmctl.cli.numba_cache import use_numba_cache

use_numba_cache(os.environ)

settings.register_profile("suite", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("suite")

if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
if signal.getsignal(signal.SIGQUIT) == signal.SIG_IGN:
    signal.signal(signal.SIGQUIT, signal.SIG_DFL)
