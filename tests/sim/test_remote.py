"""The simulated backend over a Unix socket: same answers as in process, handles cleaned up."""

from __future__ import annotations

import array
import io
import pickle
import socket
import time
from typing import TYPE_CHECKING

import pytest
import usb.core

from swarmctl.config import loads
from swarmctl.model import DataRate
from swarmctl.radio.crazyradio import Crazyradio
from swarmctl.sim.clock import ManualClock
from swarmctl.sim.radios import simulated_radios
from swarmctl.sim.remote import RemoteUsbBackend, serve_backend
from swarmctl.sim.remote.wire import WireError, read_message, write_message

if TYPE_CHECKING:
    from collections.abc import Iterator
    from pathlib import Path

    from swarmctl.sim.usb.backend import SimUsbBackend

CONFIG = """
radios: [{index: 0}]
mocap: {server: tcp://127.0.0.1:3883}
vehicles: [{name: cf1, uri: radio://0/80/2M/E7E7E7E7E7, start: [0, 0, 0]}]
"""


@pytest.fixture
def served(tmp_path: Path) -> Iterator[tuple[SimUsbBackend, Path]]:
    backend = simulated_radios(
        loads(CONFIG, "t.yaml"), lockstep=False, clock=ManualClock(), compiled=False
    ).backend
    path = tmp_path / "usb"
    with serve_backend(backend, path):
        yield backend, path


def test_the_driver_works_through_the_socket_as_in_process(
    served: tuple[SimUsbBackend, Path],
) -> None:
    backend, path = served
    remote = RemoteUsbBackend(path)
    radio = Crazyradio.open(backend=remote)
    try:
        radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
        ack = radio.send(b"\xff")
        assert ack.ack
        assert ack.payload[:2] in (b"\xf3\x01", b"\xf7\x01")  # the nRF's RSSI ack
        assert radio.info.serial == "CAFE000000"
    finally:
        radio.close()
        remote.close()
    assert backend.dongles[0].bulk_out_count >= 1  # it ran on the served backend


def test_a_usb_error_comes_back_as_the_same_usb_error(
    served: tuple[SimUsbBackend, Path],
) -> None:
    _, path = served
    remote = RemoteUsbBackend(path)
    (device,) = remote.enumerate_devices()
    handle = remote.open_device(device)
    with pytest.raises(usb.core.USBError) as caught:
        remote.claim_interface(handle, 1)  # only interface 0 exists: EINVAL
    assert caught.value.backend_error_code == -2
    with pytest.raises(usb.core.USBTimeoutError):  # nothing to read: a libusb timeout
        remote.bulk_read(handle, 0x81, 0, array.array("B", bytes(64)), 5)
    remote.close_device(handle)
    remote.close()


def test_the_handles_of_a_departed_program_are_released(
    served: tuple[SimUsbBackend, Path],
) -> None:
    _, path = served
    departed = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    departed.connect(str(path))
    write_message(departed.sendall, 999_999)  # another process
    write_message(departed.sendall, ("enumerate_devices", ()))
    _, (device,) = read_message(departed.recv_into)
    write_message(departed.sendall, ("open_device", (device,)))
    _, number = read_message(departed.recv_into)
    write_message(departed.sendall, ("claim_interface", (number, 0)))
    assert read_message(departed.recv_into) == (True, None)
    remote = RemoteUsbBackend(path)
    handle = remote.open_device(device)
    with pytest.raises(usb.core.USBError):  # still claimed: EBUSY
        remote.claim_interface(handle, 0)
    departed.close()  # the program exits without releasing anything
    deadline = time.monotonic() + 10.0
    while True:
        try:
            remote.claim_interface(handle, 0)
            break
        except usb.core.USBError:
            assert time.monotonic() < deadline, "the departed program's claim was never released"
            time.sleep(0.01)
    remote.close_device(handle)
    remote.close()


class Sneaky:
    """A class the backend socket must never build."""


def test_the_wire_builds_no_class_outside_its_allow_list() -> None:
    buffer = io.BytesIO()
    write_message(buffer.write, ("open_device", (Sneaky(),)))
    stream = io.BytesIO(buffer.getvalue())
    with pytest.raises(WireError, match="not allowed"):
        read_message(stream.readinto)
    assert pickle.loads(buffer.getvalue()[4:]).__class__ is tuple


def test_a_world_process_serves_dongles_and_vrpn_and_is_reaped(tmp_path: Path) -> None:
    import asyncio
    import os

    from swarmctl.sim.remote.process import open_world_process

    config = tmp_path / "lab.yaml"
    config.write_text(CONFIG, encoding="utf-8")
    seen: dict[str, object] = {}

    async def run() -> None:
        async with open_world_process(str(config), vrpn_port=0) as world:
            seen["pid"] = world.pid
            seen["dongles"] = len(world.backend.enumerate_devices())
            reader, writer = await asyncio.open_connection(world.vrpn_host, world.vrpn_port)
            seen["banner"] = (await reader.read(13)).decode()
            writer.close()
            await writer.wait_closed()

    asyncio.run(run())
    assert seen["dongles"] == 1
    assert seen["banner"] == "vrpn: ver. 07"
    pid = seen["pid"]
    assert isinstance(pid, int)
    with pytest.raises(ProcessLookupError):  # stopped and reaped: no such process any more
        os.kill(pid, 0)
