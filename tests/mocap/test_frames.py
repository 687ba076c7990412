"""Mocap → world frames: axis maps, quaternion conjugation and the yaw sign, by hand and by
hypothesis (docs/mocap.md "Axes")."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.config.schema import MocapConfig
from swarmctl.errors import ConfigError
from swarmctl.mocap.frames import (
    IDENTITY_QUAT,
    AxisMap,
    yaw_from_quaternion,
    yaw_quaternion,
)

Y_UP = ("x", "-z", "y")  # Motive's default frame, as the config loader spells it
S45 = math.sqrt(0.5)


def _multiply(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float, float]:
    """Hamilton product of (x, y, z, w) quaternions."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def _rotate(q: tuple[float, ...], v: tuple[float, float, float]) -> tuple[float, float, float]:
    x, y, z, w = q
    rotated = _multiply(_multiply(q, (*v, 0.0)), (-x, -y, -z, w))
    return rotated[0], rotated[1], rotated[2]


def _close(a: tuple[float, ...], b: tuple[float, ...], tol: float = 1e-9) -> bool:
    return all(math.isclose(x, y, abs_tol=tol) for x, y in zip(a, b, strict=True))


ALL_PROPER_MAPS = [
    AxisMap.from_axes(tuple(s + a for s, a in zip(signs, perm, strict=True)))  # type: ignore[arg-type]
    for perm in itertools.permutations("xyz")
    for signs in itertools.product(("", "-"), repeat=3)
    if AxisMap(
        tuple("xyz".index(a) for a in perm),  # type: ignore[arg-type]
        tuple(-1.0 if s else 1.0 for s in signs),  # type: ignore[arg-type]
    ).determinant()
    > 0
]


def test_there_are_24_proper_axis_maps() -> None:
    assert len(ALL_PROPER_MAPS) == 24


def test_y_up_position_by_hand() -> None:
    # A body at world (1, 2, 3): Motive (y up, z towards the viewer) reports x=1, y=3, z=-2.
    y_up = AxisMap.from_axes(Y_UP)
    assert y_up.vector((1.0, 3.0, -2.0)) == (1.0, 2.0, 3.0)
    assert y_up.inverse().vector((1.0, 2.0, 3.0)) == (1.0, 3.0, -2.0)


def test_y_up_yaw_by_hand() -> None:
    # Turned 90° CCW seen from above = +90° about Motive's up axis (+y): q = (0, s45, 0, s45).
    y_up = AxisMap.from_axes(Y_UP)
    world = y_up.quaternion((0.0, S45, 0.0, S45))
    assert _close(world, (0.0, 0.0, S45, S45))
    assert math.degrees(yaw_from_quaternion(world)) == pytest.approx(90.0)
    # Without the mapping, 45° about mocap y would read as a pitch with no yaw at all.
    q45 = (0.0, math.sin(math.pi / 8), 0.0, math.cos(math.pi / 8))
    assert yaw_from_quaternion(q45) == pytest.approx(0.0)
    assert math.degrees(yaw_from_quaternion(y_up.quaternion(q45))) == pytest.approx(45.0)


def test_yaw_sign_is_counter_clockwise_about_z() -> None:
    half = math.radians(-30.0) / 2
    assert math.degrees(yaw_from_quaternion((0.0, 0.0, math.sin(half), math.cos(half)))) == (
        pytest.approx(-30.0)
    )
    # Body x axis after +90° yaw points along world +y: CCW seen from above.
    assert _close(_rotate(yaw_quaternion(math.pi / 2), (1.0, 0.0, 0.0)), (0.0, 1.0, 0.0))


def test_yaw_survives_roll_and_pitch() -> None:
    yaw, pitch, roll = math.radians(120.0), math.radians(20.0), math.radians(-35.0)
    q_pitch = (0.0, math.sin(pitch / 2), 0.0, math.cos(pitch / 2))
    q_roll = (math.sin(roll / 2), 0.0, 0.0, math.cos(roll / 2))
    q = _multiply(_multiply(yaw_quaternion(yaw), q_pitch), q_roll)  # z-y-x order
    assert yaw_from_quaternion(q) == pytest.approx(yaw)


def test_identity_and_zero_quaternion() -> None:
    assert yaw_from_quaternion(IDENTITY_QUAT) == 0.0
    assert yaw_from_quaternion((0.0, 0.0, 0.0, 0.0)) == 0.0
    assert AxisMap.identity().quaternion((0.1, 0.2, 0.3, 0.9)) == (0.1, 0.2, 0.3, 0.9)


def test_from_config_uses_the_axes() -> None:
    config = MocapConfig(server="h", host="h", port=3883, tcp_only=True, up_axis="y", axes=Y_UP)
    assert AxisMap.from_config(config) == AxisMap.from_axes(Y_UP)
    assert AxisMap.from_config(config).source == (0, 2, 1)
    assert AxisMap.from_config(config).sign == (1.0, -1.0, 1.0)


@pytest.mark.parametrize(
    ("axes", "message"),
    [
        (("x", "y", "-z"), "mirror"),
        (("x", "x", "z"), "each of x, y and z once"),
        (("x", "w", "z"), "is not one of"),
        (("x", "--y", "z"), "is not one of"),
    ],
)
def test_bad_axes_are_config_errors(axes: tuple[str, str, str], message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        AxisMap.from_axes(axes)


def test_plus_sign_and_case_are_accepted() -> None:
    assert AxisMap.from_axes(("+X", "-Z", "Y")) == AxisMap.from_axes(Y_UP)


vectors = st.tuples(*[st.floats(-100, 100, allow_nan=False)] * 3)
unit_quats = (
    st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 4)
    .filter(lambda q: sum(c * c for c in q) > 0.1)
    .map(lambda q: tuple(c / math.sqrt(sum(x * x for x in q)) for c in q))
)


@given(st.sampled_from(ALL_PROPER_MAPS), vectors)
def test_inverse_undoes_the_map(mapping: AxisMap, v: tuple[float, float, float]) -> None:
    assert mapping.inverse().vector(mapping.vector(v)) == v
    assert mapping.inverse().inverse() == mapping


@given(st.sampled_from(ALL_PROPER_MAPS), unit_quats, vectors)
def test_quaternion_map_is_conjugation(
    mapping: AxisMap, q: tuple[float, float, float, float], v: tuple[float, float, float]
) -> None:
    # Rotating in the mocap frame and then mapping equals mapping and rotating in the world.
    left = mapping.vector(_rotate(q, v))
    right = _rotate(mapping.quaternion(q), mapping.vector(v))
    assert _close(left, right, 1e-6)


@given(st.floats(-math.pi + 1e-9, math.pi, allow_nan=False))
def test_yaw_round_trip(yaw: float) -> None:
    assert yaw_from_quaternion(yaw_quaternion(yaw)) == pytest.approx(yaw, abs=1e-9)
