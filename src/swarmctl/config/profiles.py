"""The built-in ground-side gain profiles, and how custom profiles derive from them.

Every controller number the station flies with by default lives here, in one place, so tuning
changes one module. Two profiles ship:

* ``seed`` — Table 4.1 of the 2016 thesis exactly as published (seed.md), raw derivative. Its Z
  loop is kept for reproduction only: ki 15000 breaks the Routh bound ki < kp·kd·S/m ≈ 5050 of a
  29 g Crazyflie and grows into a ground-bouncing limit cycle (sim.md §4).
* ``default`` — the profile meant to fly: the seed's X/Y gains with a 10 Hz derivative filter
  (raw 100 Hz differences turn 0.1 mm of mocap noise into 0.34° of tilt noise, sim.md §4), Z
  retuned to kp 9600, kd 15000, ki 1100 (the Z loop of the gain search in docs/seed-gains.md
  §3: the take-off ends within 1 cm of the hover height, rise 1.09 s on the Fig. 6.3 step), and
  a soft yaw P loop.

Units (seed.md, Table 4.1): X/Y metres → degrees of tilt; Z metres → thrust counts added to
``hover_thrust``; yaw degrees → deg/s of yaw rate. ``i_limit`` clamps the integral of the error,
so the integral term can add at most ``ki × i_limit`` to the output.
"""

from __future__ import annotations

import dataclasses
from types import MappingProxyType
from typing import TYPE_CHECKING

from swarmctl.config.schema import GainProfile, PidGains

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = [
    "BUILTIN_PROFILES",
    "DEFAULT",
    "DEFAULT_PROFILE_NAME",
    "HOVER_THRUST",
    "LOOP_NAMES",
    "PID_FIELDS",
    "SEED",
    "derive_profile",
]

#: Hover command of a 29 g Crazyflie (the firmware's default mass) under the current firmware's
#: linear thrust map, 0.12 N per motor at 65535 (sim.md §1.7–1.8: 38 840, rounded).
HOVER_THRUST = 38_800

#: The profile a vehicle flies when neither ``control.profile`` nor its ``gains`` name one.
DEFAULT_PROFILE_NAME = "default"

#: The loops a profile has, as spelled in YAML and in ``GainProfile``.
LOOP_NAMES: tuple[str, ...] = ("xy", "z", "yaw")
#: The per-loop keys a YAML override may set, as spelled in ``PidGains``.
PID_FIELDS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(PidGains))

# Output clamps, shared by both profiles.
#: Tilt command limit in degrees: 20° gives 0.34 g of lateral acceleration, plenty indoors, and
#: keeps the vehicle well inside the small-angle range the X/Y tuning assumed (sim.md §4).
_XY_OUT_LIMIT_DEG = 20.0
#: Z correction limit in thrust counts: 38 800 ± 20 000 stays above the 7000 motor cut-off and
#: below the 60 000 cap of the RPYT commander (sim.md §0 items 4 and 8).
_Z_OUT_LIMIT_COUNTS = 20_000.0
#: Yaw-rate command limit: 90 °/s turns a quarter turn per second, far below the firmware's
#: rate-loop capability, so a yaw-sync jump (seed §4.7) cannot spin the vehicle up.
_YAW_OUT_LIMIT_DPS = 90.0

# Integral clamps (error·s). The seed publishes no iLimit values (Appendix A sets them from
# constants it does not list), so each is chosen for the authority ki × i_limit it leaves.
#: X/Y: 0.5 m·s × ki 10 = 5° of trim, enough for an off-centre battery or marker set.
_XY_I_LIMIT_MS = 0.5
#: Yaw: 30 deg·s × the seed's ki 0.35 ≈ 10 °/s; kept in ``default`` (ki 0) so that a ki override
#: alone gets a sane clamp.
_YAW_I_LIMIT_DEG_S = 30.0
#: Z: ki × i_limit = 7500 counts covers the hover shift from 29 g to 34 g with markers
#: (38 840 → 45 540, sim.md §1.8) plus battery sag.
_Z_INTEGRAL_AUTHORITY_COUNTS = 7_500.0

SEED = GainProfile(
    name="seed",
    xy=PidGains(
        kp=20.0,
        ki=10.0,
        kd=22.0,
        i_limit=_XY_I_LIMIT_MS,
        out_limit=_XY_OUT_LIMIT_DEG,
        d_filter_hz=0.0,
    ),
    z=PidGains(
        kp=10_000.0,
        ki=15_000.0,
        kd=2_000.0,
        i_limit=_Z_INTEGRAL_AUTHORITY_COUNTS / 15_000.0,
        out_limit=_Z_OUT_LIMIT_COUNTS,
        d_filter_hz=0.0,
    ),
    yaw=PidGains(
        kp=10.0,
        ki=0.35,
        kd=1.0,
        i_limit=_YAW_I_LIMIT_DEG_S,
        out_limit=_YAW_OUT_LIMIT_DPS,
        d_filter_hz=0.0,
    ),
    hover_thrust=HOVER_THRUST,
)

DEFAULT = GainProfile(
    name=DEFAULT_PROFILE_NAME,
    xy=dataclasses.replace(SEED.xy, d_filter_hz=10.0),
    # Z from the gain search of docs/seed-gains.md §3: well damped (ζ ≈ 1.2 on the 29 g
    # model), so the take-off ramp ends within 1 cm of the hover height instead of 11 cm above
    # it (the earlier kp 10000 / kd 6000 / ki 3000 had ζ ≈ 0.5), and ki far under the Routh
    # bound kp·kd·S/m; i_limit keeps 7500 counts of integral authority.
    z=PidGains(
        kp=9_600.0,
        ki=1_100.0,
        kd=15_000.0,
        i_limit=_Z_INTEGRAL_AUTHORITY_COUNTS / 1_100.0,
        out_limit=_Z_OUT_LIMIT_COUNTS,
        d_filter_hz=10.0,
    ),
    # A P-only yaw loop: yaw error is small once the yaw offset is synced at takeoff (seed
    # §4.7), and the seed's kd 1 on raw differences mostly amplifies mocap noise.
    yaw=PidGains(
        kp=3.0,
        ki=0.0,
        kd=0.0,
        i_limit=_YAW_I_LIMIT_DEG_S,
        out_limit=_YAW_OUT_LIMIT_DPS,
        d_filter_hz=10.0,
    ),
    hover_thrust=HOVER_THRUST,
)

#: The profiles every configuration can name, by name.
BUILTIN_PROFILES: Mapping[str, GainProfile] = MappingProxyType(
    {SEED.name: SEED, DEFAULT.name: DEFAULT}
)


def derive_profile(
    base: GainProfile,
    name: str,
    loops: Mapping[str, Mapping[str, float]],
    hover_thrust: int | None = None,
) -> GainProfile:
    """A new profile: ``base`` with some PID fields and possibly the hover thrust replaced.

    ``loops`` maps a loop name (``xy``, ``z``, ``yaw``) to the ``PidGains`` fields to change,
    e.g. ``{"z": {"ki": 4000.0}}``; fields not named keep the base's value. The loader has
    already checked every name, so unknown ones are a programming error.

    Raises:
        KeyError: for a loop name that is not one of ``LOOP_NAMES``.
        TypeError: for a field name that ``PidGains`` does not have.
    """
    gains = {loop: getattr(base, loop) for loop in LOOP_NAMES}
    for loop, changes in loops.items():
        if loop not in gains:
            raise KeyError(loop)
        gains[loop] = dataclasses.replace(gains[loop], **changes)
    return GainProfile(
        name=name,
        xy=gains["xy"],
        z=gains["z"],
        yaw=gains["yaw"],
        hover_thrust=base.hover_thrust if hover_thrust is None else hover_thrust,
    )
