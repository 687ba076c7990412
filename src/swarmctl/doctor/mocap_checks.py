"""The motion-capture rules of ``swarmctl doctor``: is the server there, and is its frame right.

Streaming: the server answers; every body the configuration names (each vehicle's, and the
gesture body when ``flight.gesture`` is set) streams, at a rate compared with
``mocap.rate_hz``, and is fresh; bodies the server sends that the configuration does not name
are listed (a misspelt name usually shows up there).

Frame sanity, for each vehicle body: before a flight every vehicle sits on the floor at its
configured ``start``, level. A body more than ``START_TOLERANCE_M`` away (horizontally), more
than ``FLOOR_TOLERANCE_M`` above or below its start height, or tilted more than
``LEVEL_TOLERANCE_DEG`` fails, with the likely cause:

- every vehicle would sit at its start if the stream were read with another up axis: the mocap
  streams that axis up, not ``mocap.up_axis`` (Motive streams y-up). A rigid body made while
  level reads level in any frame, so this is found from the positions; it cannot be found
  when the starts do not tell the axes apart (all on one line through the origin, say);
- a body whose z axis lies horizontal: the same mistake, on a body made in another frame;
- a body at another vehicle's start: the two body names are swapped. Pure.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from swarmctl.config._sections import AXES_FOR_UP
from swarmctl.doctor.results import Check, Section
from swarmctl.mocap.frames import AxisMap

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.config.schema import StationConfig, VehicleConfig
    from swarmctl.doctor.measurements import BodySample, MocapMeasurement

__all__ = [
    "FLOOR_TOLERANCE_M",
    "LEVEL_TOLERANCE_DEG",
    "RATE_FAIL_FRACTION",
    "RATE_WARN_FRACTION",
    "START_TOLERANCE_M",
    "mocap_checks",
    "streamed_up_axis",
    "tilt_deg",
]

#: How far (horizontally) a vehicle may sit from its configured start before take-off.
START_TOLERANCE_M = 0.3
#: How far above or below its start height a grounded vehicle may read.
FLOOR_TOLERANCE_M = 0.15
#: How far from level a grounded vehicle may read (markers are rarely set perfectly flat).
LEVEL_TOLERANCE_DEG = 10.0
#: A z axis tilted this close to horizontal (90° ± 30°) means a wrong up axis, not a tilt.
_SIDEWAYS_DEG = (60.0, 120.0)
#: A body streaming below this share of ``mocap.rate_hz`` fails (the controllers run at it).
RATE_FAIL_FRACTION = 0.5
#: Outside ± this share of ``mocap.rate_hz`` the rate is worth a warning.
RATE_WARN_FRACTION = 0.2


def tilt_deg(quaternion: tuple[float, float, float, float]) -> float:
    """Angle between the body's z axis and the world's (0 level, 90 on its side, 180 flipped)."""
    x, y, _z, w = quaternion
    norm = x * x + y * y + _z * _z + w * w
    if norm <= 0.0:
        return 0.0
    cos_tilt = 1.0 - 2.0 * (x * x + y * y) / norm
    return math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt))))


def _configured_bodies(config: StationConfig) -> list[tuple[str, str]]:
    """(body, what it is) for every body the configuration needs, in config order."""
    bodies = [(v.body, f"vehicle {v.name}") for v in config.vehicles]
    if config.flight.gesture is not None:
        bodies.append((config.flight.gesture.body, "gesture"))
    return bodies


def _stream_check(
    config: StationConfig, body: str, role: str, sample: BodySample | None, others: Sequence[str]
) -> Check:
    section, mocap = Section.MOCAP, config.mocap
    label = f"body {body} ({role})"
    if sample is None or sample.frames == 0:
        sent = f"the server sends: {', '.join(others)}" if others else "and no other body either"
        return Check.fail(
            section,
            f"{label} is not streamed ({sent})",
            f"name a rigid body {body!r} in the mocap software and stream it, or correct the "
            "body name in the config",
        )
    rate = f"{sample.rate_hz:.0f} Hz (mocap.rate_hz {mocap.rate_hz:g})"
    age_ms = sample.age_ms if sample.age_ms is not None else math.inf
    detail = f"{label}: {rate}, age {age_ms:.0f} ms"
    if age_ms > mocap.stale_after_s * 1000.0:
        return Check.fail(
            section,
            f"{detail}: stale (older than mocap.stale_after_s {mocap.stale_after_s:g} s)",
            f"make sure the cameras see {body}'s markers (it stopped streaming)",
        )
    if sample.rate_hz < RATE_FAIL_FRACTION * mocap.rate_hz:
        return Check.fail(
            section,
            f"{detail}: too slow",
            f"stream at {mocap.rate_hz:g} Hz from the mocap software, or set mocap.rate_hz to "
            "the rate it streams",
        )
    if abs(sample.rate_hz / mocap.rate_hz - 1.0) > RATE_WARN_FRACTION:
        return Check.warn(
            section, f"{detail}: not the configured rate", "set mocap.rate_hz to the streamed rate"
        )
    return Check.ok(section, detail)


def _swapped_with(
    vehicle: VehicleConfig, position: tuple[float, float, float], config: StationConfig
) -> VehicleConfig | None:
    """The other vehicle whose start this body sits at, if any."""
    for other in config.vehicles:
        if other.name != vehicle.name and _horizontal(position, other.start) <= START_TOLERANCE_M:
            return other
    return None


def _horizontal(a: Sequence[float], b: Sequence[float]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def _near_start(vehicle: VehicleConfig, position: Sequence[float]) -> bool:
    return (
        _horizontal(position, vehicle.start) <= START_TOLERANCE_M
        and abs(position[2] - vehicle.start[2]) <= FLOOR_TOLERANCE_M
    )


def streamed_up_axis(config: StationConfig, samples: Sequence[BodySample]) -> str | None:
    """The other up axis under which every vehicle body would sit at its start, if any.

    Each position is taken back to the mocap frame with the configured axes, then read with
    another up axis's (``config._sections.AXES_FOR_UP``). None when the configured axes fit,
    when no other does, or when no vehicle body was seen.
    """
    by_name = {sample.name: sample.position for sample in samples}
    placed = [(v, by_name[v.body]) for v in config.vehicles if by_name.get(v.body) is not None]
    if not placed or all(_near_start(v, p) for v, p in placed if p is not None):
        return None
    to_mocap = AxisMap.from_axes(config.mocap.axes).inverse()
    for up, axes in AXES_FOR_UP.items():
        if axes == config.mocap.axes:
            continue
        remap = AxisMap.from_axes(axes)
        if all(_near_start(v, remap.vector(to_mocap.vector(p))) for v, p in placed if p):
            return up
    return None


def _up_axis_fix(config: StationConfig, up: str) -> str:
    return (
        f"the mocap streams {up} up, not {config.mocap.up_axis}: set mocap.up_axis: {up} "
        "(Motive streams y-up), or turn its up axis to z"
    )


def _frame_check(
    config: StationConfig, vehicle: VehicleConfig, sample: BodySample, up: str | None
) -> Check:
    section = Section.MOCAP
    position, quaternion = sample.position, sample.quaternion
    assert position is not None
    assert quaternion is not None
    off = _horizontal(position, vehicle.start)
    height = position[2] - vehicle.start[2]
    tilt = tilt_deg(quaternion)
    x, y, z = position
    detail = (
        f"frame {vehicle.name}: at ({x:.2f}, {y:.2f}, {z:.2f}) m, {off:.2f} m from its start, "
        f"tilted {tilt:.0f}°"
    )
    if up is not None and not _near_start(vehicle, position):
        return Check.fail(
            section, f"{detail}: where {up}-up would put it at its start", _up_axis_fix(config, up)
        )
    if _SIDEWAYS_DEG[0] <= tilt <= _SIDEWAYS_DEG[1]:
        return Check.fail(
            section,
            f"{detail}: its z axis lies horizontal",
            f"the mocap streams another up axis than mocap.up_axis ({config.mocap.up_axis}) says: "
            "set mocap.up_axis to the one it streams (Motive streams y-up: up_axis: y)",
        )
    if off > START_TOLERANCE_M:
        other = _swapped_with(vehicle, position, config)
        if other is not None:
            return Check.fail(
                section,
                f"{detail}: it sits at {other.name}'s start",
                f"the bodies of {vehicle.name} and {other.name} look swapped: swap the body "
                "names in the mocap software or in the config (or swap the vehicles)",
            )
        return Check.fail(
            section,
            f"{detail}, more than {START_TOLERANCE_M:g} m",
            f"put {vehicle.name} at its start {list(vehicle.start)}, or correct its start in "
            "the config",
        )
    if abs(height) > FLOOR_TOLERANCE_M:
        return Check.fail(
            section,
            f"{detail}, {height:+.2f} m from its start height",
            f"set {vehicle.name} down at its start height {vehicle.start[2]:g} m, or check the "
            "mocap ground plane and mocap.up_axis",
        )
    if tilt > LEVEL_TOLERANCE_DEG:
        return Check.fail(
            section,
            f"{detail}, more than {LEVEL_TOLERANCE_DEG:g}°",
            f"set {vehicle.name} level on the floor (or make its rigid body while it is level)",
        )
    return Check.ok(section, detail)


def mocap_checks(config: StationConfig, measured: MocapMeasurement) -> list[Check]:
    """Reachable, every configured body streaming and fresh, unknown bodies, frame sanity."""
    section = Section.MOCAP
    if measured.error is not None:
        return [
            Check.fail(
                section,
                f"mocap server {measured.server} unreachable: {measured.error}",
                "start streaming in the mocap software (VRPN) and check mocap.server's address "
                "and port",
            )
        ]
    checks = [
        Check.ok(
            section,
            f"mocap server {measured.server} reachable: {len(measured.bodies)} bodies in "
            f"{measured.window_s:.1f} s",
        )
    ]
    samples = {sample.name: sample for sample in measured.bodies}
    wanted = _configured_bodies(config)
    names = {body for body, _role in wanted}
    others = [name for name in samples if name not in names]
    for body, role in wanted:
        checks.append(_stream_check(config, body, role, samples.get(body), others))
    if others:
        checks.append(
            Check.warn(section, f"the server also sends bodies the config does not name: "
                                f"{', '.join(others)}")
        )  # fmt: skip
    up = streamed_up_axis(config, measured.bodies)
    for vehicle in config.vehicles:
        sample = samples.get(vehicle.body)
        if sample is not None and sample.position is not None and sample.quaternion is not None:
            checks.append(_frame_check(config, vehicle, sample, up))
    return checks
