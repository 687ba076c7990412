"""The framing of the backend socket: length-prefixed pickles, read back through an allow-list.

A call is ``(method, args)``; an answer is ``(True, value)``, or ``(False, (text, code,
errno, timed_out))`` for the ``USBError`` the server's backend raised, so the client re-raises
what libusb would.
Unpickling accepts only the few classes a pyusb backend call moves (descriptors, device ids,
arrays, USB errors): the socket lives in a private directory, and the allow-list keeps a
stray writer from making this process build anything else.
"""

from __future__ import annotations

import io
import pickle
import struct
from typing import TYPE_CHECKING, Any

from swarmctl.errors import SwarmctlError

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = ["WireError", "read_message", "write_message"]

_LENGTH = struct.Struct("<I")
_MAX_MESSAGE = 1 << 20

#: (module, name) pairs a message may contain.
_ALLOWED = frozenset(
    {
        ("builtins", "bytes"),
        ("builtins", "tuple"),
        ("array", "array"),
        ("array", "_array_reconstructor"),
        ("swarmctl.sim.usb.backend", "_DeviceId"),
        ("swarmctl.sim.usb.descriptors", "DeviceDescriptor"),
        ("swarmctl.sim.usb.descriptors", "ConfigurationDescriptor"),
        ("swarmctl.sim.usb.descriptors", "InterfaceDescriptor"),
        ("swarmctl.sim.usb.descriptors", "EndpointDescriptor"),
    }
)


class WireError(SwarmctlError):
    """The other end of the backend socket went away."""


class _Unpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str) -> Any:
        if (module, name) not in _ALLOWED:
            raise pickle.UnpicklingError(f"backend socket: {module}.{name} is not allowed")
        return super().find_class(module, name)


def write_message(send: Callable[[bytes], None], message: object) -> None:
    """Send one message."""
    body = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    send(_LENGTH.pack(len(body)) + body)


def read_message(receive_into: Callable[[memoryview], int]) -> Any:
    """Read one message; ``receive_into`` is a socket's ``recv_into``.

    Raises:
        WireError: the peer closed the connection (or sent something unreadable).
    """
    (length,) = _LENGTH.unpack(_read_exactly(receive_into, _LENGTH.size))
    if length > _MAX_MESSAGE:
        raise WireError(f"backend socket: a {length}-byte message is too long")
    try:
        return _Unpickler(io.BytesIO(_read_exactly(receive_into, length))).load()
    except (pickle.UnpicklingError, EOFError, AttributeError, ValueError) as exc:
        raise WireError(f"backend socket: unreadable message ({exc})") from exc


def _read_exactly(receive_into: Callable[[memoryview], int], count: int) -> bytes:
    buffer = bytearray(count)
    view = memoryview(buffer)
    got = 0
    while got < count:
        n = receive_into(view[got:])
        if n == 0:
            raise WireError("backend socket: the peer closed the connection")
        got += n
    return bytes(buffer)
