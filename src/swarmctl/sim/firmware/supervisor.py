"""The simulated firmware's supervisor port 9 and the legacy platform arm/recover (crtp.md §4.4).

The supervisor itself (states, watchdogs, tumble check) runs inside the swarm; this module is
its CRTP face, written after crtp_supervisor.c and supervisor.c:

- ch 0 queries ``01``..``0B`` → ``cmd|80, bit``; ``0C`` → ``8C, u16`` bitfield; an unknown
  query gets no reply. The bitfield is the swarm's (bits 0-7) plus the high-level commander's
  bits 8-10 (active, trajectory finished, disabled).
- ch 1 ``01 <arm>`` → ``81 success armed``: asking for the state it already has succeeds;
  arming needs "can be armed". A CF2 arms itself (crtp.md §4.5), so a disarm is acknowledged,
  stops the motors, and the supervisor auto-arms again once landed.
- ch 1 ``02`` → ``82 success recovered``: success when not crashed, or when the swarm could
  recover the vehicle (upright); ``03`` e-stop and ``04`` watchdog keepalive get no reply.
- platform port 13 ch 0 ``01 <arm>`` / ``02`` are the deprecated equivalents, answered
  ``cmd, success, state``. Pure.
"""

from __future__ import annotations

import struct
from typing import TYPE_CHECKING

from swarmctl.protocol import (
    ArmReply,
    ArmRequest,
    CrtpPacket,
    EmergencyStopRequest,
    EmergencyStopWatchdog,
    InfoFlagReply,
    InfoQuery,
    PlatformChannel,
    Port,
    RecoverReply,
    RecoverRequest,
    StateBitfieldReply,
    SupervisorChannel,
    SupervisorFlag,
    SupervisorInfo,
    SupervisorQuery,
    decode_supervisor_command,
)
from swarmctl.sim.firmware.hl import PlannerState
from swarmctl.sim.firmware.stats import IgnoreReason, Outcome

if TYPE_CHECKING:
    from swarmctl.sim.firmware.hl import HighLevelCommander
    from swarmctl.sim.swarm import SimSwarm

__all__ = ["Supervisor"]

_KNOWN_QUERIES = frozenset(int(query) for query in SupervisorQuery)
_LEGACY_REPLY = struct.Struct("<BBB")
_LEGACY_ARM, _LEGACY_RECOVER = 0x01, 0x02


class Supervisor:
    """Port 9 of one simulated firmware (see the module docstring)."""

    def __init__(self, swarm: SimSwarm, index: int, planner: HighLevelCommander | None) -> None:
        self._swarm = swarm
        self._index = index
        self._planner = planner

    def bitfield(self) -> int:
        """The ``supervisor.info`` bitfield (crtp.md §4.4)."""
        bits = self._swarm.supervisor_bits_of(self._index)
        planner = self._planner
        if planner is not None:
            if planner.state is PlannerState.FLYING:
                bits |= SupervisorFlag.HL_CONTROL_ACTIVE
                if planner.finished:
                    bits |= SupervisorFlag.HL_TRAJ_FINISHED
            if planner.state is PlannerState.DISABLED:
                bits |= SupervisorFlag.HL_CONTROL_DISABLED
        return bits

    def handle(self, channel: int, data: bytes, now: float) -> Outcome:
        """Answer one port 9 packet.

        Raises:
            DecodeError: for a command payload of the wrong size.
        """
        if channel == SupervisorChannel.INFO:
            if len(data) != 1 or data[0] not in _KNOWN_QUERIES:
                return Outcome.ignore(IgnoreReason.UNKNOWN_COMMAND)
            query = InfoQuery.decode(data).query
            info = SupervisorInfo.from_bitfield(self.bitfield())
            if query is SupervisorQuery.GET_STATE_BITFIELD:
                return Outcome.answer(StateBitfieldReply(info))
            bit = bool(self.bitfield() & (1 << (int(query) - 1)))
            return Outcome.answer(InfoFlagReply(query, bit))
        if channel != SupervisorChannel.COMMAND:
            return Outcome.ignore(IgnoreReason.UNKNOWN_CHANNEL)
        message = decode_supervisor_command(data)
        if isinstance(message, ArmRequest):
            success, armed = self.arm(message.arm, now)
            return Outcome.answer(ArmReply(success, armed))
        if isinstance(message, RecoverRequest):
            success, recovered = self.recover()
            return Outcome.answer(RecoverReply(success, recovered))
        if isinstance(message, EmergencyStopRequest):
            self._swarm.emergency_stop(self._index)
            return Outcome()
        if isinstance(message, EmergencyStopWatchdog):
            self._swarm.estop_keepalive(self._index, now)
            return Outcome()
        return Outcome.ignore(IgnoreReason.UNKNOWN_COMMAND)  # a reply code sent uplink

    def arm(self, do_arm: bool, now: float) -> tuple[bool, bool]:
        """An arming request (supervisorRequestArming): (success, armed afterwards)."""
        bits = self.bitfield()
        armed = bool(bits & SupervisorFlag.IS_ARMED)
        if do_arm == armed:
            return True, armed
        if do_arm:
            return bool(bits & SupervisorFlag.CAN_BE_ARMED), False
        self._swarm.set_stop(self._index, now)
        return True, False

    def recover(self) -> tuple[bool, bool]:
        """A crash-recovery request: (success, not crashed afterwards)."""
        if not self._swarm.crashed[self._index]:
            return True, True
        recovered = self._swarm.recover(self._index)
        return recovered, recovered

    def legacy_platform(self, data: bytes, now: float) -> CrtpPacket | None:
        """Port 13 ch 0 ``01 <arm>`` / ``02``: the 3-byte answer, or None for other commands."""
        if len(data) == 2 and data[0] == _LEGACY_ARM:
            success, state = self.arm(bool(data[1]), now)
        elif len(data) == 1 and data[0] == _LEGACY_RECOVER:
            success, state = self.recover()
        else:
            return None
        raw = _LEGACY_REPLY.pack(data[0], int(success), int(state))
        return CrtpPacket(Port.PLATFORM, PlatformChannel.COMMAND, raw, up=False, down=False)
