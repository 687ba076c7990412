"""A pyusb backend whose every call runs on a ``BackendServer`` in another process.

Each client thread gets its own connection (a dongle's worker thread then waits only for its
own transfers, as with a local backend). Device handles are numbers the server hands out;
``USBError`` comes back as the server's backend raised it.
"""

from __future__ import annotations

import array
import os
import socket
import threading
from typing import TYPE_CHECKING, Any, NoReturn

import usb.backend
import usb.core

from swarmctl.errors import SwarmctlError
from swarmctl.sim.remote.server import FORWARDED
from swarmctl.sim.remote.wire import WireError, read_message, write_message

if TYPE_CHECKING:
    from pathlib import Path

__all__ = ["RemoteUsbBackend"]


def _raise(error: tuple[str, int, int, bool]) -> NoReturn:
    text, code, errno_value, timed_out = error
    kind = usb.core.USBTimeoutError if timed_out else usb.core.USBError
    raise kind(text, code, errno_value)


class RemoteUsbBackend(usb.backend.IBackend):  # type: ignore[misc]  # pyusb ships no types
    """The simulated dongles of a ``sim exec`` world, reached over its Unix socket."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._local = threading.local()
        self._lock = threading.Lock()
        self._open: list[socket.socket] = []
        self._call("enumerate_devices")  # fail now, with a clear error, if nothing listens

    def _connection(self) -> socket.socket:
        connection: socket.socket | None = getattr(self._local, "connection", None)
        if connection is None:
            connection = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            try:
                connection.connect(str(self.path))
            except OSError as exc:
                connection.close()
                raise SwarmctlError(f"simulated USB: cannot reach {self.path}: {exc}") from exc
            write_message(connection.sendall, os.getpid())
            self._local.connection = connection
            with self._lock:
                self._open.append(connection)
        return connection

    def close(self) -> None:
        """Close every thread's connection (the server then releases this program's handles
        once the last one goes); a later call connects again."""
        with self._lock:
            connections, self._open = self._open, []
        for connection in connections:
            connection.close()
        self._local = threading.local()

    def _call(self, method: str, *args: Any) -> Any:
        connection = self._connection()
        # Integer enums (a driver's request codes) travel as plain ints: the server's
        # unpickler builds no classes of ours beyond the descriptors.
        plain = tuple(int(a) if isinstance(a, int) and type(a) is not int else a for a in args)
        try:
            write_message(connection.sendall, (method, plain))
            ok, value = read_message(connection.recv_into)
        except (OSError, WireError) as exc:
            self._local.connection = None
            with self._lock:
                if connection in self._open:
                    self._open.remove(connection)
            connection.close()
            # What libusb says when the device is gone: the program's own error path runs.
            raise usb.core.USBError(f"simulated USB world is gone ({exc})", -4, 19) from exc
        if not ok:
            _raise(value)
        return value

    def bulk_read(
        self, dev_handle: int, ep: int, intf: int, buff: array.array[int], timeout: int
    ) -> int:
        """Bulk IN: the server fills a buffer of this length; the bytes are copied in here."""
        count, data = self._call("bulk_read", dev_handle, ep, intf, len(buff), timeout)
        buff[:count] = array.array("B", data)
        return int(count)

    def ctrl_transfer(
        self,
        dev_handle: int,
        bmRequestType: int,  # noqa: N803 - pyusb's parameter names
        bRequest: int,  # noqa: N803
        wValue: int,  # noqa: N803
        wIndex: int,  # noqa: N803
        data: array.array[int],
        timeout: int,
    ) -> int:
        """A control transfer; an IN request's answer is copied into ``data``."""
        result, filled = self._call(
            "ctrl_transfer", dev_handle, bmRequestType, bRequest, wValue, wIndex, data, timeout
        )
        if bmRequestType & 0x80:
            data[: len(filled)] = array.array("B", filled)
        return int(result)


def _forward(method: str) -> Any:
    def call(self: RemoteUsbBackend, *args: Any) -> Any:
        return self._call(method, *args)

    call.__name__ = method
    call.__doc__ = f"``{method}`` on the world's backend."
    return call


for _method in sorted(FORWARDED - {"bulk_read", "ctrl_transfer"}):
    setattr(RemoteUsbBackend, _method, _forward(_method))
