"""Motion capture: the VRPN 07.38 codec (sans-IO) and, on top of it, the asyncio client.

Everything public in :mod:`swarmctl.mocap.codec` is re-exported here.
"""

from __future__ import annotations

from swarmctl.mocap.codec import *  # noqa: F403  (the codec's __all__ is the curated list)
from swarmctl.mocap.codec import __all__ as _codec_all

__all__ = [*_codec_all]
