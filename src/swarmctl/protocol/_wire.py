"""Small helpers every codec shares, so that each failure message reads the same way.

Decoders call these to turn any malformed input into one ``DecodeError`` naming the record, the
expected and the actual value (design.md lesson 3); encoders wrap ``struct`` failures into
``EncodeError`` so an out-of-range field never surfaces as a bare ``struct.error``.
"""

from __future__ import annotations

import enum
import struct
from typing import Any, TypeVar

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol.ports import MAX_DATA

_E = TypeVar("_E", bound=enum.IntEnum)


def expect_length(data: bytes, expected: int, what: str) -> None:
    """Fail unless ``data`` is exactly ``expected`` bytes long.

    Raises:
        DecodeError: on any other length.
    """
    if len(data) != expected:
        raise DecodeError(f"{what}: expected {expected} bytes, got {len(data)}")


def expect_length_between(data: bytes, low: int, high: int, what: str) -> None:
    """Fail unless ``low <= len(data) <= high``.

    Raises:
        DecodeError: when the length is outside the range.
    """
    if not low <= len(data) <= high:
        raise DecodeError(f"{what}: expected {low}..{high} bytes, got {len(data)}")


def expect_byte(data: bytes, index: int, expected: int, what: str) -> None:
    """Fail unless ``data[index] == expected`` (a command or type byte).

    Raises:
        DecodeError: when the byte is missing or differs.
    """
    if len(data) <= index:
        raise DecodeError(f"{what}: expected byte {expected:#04x} at {index}, got end of data")
    if data[index] != expected:
        raise DecodeError(f"{what}: expected {expected:#04x} at {index}, got {data[index]:#04x}")


def to_enum(enum_type: type[_E], value: int, what: str) -> _E:
    """Convert a wire integer to ``enum_type``.

    Raises:
        DecodeError: when the value is not a member.
    """
    try:
        return enum_type(value)
    except ValueError:
        names = ", ".join(f"{m.value}" for m in enum_type)
        raise DecodeError(f"{what}: expected one of {names}, got {value}") from None


def unpack(layout: struct.Struct, data: bytes, what: str) -> tuple[Any, ...]:
    """Unpack ``data`` that must be exactly ``layout.size`` bytes.

    Raises:
        DecodeError: on a length mismatch.
    """
    expect_length(data, layout.size, what)
    return layout.unpack(data)


def pack(layout: struct.Struct, *values: Any, what: str) -> bytes:
    """Pack ``values``; a value that does not fit its wire type becomes ``EncodeError``.

    Raises:
        EncodeError: when a value is out of range or of the wrong type.
    """
    try:
        return layout.pack(*values)
    except (struct.error, OverflowError, TypeError) as exc:
        raise EncodeError(f"{what}: {exc} (values {values!r})") from exc


def check_payload(data: bytes, what: str, limit: int = MAX_DATA) -> bytes:
    """Return ``data`` when it fits a CRTP payload (crtp.md §2.2).

    Raises:
        EncodeError: when it is longer than ``limit``.
    """
    if len(data) > limit:
        raise EncodeError(f"{what}: payload is {len(data)} bytes, the limit is {limit}")
    return data


def check_range(value: int, low: int, high: int, what: str) -> None:
    """Fail unless ``low <= value <= high`` (for bit fields that ``struct`` cannot check).

    Raises:
        EncodeError: when the value is out of range.
    """
    if not low <= value <= high:
        raise EncodeError(f"{what}: expected {low}..{high}, got {value}")


def encode_cstrings(*texts: str, what: str) -> bytes:
    """Encode NUL-terminated Latin-1 strings, as the firmware stores TOC names (crtp.md §7).

    Raises:
        EncodeError: when a string holds a NUL or a character outside Latin-1.
    """
    out = bytearray()
    for text in texts:
        if "\0" in text:
            raise EncodeError(f"{what}: {text!r} contains a NUL character")
        try:
            out += text.encode("latin-1") + b"\0"
        except UnicodeEncodeError as exc:
            raise EncodeError(f"{what}: {text!r} is not Latin-1") from exc
    return bytes(out)


def split_cstrings(data: bytes, count: int, what: str) -> tuple[list[str], bytes]:
    """Read ``count`` NUL-terminated strings from the front of ``data``; return them and the rest.

    Raises:
        DecodeError: when fewer than ``count`` terminated strings are present.
    """
    texts: list[str] = []
    rest = data
    for index in range(count):
        end = rest.find(b"\0")
        if end < 0:
            raise DecodeError(
                f"{what}: expected {count} NUL-terminated strings, string {index} has no NUL"
            )
        texts.append(rest[:end].decode("latin-1"))
        rest = rest[end + 1 :]
    return texts, rest
