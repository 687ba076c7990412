"""Serve a simulated pyusb backend on a Unix socket: one thread per connection.

Each connection is one client thread; its calls run on the real ``SimUsbBackend`` in this
process, in the connection's own thread, so a transfer sleeps here for its modelled time exactly
as it would in the client (several dongles driven from several client threads run side by side).
Device handles live here and travel as numbers. A client process says who it is (its pid) when
it connects; when its last connection closes — it exited, or crashed — the handles it opened are
closed, so the next program can claim the dongle.
"""

from __future__ import annotations

import array
import contextlib
import socket
import threading
from typing import TYPE_CHECKING, Any

import usb.core

from swarmctl.errors import SwarmctlError
from swarmctl.sim.remote.wire import WireError, read_message, write_message

if TYPE_CHECKING:
    from collections.abc import Iterator
    from pathlib import Path

    from swarmctl.sim.usb.backend import SimUsbBackend

__all__ = ["FORWARDED", "HANDLE_METHODS", "BackendServer", "serve_backend"]

#: Backend methods whose first argument is a device handle (a number on the wire).
HANDLE_METHODS = frozenset(
    {
        "close_device", "set_configuration", "get_configuration", "set_interface_altsetting",
        "claim_interface", "release_interface", "clear_halt", "reset_device",
        "is_kernel_driver_active", "detach_kernel_driver", "attach_kernel_driver",
        "bulk_write", "bulk_read", "ctrl_transfer",
    }
)  # fmt: skip
#: Every backend method a client may call.
FORWARDED = HANDLE_METHODS | {
    "enumerate_devices", "get_parent", "get_device_descriptor", "get_configuration_descriptor",
    "get_interface_descriptor", "get_endpoint_descriptor", "open_device",
}  # fmt: skip


class BackendServer:
    """A ``SimUsbBackend`` on a Unix socket (see the module docstring)."""

    def __init__(self, backend: SimUsbBackend, path: Path) -> None:
        self.backend = backend
        self.path = path
        self._lock = threading.Lock()
        self._handles: dict[int, Any] = {}
        self._owners: dict[int, set[int]] = {}
        """Client pid → the handle numbers it opened."""
        self._connections: dict[int, int] = {}
        self._next_handle = 1
        self._listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._closed = False

    def start(self) -> None:
        """Listen and accept in a daemon thread.

        Raises:
            SwarmctlError: the socket cannot be created.
        """
        try:
            self._listener.bind(str(self.path))
            self._listener.listen(64)
        except OSError as exc:
            raise SwarmctlError(f"simulated USB: cannot listen on {self.path}: {exc}") from exc
        threading.Thread(target=self._accept, name="swarmctl-usb-server", daemon=True).start()

    def close(self) -> None:
        """Stop accepting; connections end when their clients go."""
        self._closed = True
        with contextlib.suppress(OSError):
            self._listener.close()

    def _accept(self) -> None:
        while not self._closed:
            try:
                connection, _ = self._listener.accept()
            except OSError:
                return
            threading.Thread(
                target=self._serve, args=(connection,), name="swarmctl-usb-client", daemon=True
            ).start()

    def _serve(self, connection: socket.socket) -> None:
        pid = -1
        with connection:
            try:
                pid = int(read_message(connection.recv_into))
                with self._lock:
                    self._connections[pid] = self._connections.get(pid, 0) + 1
                while True:
                    method, args = read_message(connection.recv_into)
                    write_message(connection.sendall, self._call(pid, method, args))
            except (WireError, OSError, TypeError, ValueError):
                pass
            finally:
                self._disconnected(pid)

    def _disconnected(self, pid: int) -> None:
        with self._lock:
            left = self._connections.get(pid, 0) - 1
            if left > 0:
                self._connections[pid] = left
                return
            self._connections.pop(pid, None)
            orphans = [self._handles.pop(n) for n in self._owners.pop(pid, set())]
        for handle in orphans:
            self.backend.release_interface(handle, 0)
            self.backend.close_device(handle)

    def _call(self, pid: int, method: str, args: tuple[Any, ...]) -> tuple[bool, Any]:
        if method not in FORWARDED:
            return False, (f"simulated USB: no backend method {method!r}", -2, 22, False)
        number = -1
        if method in HANDLE_METHODS:
            number = args[0]
            with self._lock:
                handle = self._handles.get(number)
            if handle is None:
                return False, ("No such device (it may have been disconnected)", -4, 19, False)
            args = (handle, *args[1:])
        try:
            if method == "bulk_read":  # the client sent its buffer's length; fill a copy here
                buffer = array.array("B", bytes(args[3]))
                count = self.backend.bulk_read(args[0], args[1], args[2], buffer, args[4])
                return True, (count, bytes(buffer[:count]))
            if method == "ctrl_transfer":
                data = args[5]
                result = self.backend.ctrl_transfer(*args)
                return True, (result, bytes(data))
            result = getattr(self.backend, method)(*args)
        except usb.core.USBError as exc:
            timed_out = isinstance(exc, usb.core.USBTimeoutError)
            return False, (exc.strerror, exc.backend_error_code, exc.errno, timed_out)
        if method == "open_device":
            with self._lock:
                number = self._next_handle
                self._next_handle += 1
                self._handles[number] = result
                self._owners.setdefault(pid, set()).add(number)
            return True, number
        if method == "close_device":
            with self._lock:
                self._handles.pop(number, None)
                self._owners.get(pid, set()).discard(number)
        return True, result


@contextlib.contextmanager
def serve_backend(backend: SimUsbBackend, path: Path) -> Iterator[BackendServer]:
    """Serve ``backend`` on ``path`` until the block exits.

    Raises:
        SwarmctlError: the socket cannot be created.
    """
    server = BackendServer(backend, path)
    server.start()
    try:
        yield server
    finally:
        server.close()
