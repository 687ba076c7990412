"""The simulated Crazyflie's nRF51 radio chip: safelink, the ``F3`` side channel, the pipe.

Everything a Crazyflie decides before a packet reaches the STM32 happens here (crtp.md §2.3,
§2.5): the safelink handshake and counters (``VehicleSafelink`` from the protocol core, which
also owns the nRF's 8-deep downlink queue), radio control (channel / data rate / power, which
move the vehicle to another pipe), the bootloader and power commands (``F3 FE ..``), and P2P.
What the STM32 must do — reboot, power its half off, answer a battery query — comes back as an
:class:`NrfAction` for the firmware to carry out, because only it holds the physics.

An ack with nothing to carry is not the bare ``F3`` header: the released nRF firmware is built
with ``RSSI_ACK_PACKET`` and fills it as ``[F3|down, 01, rssi]``, the signal strength (−dBm)
it sampled on the packet it acks. cflib's radio link statistics read the uplink RSSI from
exactly these acks.

"One up, one down" (crtp.md §2.4): the STM32 hands one downlink packet to the nRF for every
radio packet the nRF forwards to it, null pings included; ``stm_exchange`` says whether this
packet was such a forward. Pure: no time, no IO.
"""

from __future__ import annotations

import enum
import struct
from collections import deque
from dataclasses import dataclass, replace

from swarmctl.model import DataRate
from swarmctl.protocol import (
    HEADER_MASK,
    NULL_HEADER,
    VehicleSafelink,
    is_safelink_handshake,
)
from swarmctl.sim.air import RadioPipe
from swarmctl.sim.firmware.bootloader import (
    BOOTLOADER_CHANNEL,
    BOOTLOADER_DATARATE,
    bootloader_address,
    bootloader_answer,
)

__all__ = [
    "NRF_QUEUE_CAPACITY",
    "RSSI_SAMPLE",
    "NrfAction",
    "NrfRadio",
    "NrfReception",
    "SideChannel",
]

#: Downlink packets the nRF can hold (crtp.md §2.4: 8-deep RX and TX queues).
NRF_QUEUE_CAPACITY = 8
#: The nRF's RSSI sample (−dBm) on every packet: a strong signal across a room (the same
#: figure the ``radio.rssi`` log variable reports).
RSSI_SAMPLE = 40
#: Second byte of the RSSI ack (``F3 01 rssi``).
_RSSI_ACK = 0x01
#: Highest channel the nRF accepts from radio control (crtp.md §1.5: 2400 + 0..125 MHz).
_MAX_CHANNEL = 125

# Bootloader / power command bytes after ``F3 FE`` (crtp.md §2.3).
_CMD_RESET_INIT = 0xFF
_CMD_RESET = 0xF0
_CMD_ALL_OFF = 0x01
_CMD_STM_OFF = 0x02
_CMD_STM_ON = 0x03
_CMD_GET_VBAT = 0x04
_CMD_LED_ON = 0x05
_CMD_LED_OFF = 0x06
_RADIO_CONTROL = 0x03
_BOOTLOADER = 0xFE
_RADIO_CHANNEL, _RADIO_DATARATE, _RADIO_POWER = 1, 2, 3
_VBAT_REPLY = struct.Struct("<BBBf")
_DATARATES = frozenset(int(rate) for rate in DataRate)


class SideChannel(enum.Enum):
    """What kind of ``F3``-class packet the nRF consumed (for the firmware's statistics)."""

    NULL = "null packet"
    RADIO_CONTROL = "radio control"
    BOOTLOADER = "bootloader/power command"
    P2P = "P2P packet"
    MALFORMED = "malformed side-channel packet"


class NrfAction(enum.Enum):
    """Something the nRF asks the STM32 side (the firmware) to do."""

    REBOOT_FIRMWARE = "reboot into the firmware"
    REBOOT_BOOTLOADER = "reboot into the bootloader"
    ALL_OFF = "power everything off"
    STM_OFF = "power the STM32 off"
    STM_ON = "power the STM32 on"
    REPORT_VBAT = "report the battery voltage"


@dataclass(frozen=True, slots=True)
class NrfReception:
    """The nRF's verdict on one unicast radio packet.

    ``ack`` goes back to the dongle; ``crtp`` is the CRTP packet to hand to the STM32's
    services (None for duplicates, null pings and side-channel commands); ``stm_exchange``
    is True when the STM32 saw a radio packet and may hand back one downlink packet;
    ``side`` names a consumed ``F3``-class packet; ``action`` is work for the firmware.
    """

    ack: bytes
    crtp: bytes | None = None
    stm_exchange: bool = False
    side: SideChannel | None = None
    action: NrfAction | None = None
    duplicate: bool = False


class NrfRadio:
    """One Crazyflie's nRF51 (crtp.md §2.3-§2.5; see the module docstring).

    Args:
        pipe: the configured channel, data rate and address (restored on every reboot).
        rssi: the RSSI sample (−dBm) the empty acks carry.
    """

    def __init__(self, pipe: RadioPipe, *, rssi: int = RSSI_SAMPLE) -> None:
        self._configured = pipe
        self._pipe = pipe
        self._safelink = VehicleSafelink(queue_capacity=NRF_QUEUE_CAPACITY)
        self._rssi = rssi
        self._in_bootloader = False
        self._boot_replies: deque[bytes] = deque()
        self.flash_refusals = 0
        """Flash writes the bootloader refused (flashing is not simulated)."""

    @property
    def pipe(self) -> RadioPipe:
        """Where the radio listens now (radio control can move it)."""
        return self._pipe

    @property
    def safelink_enabled(self) -> bool:
        """True while the host has safelink on."""
        return self._safelink.enabled

    @property
    def queued(self) -> int:
        """Downlink packets waiting in the nRF."""
        return self._safelink.queued

    @property
    def device_address(self) -> bytes:
        """A 6-byte chip address, as the reset-init reply carries (derived from the pipe)."""
        return self._configured.address.to_bytes(6, "little")

    @property
    def in_bootloader(self) -> bool:
        """True between a reset into the bootloader and the reset back into the firmware."""
        return self._in_bootloader

    def reset(self) -> None:
        """Power-on state: safelink off, empty queue, the configured pipe, the firmware."""
        self._pipe = self._configured
        self._safelink = VehicleSafelink(queue_capacity=NRF_QUEUE_CAPACITY)
        self._in_bootloader = False
        self._boot_replies.clear()

    def _enter_bootloader(self) -> None:
        address = bootloader_address(self.device_address)
        self._pipe = RadioPipe(BOOTLOADER_CHANNEL, BOOTLOADER_DATARATE, address)
        self._boot_replies.clear()
        self._in_bootloader = True

    def reconfigure(self, pipe: RadioPipe) -> None:
        """Listen on ``pipe`` from now on and after every reboot (a changed radio config)."""
        self._configured = pipe
        self._pipe = pipe

    def can_queue(self) -> bool:
        """True when the downlink queue has room for one more packet."""
        return self._safelink.can_queue()

    def queue_downlink(self, packet: bytes) -> bool:
        """Append a downlink packet; False when the queue is full."""
        return self._safelink.queue_downlink(packet)

    def vbat_reply(self, volts: float) -> bytes:
        """The ``F3 FE 04 <f32>`` answer to a battery query (crtp.md §2.3)."""
        return _VBAT_REPLY.pack(NULL_HEADER, _BOOTLOADER, _CMD_GET_VBAT, volts)

    def receive(self, packet: bytes) -> NrfReception:
        """Handle one unicast packet addressed to this radio."""
        if self._in_bootloader:
            return self._bootloader_mode(packet)
        reception = self._safelink.on_unicast(packet)
        ack, delivered = self._with_rssi(reception.ack), reception.delivered
        if delivered is None:
            duplicate = bool(packet) and not is_safelink_handshake(packet)
            return NrfReception(ack=ack, duplicate=duplicate)
        if delivered[0] & HEADER_MASK != NULL_HEADER:
            return NrfReception(ack=ack, crtp=delivered, stm_exchange=True)
        return self._side_channel(delivered, ack)

    def _bootloader_mode(self, packet: bytes) -> NrfReception:
        """The bootloader: plain ESB (no safelink: a handshake gets no echo, so cflib leaves it
        off), ``FF``-headed commands only, each ack carrying the next reply or nothing."""
        # The ack leaves before the packet is handled: a reply rides on the next one.
        ack = self._boot_replies.popleft() if self._boot_replies else b""
        if packet and packet[0] & HEADER_MASK == NULL_HEADER and not is_safelink_handshake(packet):
            answer = bootloader_answer(packet, self.device_address, self.device_address * 2)
            if answer.reply is not None and len(self._boot_replies) < NRF_QUEUE_CAPACITY:
                self._boot_replies.append(answer.reply)
            self.flash_refusals += answer.flash_refused
            action = NrfAction.REBOOT_FIRMWARE if answer.to_firmware else None
            return NrfReception(ack=ack, side=SideChannel.BOOTLOADER, action=action)
        if packet and packet[0] & HEADER_MASK != NULL_HEADER:
            return NrfReception(ack=ack, crtp=packet)  # the STM32 is not running: dropped
        return NrfReception(ack=ack)

    def _with_rssi(self, ack: bytes) -> bytes:
        """A bare ``F3``/``F7`` empty ack as the nRF sends it: with the RSSI sample."""
        if len(ack) == 1 and ack[0] & HEADER_MASK == NULL_HEADER:
            return bytes((ack[0], _RSSI_ACK, self._rssi))
        return ack

    def _side_channel(self, packet: bytes, ack: bytes) -> NrfReception:
        if len(packet) == 1:
            return NrfReception(ack=ack, stm_exchange=True, side=SideChannel.NULL)
        command = packet[1]
        if command == _BOOTLOADER:
            return self._bootloader(packet, ack)
        if command == _RADIO_CONTROL:
            return NrfReception(ack=ack, side=self._radio_control(packet))
        if command & 0xF0 == 0x80:
            return NrfReception(ack=ack, side=SideChannel.P2P)
        # Any other null-class packet goes to the STM32, whose CRTP layer drops it (§2.3).
        return NrfReception(ack=ack, stm_exchange=True, side=SideChannel.NULL)

    def _radio_control(self, packet: bytes) -> SideChannel:
        if len(packet) < 4:
            return SideChannel.MALFORMED
        what, value = packet[2], packet[3]
        if what == _RADIO_CHANNEL and value <= _MAX_CHANNEL:
            self._pipe = replace(self._pipe, channel=value)
        elif what == _RADIO_DATARATE and value in _DATARATES:
            self._pipe = replace(self._pipe, datarate=DataRate(value))
        elif what != _RADIO_POWER:
            return SideChannel.MALFORMED
        return SideChannel.RADIO_CONTROL

    def _bootloader(self, packet: bytes, ack: bytes) -> NrfReception:
        side = SideChannel.BOOTLOADER
        if len(packet) < 3:
            return NrfReception(ack=ack, side=SideChannel.MALFORMED)
        command = packet[2]
        if command == _CMD_RESET_INIT:
            reply = bytes((NULL_HEADER, _BOOTLOADER, _CMD_RESET_INIT)) + self.device_address
            self.queue_downlink(reply)
            return NrfReception(ack=ack, side=side)
        if command == _CMD_RESET:
            if len(packet) != 4:  # the reset command must be exactly 4 bytes (crtp.md §2.3)
                return NrfReception(ack=ack, side=SideChannel.MALFORMED)
            if not packet[3]:
                self._enter_bootloader()
                return NrfReception(ack=ack, side=side, action=NrfAction.REBOOT_BOOTLOADER)
            return NrfReception(ack=ack, side=side, action=NrfAction.REBOOT_FIRMWARE)
        actions = {
            _CMD_ALL_OFF: NrfAction.ALL_OFF,
            _CMD_STM_OFF: NrfAction.STM_OFF,
            _CMD_STM_ON: NrfAction.STM_ON,
            _CMD_GET_VBAT: NrfAction.REPORT_VBAT,
        }
        if command in actions:
            return NrfReception(ack=ack, side=side, action=actions[command])
        if command in (_CMD_LED_ON, _CMD_LED_OFF):
            return NrfReception(ack=ack, side=side)
        return NrfReception(ack=ack, side=SideChannel.MALFORMED)
