"""Motion capture: the VRPN 07.38 codec (sans-IO) and, on top of it, the asyncio client.

Everything public in :mod:`swarmctl.mocap.codec` is re-exported here, with the pure frame and
body bookkeeping (:mod:`~swarmctl.mocap.frames`, :mod:`~swarmctl.mocap.bodies`,
:mod:`~swarmctl.mocap.session`). The asyncio client (:func:`open_vrpn` and its types) is
imported on first use, so code that only needs the codec never loads ``asyncio``/``socket``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.mocap.bodies import BodyPose, BodyStatistics, BodyStore
from swarmctl.mocap.codec import *  # noqa: F403  (the codec's __all__ is the curated list)
from swarmctl.mocap.codec import __all__ as _codec_all
from swarmctl.mocap.frames import IDENTITY_QUAT, AxisMap, yaw_from_quaternion, yaw_quaternion
from swarmctl.mocap.session import BodyNaming, ClientSession, SessionCounters

if TYPE_CHECKING:
    from swarmctl.mocap.client import MocapFrame, MocapStatistics, VrpnClient, open_vrpn

_LAZY = ("MocapFrame", "MocapStatistics", "VrpnClient", "open_vrpn")


def __getattr__(name: str) -> object:
    """Import the asyncio client the first time one of its names is used."""
    if name in _LAZY:
        from swarmctl.mocap import client

        return getattr(client, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [  # the codec's names first, then ours
    *_codec_all,
    "IDENTITY_QUAT",
    "AxisMap",
    "BodyNaming",
    "BodyPose",
    "BodyStatistics",
    "BodyStore",
    "ClientSession",
    "MocapFrame",
    "MocapStatistics",
    "SessionCounters",
    "VrpnClient",
    "open_vrpn",
    "yaw_from_quaternion",
    "yaw_quaternion",
]
