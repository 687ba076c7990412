"""Flight keys from a terminal on stdin while the output is plain log lines (headless mode).

``swarmctl fly … | tee flight.txt`` has no terminal on stdout, so it cannot show the live view,
but the operator's keyboard is still there on stdin: this reads it. The terminal goes into
*cbreak* mode (keys arrive one by one and are not echoed; Ctrl-C and Ctrl-\\ still raise their
signals, so the station's signal handling is the same as in any headless run) and back on exit.
Key sequences are decoded by prompt_toolkit's VT100 parser into the same key names the full
UI binds (``KEY_BINDINGS``), then into commands by the pure ``commands.parse_key``.

A background job (``swarmctl fly … &``) must never touch the terminal: reading it would stop
the process with SIGTTIN in mid-flight. So keys are read only by the foreground job, with
SIGTTIN/SIGTTOU blocked meanwhile: moved to the background later, a read fails (EIO) and the
keyboard is dropped instead of the process being stopped.
"""

from __future__ import annotations

import asyncio
import codecs
import contextlib
import os
import signal
import termios
import tty
from typing import TYPE_CHECKING

from prompt_toolkit.input.vt100_parser import Vt100Parser

from swarmctl.commands import parse_key
from swarmctl.ui.app import KEY_BINDINGS

if TYPE_CHECKING:
    from collections.abc import Iterator
    from typing import TextIO

    from prompt_toolkit.key_binding import KeyPress

    from swarmctl.commands import Command

__all__ = ["KeyDecoder", "keyboard_fd", "read_keys"]

#: prompt_toolkit key → our key name (Tab arrives as c-i); Ctrl-C is left out, it stays a
#: signal in cbreak mode.
_NAMES = {key: name for key, name in KEY_BINDINGS if key != "c-c" and not key.startswith("<")}
_JOB_CONTROL = {signal.SIGTTIN, signal.SIGTTOU}


class KeyDecoder:
    """Bytes typed on a terminal → the key names ``parse_key`` knows (others are dropped)."""

    def __init__(self) -> None:
        self._text = codecs.getincrementaldecoder("utf-8")(errors="replace")
        self._names: list[str] = []
        self._parser = Vt100Parser(self._press)

    def _press(self, press: KeyPress) -> None:
        key = press.key
        name = _NAMES.get(getattr(key, "value", key))
        if name is not None:
            self._names.append(name)

    def feed(self, data: bytes) -> list[str]:
        """The keys completed by ``data`` (an escape sequence may span two reads)."""
        self._parser.feed(self._text.decode(data))
        names, self._names = self._names, []
        return names


def keyboard_fd(stream: TextIO) -> int | None:
    """``stream``'s descriptor when it is a terminal this process may read; else None.

    None for a pipe, a file or ``/dev/null``, and for a background job of its terminal.
    """
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):
        return None
    if not os.isatty(fd):
        return None
    try:
        foreground = os.tcgetpgrp(fd) == os.getpgrp()
    except OSError:  # a terminal, but not our controlling one: no job control applies
        foreground = True
    return fd if foreground else None


@contextlib.contextmanager
def _cbreak(fd: int) -> Iterator[None]:
    old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, _JOB_CONTROL)
    try:
        saved = termios.tcgetattr(fd)
        tty.setcbreak(fd, termios.TCSANOW)
        try:
            yield
        finally:
            termios.tcsetattr(fd, termios.TCSADRAIN, saved)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)


async def read_keys(commands: asyncio.Queue[Command], fd: int, done: asyncio.Event) -> None:
    """Turn key presses on terminal ``fd`` into commands on ``commands`` until ``done``.

    The terminal is restored on every exit, cancellation included. At end of input (the
    terminal closed, or the job was moved to the background), or on a descriptor whose mode
    cannot be set, keys simply stop; the flight never ends because of the keyboard.
    """
    loop = asyncio.get_running_loop()
    decoder = KeyDecoder()

    def readable() -> None:
        try:
            data = os.read(fd, 1024)
        except OSError:  # EIO: now a background job
            data = b""
        if not data:
            loop.remove_reader(fd)
            return
        for name in decoder.feed(data):
            command = parse_key(name)
            if command is not None and not commands.full():
                commands.put_nowait(command)

    with contextlib.ExitStack() as stack:
        try:
            stack.enter_context(_cbreak(fd))
        except (termios.error, OSError):  # not a terminal after all: the flight goes on
            await done.wait()
            return
        loop.add_reader(fd, readable)
        stack.callback(loop.remove_reader, fd)
        await done.wait()
