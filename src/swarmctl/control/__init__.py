"""Ground-side control, pure: vectorised PIDs, the cascaded position loop, yaw sync, shaping.

Nothing here reads a clock or does IO; time arrives as ``now``/``dt`` arguments (design.md
lessons 1 and 4). The station calls ``CascadeController.step`` once per 100 Hz tick; it runs
the whole swarm's cascade in one numba-compiled call (``kernel``), with ``VectorPid`` as the
NumPy statement of the same PID arithmetic (and the reference its tests check it against).
"""

from swarmctl.control.controller import (
    AXES,
    DEFAULT_TILT_LIMIT_DEG,
    DEFAULT_YAWRATE_LIMIT_DPS,
    THRUST_MAX,
    CascadeController,
    ControlOutput,
)
from swarmctl.control.pid import FloatArray, PidTerms, VectorPid
from swarmctl.control.shaping import LandingDescent, StraightMove, TakeoffRamp, rate_limit
from swarmctl.control.yaw_sync import (
    YawDisagreement,
    mocap_to_vehicle_deg,
    vehicle_to_mocap_rad,
    wrap_degrees,
    yaw_disagreement_deg,
    yaw_offset_deg,
)

__all__ = [
    "AXES",
    "DEFAULT_TILT_LIMIT_DEG",
    "DEFAULT_YAWRATE_LIMIT_DPS",
    "THRUST_MAX",
    "CascadeController",
    "ControlOutput",
    "FloatArray",
    "LandingDescent",
    "PidTerms",
    "StraightMove",
    "TakeoffRamp",
    "VectorPid",
    "YawDisagreement",
    "mocap_to_vehicle_deg",
    "rate_limit",
    "vehicle_to_mocap_rad",
    "wrap_degrees",
    "yaw_disagreement_deg",
    "yaw_offset_deg",
]
