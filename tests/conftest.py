"""Suite-wide set-up: no test fails because the machine is busy, or because of how it started.

Hypothesis gives every example a 200 ms deadline and fails a test whose data is slow to
generate: both are speed assertions, and on a loaded 2-core CI machine both fire on correct
code. The suite's profile drops them; speed is measured in ``tools/bench/``.

A non-interactive shell starts a background job (``pytest &``) with SIGINT and SIGQUIT
ignored, and an ignored signal stays ignored in every child: a ``swarmctl`` child would then
never see the Ctrl-C a test sends it, and the test would wait for an exit that cannot come.
So the suite restores the default dispositions, which its children inherit as the default.
"""

from __future__ import annotations

import signal

from hypothesis import HealthCheck, settings

settings.register_profile("suite", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("suite")

if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
if signal.getsignal(signal.SIGQUIT) == signal.SIG_IGN:
    signal.signal(signal.SIGQUIT, signal.SIG_DFL)
