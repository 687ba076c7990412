"""The simulated firmware's small services: link (15), platform (13), memory (4), console (0).

- Link service (crtpservice.c, crtp.md §9): channel 0 echoes the packet back unchanged after
  ``crtpsrv.echoDelay`` ms (a timer, so a delayed echo leaves with the physics at its time),
  channel 1 answers any request with the 30-byte "Bitcraze Crazyflie" source reply, channel 2
  swallows (sink).
- Platform service (platformservice.c): channel 0 commands come back as they were sent, except
  the deprecated arm / crash-recovery commands, answered ``cmd, success, state`` by the
  supervisor; channel 1 answers protocol version 12, the build's version string and device
  type; an unknown version command gets no reply; the app channel has no app here.
- Memory (crtp_mem.c): "number of memories" is answered 0, so cflib's connect finishes; the
  rest of port 4 is not simulated.
- Console: text goes out as console.c sends it, a packet per 30 bytes or per line; the boot
  banner imitates the real one. Pure.
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING

from swarmctl.protocol import (
    CRTP_PROTOCOL_VERSION,
    ConsoleText,
    CrtpPacket,
    DeviceTypeReply,
    FirmwareVersionReply,
    LinkChannel,
    PlatformChannel,
    Port,
    ProtocolVersionReply,
    SourceReply,
    VersionCommand,
)
from swarmctl.sim.firmware.stats import IgnoreReason, Outcome, reply_packet

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.protocol import ParamValue
    from swarmctl.sim.firmware.param_table import FirmwareBuild
    from swarmctl.sim.firmware.supervisor import Supervisor

__all__ = ["PlatformServices", "boot_banner", "console_packets"]

_VERSION_COMMANDS = frozenset(int(command) for command in VersionCommand)
_CONSOLE_CHUNK = 30


def console_packets(text: str) -> list[CrtpPacket]:
    """Console output split as console.c sends it: at 30 bytes or at a newline (crtp.md §3)."""
    raw = text.encode("latin-1", "replace")
    return [
        reply_packet(ConsoleText(line[start : start + _CONSOLE_CHUNK]))
        for line in raw.splitlines(keepends=True)
        for start in range(0, len(line), _CONSOLE_CHUNK)
    ]


def boot_banner(build: FirmwareBuild, cpu_id: int) -> str:
    """The first console lines after boot, after the real firmware's system.c."""
    return (
        "SYS: ----------------------------\n"
        f"SYS: {build.device_type} is up and running!\n"
        f"SYS: Build {build.version}\n"
        f"SYS: I am 0x{cpu_id:08X} and I have 1024KB of flash!\n"
        "SYS: Self test passed!\n"
    )


class PlatformServices:
    """Ports 15, 13 and 4 of one simulated firmware (see the module docstring).

    Args:
        build: the version string and device type to report.
        supervisor: answers the deprecated platform arm/recover commands.
        param: reads ``crtpsrv.echoDelay``.
    """

    def __init__(
        self,
        build: FirmwareBuild,
        supervisor: Supervisor,
        param: Callable[[str], ParamValue],
    ) -> None:
        self._build = build
        self._supervisor = supervisor
        self._param = param
        self._echoes: deque[tuple[float, CrtpPacket]] = deque()

    def reset(self) -> None:
        """Boot: no echo pending."""
        self._echoes.clear()

    def next_deadline(self) -> float | None:
        """When the next delayed echo leaves, or None."""
        return self._echoes[0][0] if self._echoes else None

    def due(self, t: float) -> list[CrtpPacket]:
        """The delayed echoes due by ``t``."""
        ready = []
        while self._echoes and self._echoes[0][0] <= t:
            ready.append(self._echoes.popleft()[1])
        return ready

    def link(self, channel: int, data: bytes, now: float) -> Outcome:
        """Port 15: echo, source, sink (crtp.md §9)."""
        if channel == LinkChannel.ECHO:
            echo = CrtpPacket(Port.LINK, LinkChannel.ECHO, data, up=False, down=False)
            delay_s = float(self._param("crtpsrv.echoDelay")) / 1000.0
            if delay_s <= 0.0:
                return Outcome.of(echo)
            self._echoes.append((now + delay_s, echo))
            return Outcome()
        if channel == LinkChannel.SOURCE:
            return Outcome.answer(SourceReply())
        if channel == LinkChannel.SINK:
            return Outcome()
        return Outcome.ignore(IgnoreReason.NULL_PACKET)

    def platform(self, channel: int, data: bytes, now: float) -> Outcome:
        """Port 13: commands echoed, version queries (crtp.md §9)."""
        if channel == PlatformChannel.COMMAND:
            if not data:
                return Outcome.ignore(IgnoreReason.MALFORMED)
            legacy = self._supervisor.legacy_platform(data, now)
            echo = CrtpPacket(Port.PLATFORM, channel, data, up=False, down=False)
            return Outcome.of(legacy if legacy is not None else echo)
        if channel == PlatformChannel.VERSION:
            if len(data) != 1 or data[0] not in _VERSION_COMMANDS:
                return Outcome.ignore(IgnoreReason.UNKNOWN_COMMAND)
            command = VersionCommand(data[0])
            if command is VersionCommand.GET_PROTOCOL_VERSION:
                return Outcome.answer(ProtocolVersionReply(CRTP_PROTOCOL_VERSION))
            if command is VersionCommand.GET_FIRMWARE_VERSION:
                return Outcome.answer(FirmwareVersionReply(self._build.version))
            return Outcome.answer(DeviceTypeReply(self._build.device_type))
        return Outcome.ignore(IgnoreReason.UNSUPPORTED)  # the app channel has no app here
