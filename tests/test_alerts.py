"""The repeat rule on numbers: one line, then a count per window, then quiet again."""

from __future__ import annotations

import pytest

from swarmctl.alerts import AlertLimiter, RepeatLimiter, repeat_key, summary_text
from swarmctl.model import Alert

SATURATED = "radio 0 saturated: cf2 gets {} of 98 setpoints/s"


def test_numbers_do_not_make_a_line_new() -> None:
    assert repeat_key(SATURATED.format(82)) == repeat_key(SATURATED.format(79))
    assert repeat_key("radio 0 saturated") != repeat_key("radio 0 unplugged")
    assert repeat_key("late 3.5 ms, -2 dB") == "late # ms, # dB"
    assert repeat_key("cf2 gets 8") != repeat_key("cf1 gets 8")  # names keep their digits


def test_summary_text() -> None:
    assert summary_text("x", 37, 10.04) == "x (×37 in the last 10 s)"


def test_a_flood_is_one_line_then_one_summary_per_window() -> None:
    limiter = RepeatLimiter(window_s=10.0)
    shown: list[tuple[float, str]] = []
    for k in range(100):  # one occurrence every 0.25 s for 25 s
        now = 0.25 * k
        line = limiter.offer("k", f"gets {80 + k % 3}", now)
        if line is not None:
            shown.append((now, line))
        shown.extend((now, text) for _key, text in limiter.due(now))
    assert shown == [
        (0.0, "gets 80"),
        # 0.25 … 10.0: 40 repeats, the one at 10.0 included, with the newest numbers
        (10.0, "gets 81 (×40 in the last 10 s)"),
        (20.0, "gets 82 (×40 in the last 10 s)"),
    ]
    # At the end of the run the last partial window is summed up too: 20.25 … 24.75.
    assert limiter.due(24.75, final=True) == [("k", "gets 80 (×19 in the last 5 s)")]
    assert limiter.due(30.0, final=True) == []


def test_after_a_quiet_window_the_next_one_shows_at_once() -> None:
    limiter = RepeatLimiter(window_s=10.0)
    assert limiter.offer("k", "a", 0.0) == "a"
    assert limiter.offer("k", "a", 3.0) is None
    assert limiter.due(9.9) == []
    assert limiter.due(10.0) == [("k", "a (×1 in the last 10 s)")]
    assert limiter.due(20.0) == []  # the window after the summary had no repeats: forgotten
    assert limiter.offer("k", "b", 20.5) == "b"


def test_a_repeat_after_its_window_is_the_summary_when_nobody_asked_for_it() -> None:
    limiter = RepeatLimiter(window_s=10.0)
    assert limiter.offer("k", "a", 0.0) == "a"
    assert limiter.offer("k", "a", 1.0) is None
    assert limiter.offer("k", "a", 12.0) == "a (×2 in the last 12 s)"
    assert limiter.offer("k", "a", 13.0) is None


def test_different_keys_do_not_hold_each_other_back() -> None:
    limiter = RepeatLimiter(window_s=10.0)
    assert limiter.offer("a", "a", 0.0) == "a"
    assert limiter.offer("b", "b", 0.1) == "b"
    assert limiter.offer("a", "a", 0.2) is None


def test_the_window_must_be_positive() -> None:
    with pytest.raises(ValueError, match="window_s"):
        RepeatLimiter(window_s=0.0)


def test_alerts_are_keyed_by_level_vehicle_and_text() -> None:
    limiter = AlertLimiter(window_s=10.0)
    first = Alert(1.0, "warning", SATURATED.format(82))
    assert limiter.offer(first) is first
    assert limiter.offer(Alert(2.0, "warning", SATURATED.format(79))) is None
    assert limiter.offer(Alert(2.0, "error", SATURATED.format(79))) is not None
    assert limiter.offer(Alert(2.5, "warning", "battery low", "cf1")) is not None
    assert limiter.offer(Alert(2.6, "warning", "battery low", "cf2")) is not None
    assert limiter.offer(Alert(3.0, "warning", "radio 1 full"), key="radio 1") is not None
    assert limiter.offer(Alert(3.0, "warning", "radio 0 full"), key="radio 0") is not None
    assert limiter.offer(Alert(3.5, "warning", "radio 0 full"), key="radio 0") is None
    (summary,) = limiter.due(11.0)
    assert summary == Alert(11.0, "warning", f"{SATURATED.format(79)} (×1 in the last 10 s)")
    assert [a.text for a in limiter.due(13.0)] == ["radio 0 full (×1 in the last 10 s)"]


def test_the_log_filter_holds_repeats_back_and_counts_them() -> None:
    import logging

    from swarmctl.ui.log_limit import RepeatFilter

    log_filter = RepeatFilter(window_s=10.0)

    def record(created: float, value: int) -> logging.LogRecord:
        made = logging.LogRecord("swarmctl.radio", logging.WARNING, "x", 1, SATURATED, (), None)
        made.msg, made.args = "radio 0 saturated: cf2 gets %d of 98 setpoints/s", (value,)
        made.created = created
        return made

    passed = []
    for k in range(25):  # one a second
        item = record(100.0 + k, 80 + k % 5)
        if log_filter.filter(item):
            passed.append(item.getMessage())
    assert passed == [
        SATURATED.format(80),
        f"{SATURATED.format(80)} (×10 in the last 10 s)",
        f"{SATURATED.format(80)} (×10 in the last 10 s)",
    ]
