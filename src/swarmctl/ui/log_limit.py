"""Repeated log lines shown once, then counted — the log pane's and headless stderr's filter.

The same rule as the operator's alerts (``swarmctl.alerts``): a line that repeats (same level,
logger and text, numbers aside) within ``window_s`` of the last one shown is held back and
counted; the first repeat after the window is shown with the count, ``… (×37 in the last
10 s)``. A logging filter cannot print on its own, so a burst that simply stops is summed up
only by its next occurrence, if any; the CSV events keep every alert regardless.
"""

from __future__ import annotations

import logging

from swarmctl.alerts import REPEAT_WINDOW_S, RepeatLimiter, repeat_key

__all__ = ["RepeatFilter"]


class RepeatFilter(logging.Filter):
    """Drops repeats of a log line within the window; the next one after it carries the count."""

    def __init__(self, window_s: float = REPEAT_WINDOW_S) -> None:
        super().__init__()
        self._limiter = RepeatLimiter(window_s)

    def filter(self, record: logging.LogRecord) -> bool:
        text = record.getMessage()
        key = f"{record.levelname}|{record.name}|{repeat_key(text)}"
        line = self._limiter.offer(key, text, record.created)
        if line is None:
            return False
        if line != text:
            record.msg, record.args = line, None
        return True
