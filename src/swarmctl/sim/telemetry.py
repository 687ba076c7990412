"""Firmware log variables of the simulated Crazyflies, by their firmware names.

``LOG_VARIABLES`` is what a simulated log TOC can offer; :func:`read_log_variable` reads one
of them from the state matrix. Names and units follow the firmware (crtp.md §7): degrees with
legacy pitch, volts, millivolts, g, deg/s, uint16 motor counts. Pure: no time, no IO.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np

from swarmctl.errors import SwarmctlError
from swarmctl.sim import state as st
from swarmctl.sim.supervisor import supervisor_bits_one

if TYPE_CHECKING:
    from swarmctl.sim.state import FloatArray, Tables

__all__ = ["LOG_VARIABLES", "battery_percent", "read_log_variable"]

#: Firmware log variables that are one state row each (crtp.md §7 names).
_LOG_ROWS = MappingProxyType(
    {
        "stateEstimate.x": st.EST_X,
        "stateEstimate.y": st.EST_Y,
        "stateEstimate.z": st.EST_Z,
        "stateEstimate.vx": st.EST_VX,
        "stateEstimate.vy": st.EST_VY,
        "stateEstimate.vz": st.EST_VZ,
        "stateEstimate.roll": st.EST_ROLL,
        "stateEstimate.pitch": st.EST_PITCH,
        "stateEstimate.yaw": st.EST_YAW,
        "stabilizer.roll": st.EST_ROLL,
        "stabilizer.pitch": st.EST_PITCH,
        "stabilizer.yaw": st.EST_YAW,
        "stabilizer.thrust": st.THRUST,
        "pm.vbat": st.VBAT_FILT,
        "pm.state": st.PM_STATE,
        "motor.m1": st.M1,
        "motor.m2": st.M2,
        "motor.m3": st.M3,
        "motor.m4": st.M4,
        "gyro.x": st.GX,
        "gyro.y": st.GY,
        "gyro.z": st.GZ,
        "acc.x": st.AX,
        "acc.y": st.AY,
        "acc.z": st.AZ,
    }
)

#: Every name :meth:`SimSwarm.log_value` knows, in a stable order (for a log TOC).
LOG_VARIABLES: tuple[str, ...] = (*_LOG_ROWS, "pm.vbatMV", "pm.batteryLevel", "supervisor.info")


def battery_percent(volts: FloatArray, tables: Tables) -> FloatArray:
    """pm.batteryLevel: whole percent read off the Voc curve at the reported voltage.

    The firmware estimates charge from the loaded, filtered voltage (sim.md §1.6), so the level
    dips while the motors pull current.
    """
    percent: FloatArray = np.floor(100.0 * np.interp(volts, tables.voc_volts, tables.voc_soc))
    return percent


def read_log_variable(s: FloatArray, tables: Tables, i: int, name: str) -> float:
    """The value of log variable ``name`` for vehicle column ``i`` of the state ``s``.

    Raises:
        SwarmctlError: ``name`` is not one of ``LOG_VARIABLES``.
    """
    row = _LOG_ROWS.get(name)
    if row is not None:
        return float(s[row, i])
    if name == "pm.vbatMV":
        return float(round(s[st.VBAT_FILT, i] * 1000.0))
    if name == "pm.batteryLevel":
        return float(battery_percent(s[st.VBAT_FILT, i : i + 1], tables)[0])
    if name == "supervisor.info":
        return float(supervisor_bits_one(float(s[st.SUP_STATE, i]), float(s[st.TUMBLED, i])))
    raise SwarmctlError(f"sim: unknown log variable {name!r}")
