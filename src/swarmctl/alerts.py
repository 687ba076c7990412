"""Repeated alerts shown once, then counted: the rule that keeps a flood off the operator's screen.

A condition that lasts (a saturated dongle, a vehicle that keeps failing to connect) raises the
same alert again and again, usually with different numbers in it. Shown each time, it pushes
every other alert off the alerts panel, the log pane and the headless output. So the first
occurrence is shown at once; repeats within ``window_s`` of the last shown line are only
counted, and when the window is over one line sums them up — the newest text with
``(×37 in the last 10 s)`` after it. A flood that goes on gives one line per window; once it
stops, the next occurrence is shown at once again.

"The same alert" means the same level, vehicle and text once every number in the text is
blanked (:func:`repeat_key`; a name such as ``cf2`` is not a number): ``cf2 gets 82 of 98
setpoints/s`` repeats ``cf2 gets 79 of 97 setpoints/s``. Pure: time is the ``now`` argument.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from swarmctl.model import Alert

__all__ = ["REPEAT_WINDOW_S", "AlertLimiter", "RepeatLimiter", "repeat_key", "summary_text"]

#: Seconds during which repeats of a shown line are counted instead of shown.
REPEAT_WINDOW_S = 10.0

#: A number on its own; digits glued to letters are part of a name (``cf2``) and stay.
_NUMBER = re.compile(r"(?<![A-Za-z_])[-+]?\d+(?:\.\d+)?")


def repeat_key(text: str) -> str:
    """``text`` with every number blanked: what decides that two lines repeat each other."""
    return _NUMBER.sub("#", text)


def summary_text(text: str, count: int, elapsed_s: float) -> str:
    """The line that sums up ``count`` repeats: ``… (×37 in the last 10 s)``."""
    return f"{text} (×{count} in the last {max(elapsed_s, 0.0):.0f} s)"


@dataclass(slots=True)
class _Seen:
    shown_at: float
    """When a line of this key was last shown (the first one, or a summary)."""
    count: int
    """Repeats since then, not shown."""
    text: str
    """The newest repeat's text (summaries show the newest numbers)."""


class RepeatLimiter:
    """Decides, line by line, what is shown now, and which summaries are due (module doc)."""

    def __init__(self, window_s: float = REPEAT_WINDOW_S) -> None:
        if not window_s > 0.0:
            raise ValueError(f"window_s must be > 0, got {window_s}")
        self.window_s = window_s
        self._seen: dict[str, _Seen] = {}

    def offer(self, key: str, text: str, now: float) -> str | None:
        """The line to show for this occurrence at ``now``, or None when it is only counted.

        A repeat that arrives after its window has ended is shown as the summary of the
        window, itself included.
        """
        seen = self._seen.get(key)
        if seen is None or (seen.count == 0 and now - seen.shown_at >= self.window_s):
            self._seen[key] = _Seen(now, 0, text)
            return text
        if now - seen.shown_at >= self.window_s:
            line = summary_text(text, seen.count + 1, now - seen.shown_at)
            self._seen[key] = _Seen(now, 0, text)
            return line
        seen.count += 1
        seen.text = text
        return None

    def due(self, now: float, *, final: bool = False) -> list[tuple[str, str]]:
        """``(key, summary)`` of every key whose window ended at ``now`` with repeats in it.

        ``final`` sums up every key with repeats, window over or not (at the end of a run, so
        that no count is lost). Keys whose window ended without repeats are forgotten.
        """
        lines = []
        for key, seen in list(self._seen.items()):
            over = now - seen.shown_at >= self.window_s
            if seen.count and (over or final):
                lines.append((key, summary_text(seen.text, seen.count, now - seen.shown_at)))
                self._seen[key] = _Seen(now, 0, seen.text)
            elif over:
                del self._seen[key]
        return lines


def _alert_key(alert: Alert) -> str:
    return f"{alert.level}|{alert.vehicle or ''}|{repeat_key(alert.text)}"


class AlertLimiter:
    """:class:`RepeatLimiter` over ``Alert`` values: what the operator is shown of them."""

    def __init__(self, window_s: float = REPEAT_WINDOW_S) -> None:
        self._limiter = RepeatLimiter(window_s)
        self._latest: dict[str, Alert] = {}

    def offer(self, alert: Alert, key: str | None = None) -> Alert | None:
        """The alert to show now (``alert`` itself, or a summary that ends with it), or None.

        ``key`` overrides :func:`repeat_key` when the numbers in the text do tell alerts apart
        (``radio 0`` and ``radio 1``).
        """
        key = _alert_key(alert) if key is None else f"key|{key}"
        self._latest[key] = alert
        line = self._limiter.offer(key, alert.text, alert.t_s)
        if line is None:
            return None
        return alert if line == alert.text else replace(alert, text=line)

    def due(self, now: float, *, final: bool = False) -> list[Alert]:
        """Summaries due at ``now`` (see ``RepeatLimiter.due``), stamped ``now``."""
        return [
            replace(self._latest[key], t_s=now, text=text)
            for key, text in self._limiter.due(now, final=final)
        ]
