"""Mocap frame → world frame: signed axis permutations, quaternions and yaw (pure).

A mocap system reports positions and orientations in its own frame; Motive streams y-up by
default, Vicon Tracker and ``vrpn_server`` z-up (docs/mocap.md). swarmctl's world frame is
right-handed and z-up, with yaw counter-clockwise positive about world z. The configuration
says how to get there as ``MocapConfig.axes``: for each world axis x, y, z, the signed mocap
axis it comes from, e.g. ``("x", "-z", "y")`` for Motive's y-up frame.

Because such a mapping ``M`` is a proper rotation (the loader refuses mirrors), a rigid body's
orientation maps by conjugation, ``q_world = M ⊗ q_mocap ⊗ M⁻¹``: the vector part of the
quaternion turns exactly like a position and the scalar part stays. That keeps "identity in
the mocap" meaning "level, facing world +x" — the body frame Motive gives a new rigid body is
aligned with its own world frame, so a Crazyflie set down facing mocap +x reads yaw 0.
VRPN quaternions are (x, y, z, w) (vrpn.md §9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.errors import ConfigError

if TYPE_CHECKING:
    from swarmctl.config.schema import MocapConfig
    from swarmctl.mocap.codec import Quat
    from swarmctl.model import Vec3

__all__ = [
    "IDENTITY_QUAT",
    "AxisMap",
    "yaw_from_quaternion",
    "yaw_quaternion",
]

#: The identity orientation, (x, y, z, w).
IDENTITY_QUAT: Quat = (0.0, 0.0, 0.0, 1.0)

_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


def _parse_axis(text: str) -> tuple[int, float]:
    """``"-z"`` → (2, -1.0); raises ConfigError for anything but [+-]x/y/z."""
    spelled = text.strip().lower()
    sign = -1.0 if spelled.startswith("-") else 1.0
    name = spelled.lstrip("+-")
    if name not in _AXIS_INDEX or len(spelled) - len(name) > 1:
        raise ConfigError(f"mocap axis {text!r} is not one of x, y, z, -x, -y, -z")
    return _AXIS_INDEX[name], sign


@dataclass(frozen=True, slots=True)
class AxisMap:
    """A signed axis permutation from the mocap frame to the world frame (a proper rotation).

    ``source[i]`` is the mocap axis index world axis ``i`` reads and ``sign[i]`` its sign:
    ``world[i] = sign[i] * mocap[source[i]]``. Build one with :meth:`from_axes` or
    :meth:`from_config`; :meth:`inverse` gives the world → mocap map a simulated server needs.
    """

    source: tuple[int, int, int]
    sign: tuple[float, float, float]

    @classmethod
    def from_axes(cls, axes: tuple[str, str, str]) -> AxisMap:
        """Build the map from ``MocapConfig.axes`` spelling, e.g. ``("x", "-z", "y")``.

        Raises:
            ConfigError: an axis is misspelt, used twice, or the map mirrors the world.
        """
        parsed = [_parse_axis(axis) for axis in axes]
        if len(parsed) != 3 or len({index for index, _ in parsed}) != 3:
            raise ConfigError(f"mocap axes {list(axes)} must name each of x, y and z once")
        source = (parsed[0][0], parsed[1][0], parsed[2][0])
        sign = (parsed[0][1], parsed[1][1], parsed[2][1])
        mapping = cls(source, sign)
        if mapping.determinant() < 0:
            raise ConfigError(f"mocap axes {list(axes)} mirror the world (left-handed)")
        return mapping

    @classmethod
    def from_config(cls, config: MocapConfig) -> AxisMap:
        """The map a validated :class:`MocapConfig` describes (its ``axes``).

        Raises:
            ConfigError: the axes are invalid (only for hand-built configs).
        """
        return cls.from_axes(config.axes)

    @classmethod
    def identity(cls) -> AxisMap:
        """The map of a z-up mocap system whose axes already are the world's."""
        return cls((0, 1, 2), (1.0, 1.0, 1.0))

    def determinant(self) -> float:
        """+1 for a rotation, −1 for a mirror (sign of the permutation times the signs)."""
        a, b, c = self.source
        inversions = (a > b) + (a > c) + (b > c)
        parity = -1.0 if inversions % 2 else 1.0
        return parity * self.sign[0] * self.sign[1] * self.sign[2]

    def inverse(self) -> AxisMap:
        """The world → mocap map (a signed permutation's inverse is its transpose)."""
        source = [0, 0, 0]
        sign = [1.0, 1.0, 1.0]
        for world_axis, mocap_axis in enumerate(self.source):
            source[mocap_axis] = world_axis
            sign[mocap_axis] = self.sign[world_axis]
        return AxisMap((source[0], source[1], source[2]), (sign[0], sign[1], sign[2]))

    def vector(self, v: Vec3) -> Vec3:
        """Map a position (or any vector) into the target frame."""
        (i, j, k), (si, sj, sk) = self.source, self.sign
        return (si * v[i], sj * v[j], sk * v[k])

    def quaternion(self, q: Quat) -> Quat:
        """Map an orientation (x, y, z, w) by conjugation: the vector part turns, w stays."""
        (i, j, k), (si, sj, sk) = self.source, self.sign
        return (si * q[i], sj * q[j], sk * q[k], q[3])


def yaw_from_quaternion(q: Quat) -> float:
    """Heading in radians, counter-clockwise positive about z, in (−π, π].

    This is the first angle of the z-y-x (yaw, pitch, roll) decomposition, the one the
    Crazyflie firmware and the seed's yaw sync use; it stays well defined at any roll or pitch
    short of ±90° pitch. A zero quaternion (no orientation) reads 0.
    """
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def yaw_quaternion(yaw_rad: float) -> Quat:
    """The orientation of a level body turned ``yaw_rad`` counter-clockwise about z."""
    half = 0.5 * yaw_rad
    return (0.0, 0.0, math.sin(half), math.cos(half))
