"""Keys from a terminal on stdin while the output is log lines: decoding and terminal checks."""

from __future__ import annotations

import asyncio
import os
import pty
import termios

from swarmctl.commands import parse_key
from swarmctl.ui.keys import KeyDecoder, keyboard_fd, read_keys


def test_letters_digits_space_and_arrows_decode_to_the_ui_key_names() -> None:
    decoder = KeyDecoder()
    assert decoder.feed(b"tlq") == ["t", "l", "q"]
    assert decoder.feed(b"T") == ["t"]  # caps lock does not disable the keys
    assert decoder.feed(b" 3a") == ["space", "3", "a"]
    assert decoder.feed(b"\x1b[A\x1b[B\x1b[C\x1b[D") == ["up", "down", "right", "left"]
    assert decoder.feed(b"\x1b[5~\x1b[6~") == ["pageup", "pagedown"]
    assert decoder.feed(b"\t\x1b[Z") == ["tab", "s-tab"]


def test_an_escape_sequence_split_over_two_reads_is_one_key() -> None:
    decoder = KeyDecoder()
    assert decoder.feed(b"\x1b[") == []
    assert decoder.feed(b"Al") == ["up", "l"]


def test_unbound_keys_and_ctrl_c_are_not_keys_here() -> None:
    # Ctrl-C stays a signal in cbreak mode; were its byte read, it must not act as a key.
    assert KeyDecoder().feed(b"xz\x03\r\n0") == []


def test_every_decoded_name_is_a_command() -> None:
    names = KeyDecoder().feed(b"tlqfa123456789 \x1b[A\x1b[5~")
    assert all(parse_key(name) is not None for name in names)
    assert len(names) == 17


def test_only_a_terminal_gives_a_keyboard() -> None:
    read, write = os.pipe()
    with os.fdopen(read) as pipe, os.fdopen(write, "w"):
        assert keyboard_fd(pipe) is None
    master, slave = pty.openpty()
    try:
        with os.fdopen(slave, closefd=False) as terminal:
            assert keyboard_fd(terminal) == slave
    finally:
        os.close(master)
        os.close(slave)


def test_read_keys_puts_commands_in_order_and_restores_the_terminal() -> None:
    master, slave = pty.openpty()
    before = termios.tcgetattr(slave)

    async def main() -> list[str]:
        commands: asyncio.Queue[object] = asyncio.Queue()
        done = asyncio.Event()
        task = asyncio.create_task(read_keys(commands, slave, done))  # type: ignore[arg-type]
        await asyncio.sleep(0.05)
        echo_while_reading = termios.tcgetattr(slave)[3] & termios.ECHO
        os.write(master, b"t\x1b[Aq")
        got = [type(await asyncio.wait_for(commands.get(), 10.0)).__name__ for _ in range(3)]
        done.set()
        await asyncio.wait_for(task, 10.0)
        assert not echo_while_reading
        return got

    try:
        assert asyncio.run(main()) == ["Takeoff", "Nudge", "Quit"]
        assert termios.tcgetattr(slave) == before
    finally:
        os.close(master)
        os.close(slave)


def test_a_descriptor_that_is_no_terminal_only_waits_for_done() -> None:
    read, write = os.pipe()

    async def main() -> None:
        done = asyncio.Event()
        task = asyncio.create_task(read_keys(asyncio.Queue(), read, done))
        await asyncio.sleep(0)
        assert not task.done()
        done.set()
        await asyncio.wait_for(task, 10.0)

    try:
        asyncio.run(main())
    finally:
        os.close(read)
        os.close(write)
