"""``SimCrazyflie``: one simulated Crazyflie 2.1's firmware, speaking real CRTP bytes on the air.

It is an :class:`~swarmctl.sim.air.AirPeer` holding a lane of the shared
:class:`~swarmctl.sim.swarm.SimSwarm`. Every packet first advances the shared
:class:`~swarmctl.sim.firmware.timeline.FirmwareTimeline` to its arrival time (which fires due
log blocks, planner ticks and delayed echoes at their own times), then goes through the nRF
(``firmware.nrf``: safelink, side channel) and, if it reaches the STM32, to the service on its
port. Replies join the STM32's bounded CRTP TX queue (overflow is counted); for every radio
packet the nRF forwards — null pings included — the STM32 hands **one** queued packet to the
nRF ("one up, one down", crtp.md §2.4), and the nRF sends it in the ack of a later packet.
So a reply comes back two packets after its request, as on the real link.

Services (crtp.md §2-§9): link, platform, memory (``firmware.memory``), console, params,
log, commander, localization, high-level commander, supervisor; sensors, memories and decks
live in ``firmware.peripherals``. The 1 s radio-activity rule: a log block that fires when no
packet arrived for over 1 s resets the log system and flushes the TX queue. Param writes act
where the name says so (``firmware.effects``).

Pure: no clock, no IO; ``now`` is an argument and the caller serialises calls.
"""

from __future__ import annotations

import math
from collections import deque
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError, ProtocolError
from swarmctl.protocol import (
    HEADER_MASK,
    NULL_HEADER,
    CrtpPacket,
    Port,
)
from swarmctl.sim.firmware.commander import Commander
from swarmctl.sim.firmware.effects import apply_param_effects
from swarmctl.sim.firmware.hl import HighLevelCommander
from swarmctl.sim.firmware.localization import Localization
from swarmctl.sim.firmware.log import LogService
from swarmctl.sim.firmware.log_values import FirmwareLogSources, read_firmware_log
from swarmctl.sim.firmware.nrf import RSSI_SAMPLE, NrfAction, NrfRadio, SideChannel
from swarmctl.sim.firmware.param_table import FirmwareBuild, param_specs
from swarmctl.sim.firmware.params import ParamService, ParamStore
from swarmctl.sim.firmware.peripherals import Peripherals
from swarmctl.sim.firmware.platform import PlatformServices, boot_banner, console_packets
from swarmctl.sim.firmware.stats import (
    FirmwareCounters,
    FirmwareStatistics,
    IgnoreReason,
    Outcome,
)
from swarmctl.sim.firmware.supervisor import Supervisor
from swarmctl.sim.firmware.timeline import FirmwareTimeline

if TYPE_CHECKING:
    from swarmctl.protocol import ParamValue
    from swarmctl.sim.air import RadioPipe
    from swarmctl.sim.swarm import SimSwarm

__all__ = ["RADIO_ACTIVITY_TIMEOUT_S", "SimCrazyflie"]

#: A Crazyflie counts the radio as connected while a packet arrived this recently (§2.4).
RADIO_ACTIVITY_TIMEOUT_S = 1.0
#: RSSI the simulated link reports (radio.rssi, −dBm): a strong signal across a room.
_RSSI = float(RSSI_SAMPLE)


class SimCrazyflie:
    """One simulated Crazyflie on the air (see the module docstring).

    Args:
        swarm: the physics; this vehicle is lane ``index``.
        index: the lane.
        pipe: its radio channel, data rate and address (packed-item id = lowest address byte).
        timeline: the clock shared by every vehicle of ``swarm``; a new one when omitted.
        build: firmware build options (version string, HL commander, TX queue size).
    """

    def __init__(
        self,
        swarm: SimSwarm,
        index: int,
        pipe: RadioPipe,
        *,
        timeline: FirmwareTimeline | None = None,
        build: FirmwareBuild | None = None,
    ) -> None:
        self._swarm = swarm
        self._index = index
        self._build = FirmwareBuild() if build is None else build
        self._timeline = FirmwareTimeline(swarm) if timeline is None else timeline
        self._nrf = NrfRadio(pipe)
        model = swarm.vehicle_params(index)
        self._params = ParamService(ParamStore(param_specs(model, self._build, pipe.address)))
        self._log = LogService(self._build)
        self._commander = Commander(swarm, index, self.parameter)
        self._hl: HighLevelCommander | None = None
        if self._build.high_level_commander:
            self._hl = HighLevelCommander(
                swarm,
                index,
                self._commander,
                self.parameter,
                self._set_group_mask,
                lambda: self._devices.memory.trajectory,
            )
        self._supervisor = Supervisor(swarm, index, self._hl)
        self._devices = Peripherals(
            swarm, index, self._build.decks, pipe.address, self._float_param, self._timeline.now
        )
        kalman = self._devices.kalman
        self._localization = Localization(swarm, index, pipe.address, kalman)
        self._sources = FirmwareLogSources(
            swarm,
            index,
            self._float_param,
            self._localization,
            self._supervisor,
            kalman,
            self._radio,
            self._devices.read,
        )
        self._services = PlatformServices(self._build, self._supervisor, self.parameter)
        self._tx: deque[bytes] = deque()
        self._counters = FirmwareCounters()
        self._powered = True
        self._stm_running = True
        self._silent = False
        self._last_rx = -math.inf
        self._boot_time = self._timeline.now
        self._rx_unicast = self._rx_broadcast = 0
        self._banner_due = True
        self._params.reset()
        self._timeline.attach(self)

    # ------------------------------------------------------------------ reading

    @property
    def index(self) -> int:
        """This vehicle's lane in the swarm."""
        return self._index

    @property
    def swarm(self) -> SimSwarm:
        """The physics this firmware drives."""
        return self._swarm

    @property
    def pipe(self) -> RadioPipe:
        """Where the radio listens now (radio control can move it)."""
        return self._nrf.pipe

    @property
    def timeline(self) -> FirmwareTimeline:
        """The clock this firmware shares with the other vehicles of its swarm."""
        return self._timeline

    @property
    def boot_time(self) -> float:
        """When the firmware last booted (log timestamps count milliseconds from here)."""
        return self._boot_time

    @property
    def params(self) -> ParamStore:
        """The parameter store (values, TOC, CRC)."""
        return self._params.store

    @property
    def log(self) -> LogService:
        """The log subsystem (TOC, CRC, blocks)."""
        return self._log

    @property
    def thrust_locked(self) -> bool:
        """True until an RPYT packet with thrust 0 arrives after boot (crtp.md §4.1)."""
        return self._commander.thrust_locked

    @property
    def safelink_enabled(self) -> bool:
        """True while the host has safelink on."""
        return self._nrf.safelink_enabled

    @property
    def tx_queued(self) -> int:
        """Packets waiting in the STM32's CRTP TX queue."""
        return len(self._tx)

    def parameter(self, complete_name: str) -> ParamValue:
        """The current value of parameter ``group.name``.

        Raises:
            KeyError: for a name the TOC does not have.
        """
        return self._params.store.get(complete_name)

    def _float_param(self, complete_name: str) -> float:
        return float(self._params.store.get(complete_name))

    def statistics(self) -> FirmwareStatistics:
        """What this firmware did with its packets so far."""
        return self._counters.snapshot()

    def connected(self, now: float) -> bool:
        """The firmware's radio-activity test: a packet within the last second (§2.4)."""
        return now - self._last_rx <= RADIO_ACTIVITY_TIMEOUT_S

    # --------------------------------------------------------------- control

    def set_silent(self, silent: bool) -> None:
        """Stop (or resume) answering anything: the ``silent`` fault."""
        self._silent = silent

    def reboot(self, now: float) -> None:
        """Restart both chips at ``now``: ``F3 FE F0 01``, or the ``reboot`` fault."""
        self._nrf.reset()
        self._boot_stm(now)

    def reconfigure_radio(self, pipe: RadioPipe) -> None:
        """Store another radio address/channel, as writing the radio config to EEPROM does.

        The ``same_address`` fault uses it to put this vehicle on another one's pipe.
        """
        self._nrf.reconfigure(pipe)
        self._localization.my_id = pipe.address & 0xFF

    def _boot_stm(self, now: float) -> None:
        self._swarm.reboot(self._index)
        self._stm_running = True
        self._boot_time = now
        self._params.reset()
        self._apply_params(tuple(range(len(self._params.store.specs))))  # RAM gains are gone
        self._log.reset()
        self._commander.reset()
        if self._hl is not None:
            self._hl.reset()
        self._localization.reset()
        self._devices.reboot(now)
        self._tx.clear()
        self._services.reset()
        self._rx_unicast = self._rx_broadcast = 0
        self._banner_due = True
        self._counters.reboots += 1

    # ---------------------------------------------------------------- AirPeer

    def on_unicast(self, packet: bytes, now: float) -> bytes | None:
        """Receive one unicast radio packet; return the ack payload (None when silent)."""
        self._timeline.advance(now)
        if self._silent or not self._powered:
            return None
        counters = self._counters
        counters.unicast_packets += 1
        self._last_rx = max(self._last_rx, now)
        reception = self._nrf.receive(bytes(packet))
        if reception.duplicate:
            counters.ignore(IgnoreReason.DUPLICATE)
        if reception.side is not None:
            self._count_side(reception.side)
        if reception.action is not None:
            self._act(reception.action, now)
        if reception.stm_exchange and self._stm_running:
            self._rx_unicast += 1
            if self._banner_due:
                self._banner_due = False
                self._queue_text(boot_banner(self._build, int(self.parameter("cpu.id2"))))
            if self._tx and self._nrf.can_queue():
                self._nrf.queue_downlink(self._tx.popleft())
        if reception.crtp is not None:
            if self._stm_running:
                self._dispatch(reception.crtp, now)
            else:
                counters.ignore(IgnoreReason.STM_OFF)
        return reception.ack

    def on_broadcast(self, packet: bytes, now: float) -> None:
        """Receive one broadcast radio packet: no safelink, no ack (crtp.md §1.7)."""
        self._timeline.advance(now)
        if self._silent or not self._powered:
            return
        self._counters.broadcast_packets += 1
        self._last_rx = max(self._last_rx, now)
        if not self._stm_running:
            self._counters.ignore(IgnoreReason.STM_OFF)
            return
        self._rx_broadcast += 1
        if not packet:
            self._counters.ignore(IgnoreReason.MALFORMED)
        elif packet[0] & HEADER_MASK == NULL_HEADER:
            self._counters.ignore(IgnoreReason.NULL_PACKET)
        else:
            self._dispatch(bytes(packet), now)

    # ------------------------------------------------------------ TimedService

    def next_deadline(self) -> float | None:
        """The earliest firmware timer: a log block, a planner tick or a delayed echo."""
        # Called for every packet of every vehicle (``FirmwareTimeline.advance``): no lists.
        earliest: float | None = None
        due_ms = self._log.next_due_ms()
        if due_ms is not None:
            earliest = self._boot_time + due_ms / 1000.0
        if self._hl is not None:
            tick = self._hl.next_deadline()
            if tick is not None and (earliest is None or tick < earliest):
                earliest = tick
        deck = self._devices.next_deadline()
        if deck is not None and (earliest is None or deck < earliest):
            earliest = deck
        echo = self._services.next_deadline()
        if echo is not None and (earliest is None or echo < earliest):
            earliest = echo
        return earliest

    def on_deadline(self, t: float) -> None:
        """Fire everything due at ``t`` (the swarm stands at ``t``)."""
        now_ms = self._ms(t)
        for block in self._log.due(now_ms):
            if not self.connected(t):
                # log.c logRunBlock: no radio for 1 s → reset logging, flush the queues.
                self._log.reset()
                self._tx.clear()
                self._counters.log_resets += 1
                break
            self._queue_log(block, now_ms)
        if self._hl is not None:
            tick = self._hl.next_deadline()
            if tick is not None and tick <= t:
                self._hl.tick(t)
        self._devices.on_deadline(t)
        for echo in self._services.due(t):
            self._queue(echo)

    # --------------------------------------------------------------- internals

    def _ms(self, t: float) -> int:
        """Milliseconds since boot (the FreeRTOS tick the log timestamps use)."""
        return max(math.floor((t - self._boot_time) * 1000.0 + 1e-6), 0)

    def _queue(self, packet: CrtpPacket) -> bool:
        if len(self._tx) >= self._build.tx_queue_size:
            self._counters.tx_overflows += 1
            return False
        self._tx.append(packet.encode())
        return True

    def _queue_log(self, block: int, now_ms: int) -> None:
        if self._queue(self._log.sample(block, now_ms, self._read)):
            self._counters.log_packets += 1

    def _queue_text(self, text: str) -> None:
        for packet in console_packets(text):
            self._queue(packet)

    def _count_side(self, side: SideChannel) -> None:
        reasons = {
            SideChannel.NULL: IgnoreReason.NULL_PACKET,
            SideChannel.P2P: IgnoreReason.P2P,
            SideChannel.MALFORMED: IgnoreReason.MALFORMED,
        }
        if side in reasons:
            self._counters.ignore(reasons[side])
        else:
            self._counters.side_channel += 1

    def _act(self, action: NrfAction, now: float) -> None:
        if action is NrfAction.REBOOT_FIRMWARE:
            self.reboot(now)
        elif action is NrfAction.REPORT_VBAT:
            self._nrf.queue_downlink(self._nrf.vbat_reply(float(self._swarm.vbat[self._index])))
        elif action is NrfAction.STM_ON:
            if not self._stm_running:
                self._boot_stm(now)
        else:  # bootloader, STM off, all off: the STM32 stops and the motors with it
            self._swarm.emergency_stop(self._index)
            self._stm_running = False
            self._log.reset()
            self._tx.clear()
            self._powered = action is not NrfAction.ALL_OFF

    def _read(self, name: str) -> float:
        """The value of log variable ``name`` now."""
        return read_firmware_log(self._sources, name, self._timeline.now)

    def _radio(self, item: str) -> float:
        counts = {"numRxUc": self._rx_unicast, "numRxBc": self._rx_broadcast}
        if item in counts:
            return float(counts[item] & 0xFFFF)
        return _RSSI if item == "rssi" else float(self.connected(self._timeline.now))

    def _set_group_mask(self, mask: int) -> None:
        self._params.store.set("hlCommander.groupmask", mask & 0xFF)

    # ------------------------------------------------------------------ routing

    def _dispatch(self, raw: bytes, now: float) -> None:
        """Hand one CRTP packet to its service and queue the replies."""
        counters = self._counters
        try:
            packet = CrtpPacket.decode(raw)
        except DecodeError:
            too_long = len(raw) > 31
            counters.ignore(IgnoreReason.MALFORMED if too_long else IgnoreReason.UNKNOWN_PORT)
            return
        counters.crtp_packets += 1
        try:
            outcome = self._route(packet, now)
        except ProtocolError:
            outcome = Outcome.ignore(IgnoreReason.MALFORMED)
        if outcome.ignored is not None:
            counters.ignore(outcome.ignored)
        for reply in outcome.replies:
            if self._queue(reply):
                counters.replies_queued += 1

    def _route(self, packet: CrtpPacket, now: float) -> Outcome:
        port, channel, data = packet.port, packet.channel, packet.data
        if port is Port.PARAM:
            result = self._params.handle(channel, data)
            self._apply_params(result.changed)
            return result.outcome
        if port is Port.LOG:
            outcome, once = self._log.handle(channel, data, self._ms(now))
            replies = list(outcome.replies)
            replies += [self._log.sample(block, self._ms(now), self._read) for block in once]
            self._counters.log_packets += len(once)
            return Outcome(tuple(replies), outcome.ignored)
        if port is Port.COMMANDER:
            if channel != 0:
                return Outcome.ignore(IgnoreReason.UNKNOWN_CHANNEL)
            return self._commander.rpyt(data, now)
        if port is Port.GENERIC_SETPOINT:
            if channel == 0:
                return self._commander.generic(data, now)
            if channel == 1:
                outcome = self._commander.notify_stop(data)
                if self._hl is not None:
                    self._hl.wake(now)
                return outcome
            return Outcome.ignore(IgnoreReason.UNKNOWN_CHANNEL)
        if port is Port.LOCALIZATION:
            return self._localization.handle(channel, data, now)
        if port is Port.SUPERVISOR:
            return self._supervisor.handle(channel, data, now)
        if port is Port.HIGH_LEVEL and self._hl is not None:
            if channel != 0:
                return Outcome.ignore(IgnoreReason.UNKNOWN_CHANNEL)
            return self._hl.handle(data, now)
        if port is Port.LINK:
            return self._services.link(channel, data, now)
        if port is Port.PLATFORM:
            return self._services.platform(channel, data, now)
        if port is Port.MEMORY:
            return self._devices.memory.handle(channel, data)
        return Outcome.ignore(IgnoreReason.UNKNOWN_PORT)

    def _apply_params(self, changed: tuple[int, ...]) -> None:
        """Make written parameters act where their names say so (``firmware_effects``)."""
        self._devices.written(self._params.store, changed, self._timeline.now)
        effects = apply_param_effects(
            self._params.store, changed, self._swarm, self._index, self._supervisor.bitfield()
        )
        self._queue_text(effects.console)
        for _ in range(effects.refused):
            self._counters.ignore(IgnoreReason.UNSUPPORTED)
