"""Suite-wide set-up: no test fails because the machine is busy.

Hypothesis gives every example a 200 ms deadline and fails a test whose data is slow to
generate: both are speed assertions, and on a loaded 2-core CI machine both fire on correct
code. The suite's profile drops them; speed is measured in ``tools/bench/``.
"""

from __future__ import annotations

from hypothesis import HealthCheck, settings

settings.register_profile("suite", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("suite")
