"""The simulated firmware's localization service, port 6: mocap poses in, e-stop (crtp.md §5).

External positions and poses go to the swarm's onboard estimator. Packed forms carry several
vehicles per packet; this vehicle takes the item whose id equals the lowest byte of its radio
address and ignores the rest (FW locSrvInit ``my_id``). They work the same unicast or broadcast.
The deprecated e-stop and e-stop-watchdog types (3, 4) act like the supervisor port's. The last
pose received is kept for the ``locSrv.*`` log variables. Range streams, LPP and Lighthouse
packets are valid but not simulated. Non-finite values are refused as malformed. Pure.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from swarmctl.protocol import (
    ExternalPose,
    ExternalPosition,
    LegacyEmergencyStop,
    LegacyEmergencyStopWatchdog,
    LocalizationChannel,
    LocalizationType,
    PackedExternalPose,
    PackedExternalPosition,
    decode_localization_generic,
)
from swarmctl.sim.firmware.stats import IgnoreReason, Outcome

if TYPE_CHECKING:
    from swarmctl.sim.firmware.kalman import KalmanCovariance
    from swarmctl.sim.swarm import SimSwarm

__all__ = ["Localization"]

_IMPLEMENTED_TYPES = frozenset(
    {
        LocalizationType.EMERGENCY_STOP,
        LocalizationType.EMERGENCY_STOP_WATCHDOG,
        LocalizationType.EXT_POSE,
        LocalizationType.EXT_POSE_PACKED,
    }
)
_KNOWN_TYPES = frozenset(int(kind) for kind in LocalizationType)


class Localization:
    """Port 6 of one simulated firmware (see the module docstring).

    Args:
        swarm: the physics.
        index: this vehicle's lane.
        my_id: the id packed items are addressed by (the radio address's lowest byte).
    """

    def __init__(
        self, swarm: SimSwarm, index: int, my_id: int, kalman: KalmanCovariance | None = None
    ) -> None:
        self._swarm = swarm
        self._kalman = kalman
        self._index = index
        self.my_id = my_id & 0xFF
        self.position = (0.0, 0.0, 0.0)
        self.quaternion = (0.0, 0.0, 0.0, 1.0)

    def reset(self) -> None:
        """Boot: no pose received yet."""
        self.position = (0.0, 0.0, 0.0)
        self.quaternion = (0.0, 0.0, 0.0, 1.0)

    def handle(self, channel: int, data: bytes, now: float) -> Outcome:
        """Act on one port 6 packet.

        Raises:
            DecodeError: for a payload of the wrong size.
        """
        if channel == LocalizationChannel.EXTERNAL_POSITION:
            sample = ExternalPosition.decode(data)
            return self._position((sample.x, sample.y, sample.z), now)
        if channel == LocalizationChannel.PACKED_EXTERNAL_POSITION:
            for item in PackedExternalPosition.decode(data).items:
                if item.vehicle_id == self.my_id:
                    return self._position(item.position, now)
            return Outcome()
        if channel != LocalizationChannel.GENERIC:
            return Outcome.ignore(IgnoreReason.UNKNOWN_CHANNEL)
        if not data or data[0] not in _KNOWN_TYPES:
            return Outcome.ignore(IgnoreReason.UNKNOWN_COMMAND)
        if LocalizationType(data[0]) not in _IMPLEMENTED_TYPES:
            return Outcome.ignore(IgnoreReason.UNSUPPORTED)
        message = decode_localization_generic(data)
        if isinstance(message, LegacyEmergencyStop):
            self._swarm.emergency_stop(self._index)
        elif isinstance(message, LegacyEmergencyStopWatchdog):
            self._swarm.estop_keepalive(self._index, now)
        elif isinstance(message, ExternalPose):
            position = (message.x, message.y, message.z)
            return self._pose(position, (message.qx, message.qy, message.qz, message.qw), now)
        elif isinstance(message, PackedExternalPose):
            for pose in message.items:
                if pose.vehicle_id == self.my_id:
                    return self._pose(pose.position, pose.orientation, now)
        return Outcome()

    def _position(self, position: tuple[float, float, float], now: float) -> Outcome:
        if not all(math.isfinite(v) for v in position):
            return Outcome.ignore(IgnoreReason.MALFORMED)
        x, y, z = position
        self._swarm.external_position(self._index, x, y, z, now)
        if self._kalman is not None:
            self._kalman.external_position(now)
        self.position = position
        return Outcome()

    def _pose(
        self,
        position: tuple[float, float, float],
        quaternion: tuple[float, float, float, float],
        now: float,
    ) -> Outcome:
        norm = math.sqrt(sum(q * q for q in quaternion))
        finite = all(math.isfinite(v) for v in (*position, *quaternion))
        if not finite or not norm > 1e-6:
            return Outcome.ignore(IgnoreReason.MALFORMED)
        self._swarm.external_pose(self._index, position, quaternion, now)
        if self._kalman is not None:
            self._kalman.external_pose(now)
        self.position = position
        qx, qy, qz, qw = (q / norm for q in quaternion)
        self.quaternion = (qx, qy, qz, qw)
        return Outcome()
