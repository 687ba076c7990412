"""The firmware's 32-bit "smallest three" compressed quaternion (crtp.md §4.2).

Layout of the u32, most significant bits first::

    31-30  index (0..3) of the largest component, in (x, y, z, w) order
    then   the other three components in index order, 10 bits each:
           1 sign bit + 9-bit magnitude, magnitude = round(|q_i| * sqrt(2) * 511)

The largest component is not sent; it is made positive (q and -q are the same rotation) and
rebuilt from the unit norm. Because the second-largest component of a unit quaternion is at most
1/sqrt(2), nine bits over [0, 1/sqrt(2)] give a resolution of about 1.4e-3.
"""

from __future__ import annotations

import math

from swarmctl.errors import DecodeError, EncodeError

__all__ = ["Quaternion", "compress_quaternion", "decompress_quaternion"]

#: (x, y, z, w), the order the firmware and cflib use.
Quaternion = tuple[float, float, float, float]

_MAGNITUDE_MAX = (1 << 9) - 1
_SQRT_2 = math.sqrt(2.0)


def compress_quaternion(q: Quaternion) -> int:
    """Pack a quaternion ``(x, y, z, w)`` into the firmware's u32; it is normalised first.

    Raises:
        EncodeError: for a zero-length or non-finite quaternion.
    """
    if not all(math.isfinite(c) for c in q):
        raise EncodeError(f"quaternion: expected finite components, got {q!r}")
    norm = math.sqrt(sum(c * c for c in q))
    if norm == 0.0:
        raise EncodeError("quaternion: expected a non-zero quaternion, got all zeros")
    unit = [c / norm for c in q]
    largest = 0
    for index in range(1, 4):
        if abs(unit[index]) > abs(unit[largest]):
            largest = index
    flip = unit[largest] < 0
    packed = largest
    for index in range(4):
        if index == largest:
            continue
        negative = (unit[index] < 0) != flip
        magnitude = min(_MAGNITUDE_MAX, int(_MAGNITUDE_MAX * abs(unit[index]) * _SQRT_2 + 0.5))
        packed = (packed << 10) | (int(negative) << 9) | magnitude
    return packed


def decompress_quaternion(packed: int) -> Quaternion:
    """Unpack the firmware's u32 into a unit quaternion ``(x, y, z, w)``.

    A corrupt value whose three small components already exceed unit length yields a largest
    component of 0 rather than a math error, as the result must always be finite.

    Raises:
        DecodeError: when ``packed`` is not a u32.
    """
    if not 0 <= packed <= 0xFFFF_FFFF:
        raise DecodeError(f"compressed quaternion: expected a u32, got {packed}")
    largest = packed >> 30
    components = [0.0, 0.0, 0.0, 0.0]
    rest = packed
    sum_squares = 0.0
    for index in range(3, -1, -1):
        if index == largest:
            continue
        magnitude = rest & _MAGNITUDE_MAX
        negative = (rest >> 9) & 1
        rest >>= 10
        value = magnitude / _MAGNITUDE_MAX / _SQRT_2
        components[index] = -value if negative else value
        sum_squares += value * value
    components[largest] = math.sqrt(max(0.0, 1.0 - sum_squares))
    return (components[0], components[1], components[2], components[3])
