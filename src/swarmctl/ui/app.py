"""The terminal UI: the one owner of the terminal (design.md lesson 13).

A full-screen prompt_toolkit ``Application`` shows the live view (rich renderables from
``ui.views``, fitted to the terminal by ``ui.live_screen`` and handed over as prompt_toolkit
fragments by ``ui.fragments``) with the newest log lines under it, redraws about
``refresh_hz`` times a second from the newest snapshot (newest wins: a slow terminal skips
snapshots, it never queues them), and turns single key presses into ``Command`` objects on a
queue through the pure ``commands.parse_key``. It never calls the station: the CLI hands it a
snapshot source and a command queue, and an event that says when the station is done.

Log lines never tear the view: while the UI runs, root-logger stream handlers that wrote to the
terminal are replaced by a handler that keeps the lines for the log pane, and ``sys.stdout`` /
``sys.stderr`` write into the same pane; everything is restored on exit, and the last view and
the newest log lines are printed to the terminal so the outcome stays on screen. (Printing
above a non-full-screen view scrolled the terminal under prompt_toolkit's renderer and left
stale fragments of earlier frames on screen.)
"""

from __future__ import annotations

import asyncio
import io
import logging
import sys
from collections import deque
from contextlib import contextmanager
from typing import TYPE_CHECKING

from prompt_toolkit.application import Application, get_app
from prompt_toolkit.application.current import create_app_session
from prompt_toolkit.key_binding import KeyBindings
from prompt_toolkit.layout import Layout, Window
from prompt_toolkit.layout.controls import FormattedTextControl

from swarmctl.commands import parse_key
from swarmctl.ui.live_screen import LiveView
from swarmctl.ui.log_limit import RepeatFilter
from swarmctl.ui.pager import PAGE_KEYS

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator

    from prompt_toolkit.formatted_text import StyleAndTextTuples
    from prompt_toolkit.input import Input
    from prompt_toolkit.key_binding import KeyPressEvent
    from prompt_toolkit.output import Output

    from swarmctl.commands import Command
    from swarmctl.ui.swarm_summary import SwarmLayout
    from swarmctl.ui.views import SnapshotSource, ViewThresholds

__all__ = ["KEY_BINDINGS", "LiveView", "redraw_wait", "run_ui"]

#: prompt_toolkit key → the key name ``parse_key`` understands. Letters in both cases (caps
#: lock must not disable the keys). Ctrl-C is a key press in raw mode: it goes to
#: ``on_interrupt`` (the CLI's signal rule, exactly as a SIGINT from outside), or without one
#: asks to quit like ``q``. A SIGINT from outside is left to whoever handles it on the loop.
KEY_BINDINGS: tuple[tuple[str, str], ...] = (
    *((letter, letter) for letter in "tlqfa"),
    *((letter.upper(), letter) for letter in "tlqfa"),
    *((digit, digit) for digit in "123456789"),
    (" ", "space"),
    ("up", "up"),
    ("down", "down"),
    ("left", "left"),
    ("right", "right"),
    ("pageup", "pageup"),
    ("pagedown", "pagedown"),
    ("c-i", "tab"),
    ("s-tab", "s-tab"),
    ("c-c", "q"),
)


class _CommandForwarder:
    """Puts commands on the queue in key order, never dropping one when the queue is full."""

    def __init__(self, commands: asyncio.Queue[Command]) -> None:
        self._commands = commands
        self._backlog: deque[Command] = deque()

    def send(self, command: Command) -> None:
        if not self._backlog and not self._commands.full():
            self._commands.put_nowait(command)
            return
        self._backlog.append(command)
        if len(self._backlog) == 1:
            get_app().create_background_task(self._drain())

    async def _drain(self) -> None:
        while self._backlog:
            await self._commands.put(self._backlog[0])
            self._backlog.popleft()


def _key_bindings(
    forwarder: _CommandForwarder, on_interrupt: Callable[[], None] | None, view: LiveView
) -> KeyBindings:
    bindings = KeyBindings()
    for key, step in PAGE_KEYS.items():
        # A view key: it turns the page here and never reaches the station.

        def turn(event: KeyPressEvent, step: int = step) -> None:
            view.turn(step)
            event.app.invalidate()

        bindings.add(key)(turn)
    for key, name in KEY_BINDINGS:

        def handler(event: KeyPressEvent, key: str = key, name: str = name) -> None:
            if key == "c-c" and on_interrupt is not None:
                on_interrupt()
                return
            command = parse_key(name)
            if command is not None:
                forwarder.send(command)

        bindings.add(key)(handler)
    return bindings


async def _exit_when_done(app: Application[None], done: asyncio.Event) -> None:
    await done.wait()
    if app.future is not None and not app.future.done():
        app.exit()


#: Most of the event loop's time the live view may take: it shares the loop with the control
#: ticks, so when a redraw costs more (a big swarm, a loaded machine) it is redrawn less often.
_UI_SHARE = 0.05
#: Drawing the screen from a rendered view costs about as much again as rendering it
#: (``tools/bench/bench_ui.py``: 4.6 ms a redraw at 49 vehicles on 120×40, 2.4 ms of it the view).
_DRAW_FACTOR = 2.0


def redraw_wait(period_s: float, render_s: float) -> float:
    """Seconds to wait before looking for news again, after a view render of ``render_s``:
    ``period_s``, or longer so that drawing stays under ``_UI_SHARE`` of the loop's time."""
    return max(period_s, render_s * _DRAW_FACTOR / _UI_SHARE)


async def _redraw_when_new(
    app: Application[None], view: LiveView, pane: _LogPane, period_s: float
) -> None:
    """Redraw when there is something new to show (a snapshot, a log line), and not too often.

    The view is rendered here, then the screen is drawn from it in a later turn of the event
    loop, so a control tick that falls due meanwhile runs between the two halves instead of
    after both. The wait before the next look grows with the render's cost (``redraw_wait``).
    """
    loop = asyncio.get_running_loop()
    logged = pane.added
    wait = period_s
    while True:
        await asyncio.sleep(wait)
        size = app.output.get_size()
        renders = view.renders
        started = loop.time()
        view.fragments(size.columns, size.rows)
        wait = redraw_wait(period_s, loop.time() - started)
        if view.renders != renders or pane.added != logged:
            logged = pane.added
            await asyncio.sleep(0)
            app.invalidate()


#: Log lines kept for the pane (the newest that fit are shown).
_LOG_LINES = 200
#: Log lines printed after the UI closes, under the final view.
_LOG_LINES_AFTER_EXIT = 12


class _LogPane(logging.Handler):
    """Keeps the newest log lines (and stray prints) for the pane under the view."""

    def __init__(self) -> None:
        super().__init__()
        self.lines: deque[str] = deque(maxlen=_LOG_LINES)
        self.added = 0
        """Lines added so far: the redraw task redraws when this moved."""
        self.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
        self.addFilter(RepeatFilter())  # a repeated line once, then a count: no flood

    def emit(self, record: logging.LogRecord) -> None:
        self.add(self.format(record))

    def add(self, text: str) -> None:
        lines = [line for line in text.splitlines() if line.strip()]
        self.lines.extend(lines)
        self.added += len(lines)

    def tail(self, count: int) -> list[str]:
        """The newest ``count`` lines, oldest first."""
        if count <= 0:
            return []
        return list(self.lines)[-count:]


class _PaneWriter(io.TextIOBase):
    """A text stream whose complete lines go to the log pane (stands in for stdout/stderr)."""

    def __init__(self, pane: _LogPane) -> None:
        super().__init__()
        self._pane = pane
        self._partial = ""

    def writable(self) -> bool:
        return True

    def write(self, text: str) -> int:
        lines = (self._partial + text).split("\n")
        self._partial = lines.pop()
        for line in lines:
            self._pane.add(line)
        return len(text)

    def flush(self) -> None:
        if self._partial:
            self._pane.add(self._partial)
            self._partial = ""


@contextmanager
def _logs_in_the_pane(pane: _LogPane) -> Iterator[None]:
    """Route terminal log handlers and prints into the pane while the UI runs."""
    terminal_streams = [sys.stdout, sys.stderr, sys.__stdout__, sys.__stderr__]
    root = logging.getLogger()
    moved = [
        handler
        for handler in root.handlers
        if isinstance(handler, logging.StreamHandler)
        and any(handler.stream is stream for stream in terminal_streams)
    ]
    for handler in moved:
        root.removeHandler(handler)
    root.addHandler(pane)
    stdout, stderr = sys.stdout, sys.stderr
    writer = _PaneWriter(pane)
    sys.stdout = sys.stderr = writer
    try:
        yield
    finally:
        writer.flush()
        sys.stdout, sys.stderr = stdout, stderr
        root.removeHandler(pane)
        for handler in moved:
            root.addHandler(handler)


def _screen_fragments(
    view: LiveView, pane: _LogPane, columns: int, rows: int
) -> StyleAndTextTuples:
    """The view fitted to the screen, then as many of the newest log lines as fit under it."""
    fragments = view.fragments(columns, rows)
    room = rows - (sum(text.count("\n") for _, text, *_ in fragments) + 1) - 1
    lines = [line[:columns] for line in pane.tail(room)]
    if not lines:
        return fragments
    return [*fragments, ("", "\n\n" + "\n".join(lines))]


async def run_ui(
    snapshots: SnapshotSource,
    commands: asyncio.Queue[Command],
    *,
    done: asyncio.Event | None = None,
    terminal_input: Input | None = None,
    terminal_output: Output | None = None,
    refresh_hz: float = 10.0,
    thresholds: ViewThresholds | None = None,
    on_interrupt: Callable[[], None] | None = None,
    layout: SwarmLayout | None = None,
) -> None:
    """Show the live view and forward keys as commands until ``done`` is set or cancelled.

    Args:
        snapshots: returns the newest snapshot (or None before the first); called on every
            redraw, so newest wins.
        commands: where key presses go, in order; the station consumes it.
        done: set by the station when it has finished (after landing on quit); the UI then
            exits. Without it the UI runs until cancelled.
        terminal_input: prompt_toolkit input (tests pass a pipe input); default the terminal.
        terminal_output: prompt_toolkit output (tests pass ``DummyOutput``); default the
            terminal.
        refresh_hz: how often to look for a new snapshot or log line to show (the screen is
            redrawn only when there is one, or on a key press or a resize); less often while a
            redraw would take more than 5 % of the event loop's time (``redraw_wait``).
        thresholds: when values turn red or yellow.
        on_interrupt: what Ctrl-C does (``fly`` passes its signal rule: the same as a SIGINT);
            without it, Ctrl-C quits like ``q``.
        layout: which dongle serves which vehicle, for the per-dongle summary lines of a big
            swarm (``SwarmLayout.from_config``); without it they sum up the whole swarm.

    The terminal is restored on every exit path, cancellation included; the last view stays
    on screen above the shell prompt.
    """
    view = LiveView(snapshots, thresholds, layout)
    pane = _LogPane()
    forwarder = _CommandForwarder(commands)

    def screen() -> StyleAndTextTuples:
        size = get_app().output.get_size()
        return _screen_fragments(view, pane, size.columns, size.rows)

    control = FormattedTextControl(screen, show_cursor=False)
    with create_app_session(input=terminal_input, output=terminal_output) as session:
        app: Application[None] = Application(
            layout=Layout(Window(control, wrap_lines=False)),
            key_bindings=_key_bindings(forwarder, on_interrupt, view),
            full_screen=True,
        )

        def watch_done() -> None:
            # Started from pre_run, when the app is running and app.exit() is allowed.
            app.create_background_task(_redraw_when_new(app, view, pane, 1.0 / refresh_hz))
            if done is not None:
                app.create_background_task(_exit_when_done(app, done))

        try:
            with _logs_in_the_pane(pane):
                # SIGINT stays with the loop's owner (``fly``'s signal rule), not prompt_toolkit.
                await app.run_async(pre_run=watch_done, handle_sigint=False)
        finally:
            # The alternate screen is gone: leave the outcome on the terminal.
            columns = session.output.get_size().columns
            final = view.text(columns)
            tail = "\n".join(pane.tail(_LOG_LINES_AFTER_EXIT))
            session.output.write_raw(final + "\n" + (tail + "\n" if tail else ""))
            session.output.flush()
