"""The blocking Crazyradio driver: vendor requests, bulk transfers, a cache, drains, scans.

``Crazyradio`` configures a dongle with vendor control requests, sends radio packets as a bulk
OUT followed by a bulk IN and decodes the answers with ``swarmctl.protocol.crazyradio``
(crtp.md §1). It remembers every setting it sent and skips a request whose value the dongle
already has, so moving between vehicles costs only the control transfers that really change
something (≈1 ms each, crtp.md §12); on a Crazyradio 2.0 in inline mode the target travels
inside each OUT frame and costs nothing at all (crtp.md §1.9).

``drain`` reads and discards stale IN data. A reply that missed its read stays in the dongle
and would be taken for the next vehicle's reply — the seed's packet swap (seed.md "Radio
findings") — so ``drain_if_needed`` drains after any transaction that could have left one.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

import usb.core
import usb.util

from swarmctl.errors import DecodeError, EncodeError, RadioError, RadioTimeout
from swarmctl.model import DEFAULT_ADDRESS, DataRate
from swarmctl.protocol.crazyradio import (
    ENDPOINT_IN,
    ENDPOINT_OUT,
    MAX_ARC,
    MAX_CHANNEL,
    MAX_RADIO_PAYLOAD,
    USB_MAX_PACKET,
    ControlRequest,
    InlineAckFrame,
    InlineMode,
    InlineOutFrame,
    RadioAck,
    RadioModel,
    RadioPower,
    ScanResult,
    VendorRequest,
    ard_value_for_ack_bytes,
    ard_value_for_delay_us,
    encode_address,
)
from swarmctl.radio.crazyradio._usb import (
    PYUSB_ERRORS,
    CrazyradioInfo,
    default_backend,
    select_device,
    still_present,
    translate_error,
    translated,
)

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["DEFAULT_TIMEOUT_MS", "DRAIN_TIMEOUT_MS", "Crazyradio", "CrazyradioStatistics"]

#: cflib and the firmware docs use 1 s for every transfer (crtp.md §1.1): far above the worst
#: transaction (≈12 ms at 250K with ARC 3, crtp.md §2.5), so a timeout means real trouble.
DEFAULT_TIMEOUT_MS = 1000
#: A drain read waits this long for stale data that is already in the dongle.
DRAIN_TIMEOUT_MS = 1
#: After an IN timeout the late reply may still be on its way: wait out a worst-case transaction.
_STALE_TIMEOUT_MS = 20
_MAX_DRAIN_FRAMES = 64
#: What a failed vendor request is called in its error ("Crazyradio SET_RADIO_ADDRESS").
_REQUEST_WHAT = {int(request): f"Crazyradio {request.name}" for request in VendorRequest}
#: Distinct vendor requests / addresses a driver keeps built (one per vehicle, normally).
_REQUEST_CACHE_SIZE = 256


def _request_what(code: int) -> str:
    what = _REQUEST_WHAT.get(code)
    return what if what is not None else f"Crazyradio {VendorRequest(code).name}"


@dataclass(frozen=True, slots=True)
class CrazyradioStatistics:
    """Counters of one open dongle (design.md lesson 10)."""

    control_transfers: int
    skipped_requests: int
    """Requests not sent because the dongle already had that value."""
    packets: int
    acks: int
    no_acks: int
    timeouts: int
    drained_frames: int


class Crazyradio:
    """One open Crazyradio dongle; blocking calls, one caller at a time (see module docstring)."""

    def __init__(self, device: Any, info: CrazyradioInfo, backend: object, timeout_ms: int) -> None:
        """Wrap an already configured and claimed pyusb device; use ``Crazyradio.open``."""
        self._device: Any = device
        self._backend = backend
        self.info = info
        self.timeout_ms = timeout_ms
        self._cache: dict[VendorRequest, int | bytes] = {}
        """What the dongle is known to have, by request (absent = unknown)."""
        self._target = (2, DataRate.RATE_2M, DEFAULT_ADDRESS)
        self._arc = 3
        self._inline = InlineMode.OFF
        self._needs_drain = False
        self._last_timed_out = False
        self._counts = {f.name: 0 for f in fields(CrazyradioStatistics)}
        self._requests: dict[tuple[VendorRequest, int, bytes], ControlRequest] = {}
        """Vendor requests already built, by (request, value, data)."""
        self._addresses: dict[int, bytes] = {}
        self._acks: dict[bytes, RadioAck] = {}
        """Legacy IN transfers already decoded (records are immutable, answers repeat)."""
        """Addresses already checked and encoded (the vehicles of this dongle, normally)."""

    # -- opening and closing -----------------------------------------------------------------

    @classmethod
    def open(
        cls,
        index: int | None = None,
        serial: str | None = None,
        backend: object | None = None,
        *,
        timeout_ms: int = DEFAULT_TIMEOUT_MS,
    ) -> Crazyradio:
        """Open a dongle by index (default 0) or serial and put it into a known state.

        Every setting is sent once (2M, channel 2, carrier off, address E7E7E7E7E7, 0 dBm,
        ARC 3, ARD for 32-byte acks, ack on — what cflib does too), then stale IN data is
        drained, so nothing a previous program left behind leaks into our first reply.

        Raises:
            RadioNotFound: no such dongle (or no USB backend).
            RadioPermissionError: the OS refused access (the message gives the udev rule).
            RadioBusy: another program holds the dongle.
            RadioError: any other USB failure.
        """
        backend = default_backend() if backend is None else backend
        device, info = select_device(backend, index, serial)
        with translated(f"opening Crazyradio {info.index}"):
            device.set_configuration(1)
            usb.util.claim_interface(device, 0)
        radio = cls(device, info, backend, timeout_ms)
        try:
            radio.reset_settings()
            radio.drain()
        except RadioError:
            radio.close()
            raise
        return radio

    def close(self) -> None:
        """Release the dongle; safe to call twice and after an unplug."""
        if self._device is not None:
            usb.util.dispose_resources(self._device)
            self._device = None

    def __enter__(self) -> Crazyradio:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    @property
    def model(self) -> RadioModel:
        """PA or CR2 (identification rule in ``swarmctl.protocol.crazyradio``)."""
        return self.info.model

    def _present(self) -> bool:
        """Whether our dongle still enumerates (tells an unplug from a stall)."""
        return still_present(self._backend, self.info)

    def _live_device(self) -> Any:
        if self._device is None:
            raise RadioError(f"Crazyradio {self.info.index} is closed")
        return self._device

    # -- control requests --------------------------------------------------------------------

    def _control(self, request: ControlRequest) -> bytes:
        device = self._live_device()
        # Plain try/except rather than ``translated``: a vehicle switch on a PA sends one of
        # these per transaction, and the generator context manager cost more than the rest.
        try:
            self._counts["control_transfers"] += 1
            if request.is_in:
                answer = device.ctrl_transfer(
                    request.request_type, request.request, request.value, request.index,
                    request.length, self.timeout_ms,
                )  # fmt: skip
                return bytes(answer)
            device.ctrl_transfer(
                request.request_type, request.request, request.value, request.index,
                request.data, self.timeout_ms,
            )  # fmt: skip
        except PYUSB_ERRORS as exc:
            raise translate_error(exc, _request_what(request.request), self._present) from exc
        return b""

    def _set(self, request: VendorRequest, value: int = 0, data: bytes = b"") -> bool:
        """Send a setting unless the dongle already has it; returns whether it was sent."""
        wanted: int | bytes = data if data else value
        if self._cache.get(request) == wanted:
            self._counts["skipped_requests"] += 1
            return False
        self._cache.pop(request, None)  # unknown until the request succeeds
        # Settings repeat (two vehicles on a dongle alternate two addresses), and a request
        # record is immutable: build each distinct one once.
        key = (request, value, data)
        control = self._requests.get(key)
        if control is None:
            if len(self._requests) >= _REQUEST_CACHE_SIZE:
                self._requests.clear()  # a software scan walks every channel: stay bounded
            control = self._requests[key] = ControlRequest.vendor_out(request, value, 0, data)
        self._control(control)
        self._cache[request] = wanted
        if request in _LEAVES_INLINE_MODE:
            self._cache[VendorRequest.SET_INLINE_MODE] = self._inline = InlineMode.OFF
        return True

    def set_channel(self, channel: int) -> bool:
        """Select channel 0-125 (2400 + channel MHz); returns whether a request was sent."""
        _check_channel(channel)
        sent = self._set(VendorRequest.SET_RADIO_CHANNEL, channel)
        self._target = (channel, self._target[1], self._target[2])
        return sent

    def _encoded_address(self, address: int) -> bytes:
        encoded = self._addresses.get(address)
        if encoded is None:
            if len(self._addresses) >= _REQUEST_CACHE_SIZE:
                self._addresses.clear()
            encoded = self._addresses[address] = encode_address(address)
        return encoded

    def set_address(self, address: int) -> bool:
        """Select a 40-bit address (sent most significant byte first)."""
        sent = self._set(VendorRequest.SET_RADIO_ADDRESS, data=self._encoded_address(address))
        self._target = (self._target[0], self._target[1], address)
        return sent

    def set_datarate(self, datarate: DataRate) -> bool:
        """Select 250K, 1M or 2M (the CR2 stays silent at 250K)."""
        datarate = DataRate(datarate)
        sent = self._set(VendorRequest.SET_DATA_RATE, int(datarate))
        self._target = (self._target[0], datarate, self._target[2])
        return sent

    def set_power(self, power: RadioPower) -> bool:
        """Select the transmit power code 0-3."""
        return self._set(VendorRequest.SET_RADIO_POWER, int(RadioPower(power)))

    def set_arc(self, retries: int) -> bool:
        """Automatic retransmissions per packet, 0-15."""
        if not 0 <= retries <= MAX_ARC:
            raise EncodeError(f"ARC: expected 0..{MAX_ARC}, got {retries}")
        sent = self._set(VendorRequest.SET_RADIO_ARC, retries)
        self._arc = retries
        return sent

    def set_ard_us(self, delay_us: float) -> bool:
        """Wait ``delay_us`` for each ack (250-4000 µs in 250 µs steps, rounded down)."""
        return self._set(VendorRequest.SET_RADIO_ARD, ard_value_for_delay_us(delay_us))

    def set_ard_bytes(self, ack_bytes: int) -> bool:
        """Let the dongle size the ack wait for ``ack_bytes``-long acks (0x80 | n)."""
        return self._set(VendorRequest.SET_RADIO_ARD, ard_value_for_ack_bytes(ack_bytes))

    def set_ack_enable(self, enabled: bool) -> bool:
        """Wait for acks (on) or send fire-and-forget (off: broadcasts)."""
        return self._set(VendorRequest.ACK_ENABLE, int(enabled))

    def set_cont_carrier(self, enabled: bool) -> bool:
        """Radio test mode: a continuous carrier, no packets."""
        return self._set(VendorRequest.SET_CONT_CARRIER, int(enabled))

    def set_inline_mode(self, mode: InlineMode) -> bool:
        """CR2 only: carry channel, rate and address inside every OUT frame (crtp.md §1.9).

        Raises:
            RadioError: on a PA, which has no inline mode.
        """
        mode = InlineMode(mode)
        if self.model is not RadioModel.CR2 and mode is not InlineMode.OFF:
            raise RadioError(f"Crazyradio {self.info.index} is a PA: it has no inline mode")
        if self.model is not RadioModel.CR2:
            return False
        sent = self._set(VendorRequest.SET_INLINE_MODE, int(mode))
        self._inline = mode
        return sent

    def set_packet_loss_simulation(self, uplink_percent: int, ack_percent: int) -> None:
        """CR2 only: make the dongle itself drop packets and acks (0x30, crtp.md §1.9).

        Raises:
            RadioError: on a PA, where request 0x30 means raw register access instead.
        """
        if self.model is not RadioModel.CR2:
            raise RadioError(f"Crazyradio {self.info.index} is a PA: it has no loss simulation")
        for percent in (uplink_percent, ack_percent):
            if not 0 <= percent <= 100:
                raise EncodeError(f"loss percent: expected 0..100, got {percent}")
        data = bytes((uplink_percent, ack_percent))
        self._control(
            ControlRequest.vendor_out(VendorRequest.SET_PACKET_LOSS_SIMULATION, data=data)
        )

    @property
    def inline_mode(self) -> InlineMode:
        """The inline mode the dongle is in."""
        return self._inline

    @property
    def target(self) -> tuple[int, DataRate, int]:
        """The (channel, data rate, address) the next packet goes to."""
        return self._target

    @property
    def arc(self) -> int:
        """The retransmission count in effect."""
        return self._arc

    def reset_settings(self) -> None:
        """Forget what the dongle is believed to have and send every default again."""
        self._cache.clear()
        self.set_datarate(DataRate.RATE_2M)
        self.set_channel(2)
        self.set_cont_carrier(False)
        self.set_address(DEFAULT_ADDRESS)
        self.set_power(RadioPower.ZERO_DBM)
        self.set_arc(3)
        self.set_ard_bytes(MAX_RADIO_PAYLOAD)
        self.set_ack_enable(True)
        self._cache[VendorRequest.SET_INLINE_MODE] = self._inline = InlineMode.OFF

    def configure(self, channel: int, datarate: DataRate, address: int) -> int:
        """Aim at one vehicle; returns how many control transfers that cost (0 when unchanged).

        In CR2 inline mode nothing is sent: the target rides in every following OUT frame.
        """
        if self._inline is not InlineMode.OFF:
            _check_channel(channel)
            self._encoded_address(address)
            self._target = (channel, DataRate(datarate), address)
            return 0
        target = self._target
        if target[0] == channel and target[1] == datarate:
            cache = self._cache
            if (
                cache.get(VendorRequest.SET_RADIO_CHANNEL) == channel
                and cache.get(VendorRequest.SET_DATA_RATE) == datarate
            ):
                # The usual switch between the vehicles of one dongle: only the address may
                # differ. The two skipped requests count as ``set_*`` would count them.
                self._counts["skipped_requests"] += 2
                return self.set_address(address)
        sent = self.set_datarate(datarate) + self.set_channel(channel)
        return sent + self.set_address(address)

    # -- bulk transfers ----------------------------------------------------------------------

    def _write(self, data: bytes) -> None:
        device = self._live_device()
        try:
            device.write(ENDPOINT_OUT, data, self.timeout_ms)
        except PYUSB_ERRORS as exc:
            raise translate_error(exc, "Crazyradio bulk OUT", self._present) from exc
        self._counts["packets"] += 1

    def _read(self, timeout_ms: int) -> bytes:
        device = self._live_device()
        try:
            return bytes(device.read(ENDPOINT_IN, USB_MAX_PACKET, timeout_ms))
        except PYUSB_ERRORS as exc:
            raise translate_error(exc, "Crazyradio bulk IN", self._present) from exc

    def _inline_frame(self, packet: bytes, ack: bool) -> bytes:
        channel, rate, address = self._target
        frame = InlineOutFrame(channel, rate, address, packet, ack_enabled=ack).encode()
        # The firmware keeps a frame's settings as if they had been set by request (§1.9).
        self._cache[VendorRequest.SET_RADIO_CHANNEL] = channel
        self._cache[VendorRequest.SET_DATA_RATE] = int(rate)
        self._cache[VendorRequest.SET_RADIO_ADDRESS] = self._encoded_address(address)
        self._cache[VendorRequest.ACK_ENABLE] = int(ack)
        return frame

    def send(self, packet: bytes) -> RadioAck:
        """Send one packet to the configured target and return the dongle's answer.

        A lost packet is ``RadioAck(ack=False)`` with ``retries`` = the ARC in effect (every
        retry was used, as cflib reports it).

        Raises:
            EncodeError: for an empty packet or one over 32 bytes.
            RadioTimeout: when the dongle produced no answer within ``timeout_ms``.
            DecodeError: when the answer is not a valid IN transfer (drain, then go on).
            RadioUnplugged, RadioError: on USB failures.
        """
        _check_packet(packet)
        inline = self._inline
        if inline is InlineMode.OFF:
            if self._cache.get(VendorRequest.ACK_ENABLE) != 1:
                self.set_ack_enable(True)
            self._write(packet)
        else:
            self._write(self._inline_frame(packet, ack=True))
        try:
            answer = self._read(self.timeout_ms)
        except RadioTimeout:
            self._needs_drain, self._last_timed_out = True, True
            self._counts["timeouts"] += 1
            raise
        try:
            if inline is InlineMode.OFF:
                # Most answers repeat (an empty ack, a safelink toggle): decode each once.
                result = self._acks.get(answer)
                if result is None:
                    if len(self._acks) >= _REQUEST_CACHE_SIZE:
                        self._acks.clear()  # telemetry payloads vary: stay bounded
                    result = self._acks[answer] = RadioAck.decode(answer)
            else:
                with_rssi = inline is InlineMode.ON_WITH_RSSI
                result = InlineAckFrame.decode(answer, with_rssi=with_rssi).to_radio_ack()
        except DecodeError:
            self._needs_drain, self._last_timed_out = True, False  # out of step: resync
            raise
        if result.ack:
            self._counts["acks"] += 1
            return result
        self._counts["no_acks"] += 1
        self._needs_drain, self._last_timed_out = True, False
        return RadioAck(False, False, self._arc, b"", result.rssi_dbm)

    def send_no_ack(self, packet: bytes) -> None:
        """Send one packet without waiting for an ack (broadcasts); no IN transfer is read.

        More than 32 bytes (up to 64, even) go out as two packets of half the length each.

        Raises:
            EncodeError: for an empty packet, or one over 32 bytes in inline mode / over 64.
            RadioUnplugged, RadioError: on USB failures.
        """
        if self._inline is not InlineMode.OFF:
            _check_packet(packet)
            self._write(self._inline_frame(packet, ack=False))
            return
        if not packet or len(packet) > USB_MAX_PACKET or (len(packet) > 32 and len(packet) % 2):
            raise EncodeError(
                f"no-ack packet: expected 1..32 bytes or an even 34..64, got {len(packet)}"
            )
        if self._cache.get(VendorRequest.ACK_ENABLE) != 0:
            self.set_ack_enable(False)
        self._write(packet)

    def drain(self, timeout_ms: int = DRAIN_TIMEOUT_MS) -> int:
        """Read and discard IN data until a read times out; returns the frames discarded."""
        discarded = 0
        while discarded < _MAX_DRAIN_FRAMES:
            try:
                self._read(timeout_ms)
            except RadioTimeout:
                break
            discarded += 1
        self._counts["drained_frames"] += discarded
        self._needs_drain = self._last_timed_out = False
        return discarded

    def drain_if_needed(self) -> int:
        """Drain only when the last transaction could have left a stale reply behind.

        That is after a lost ack (a late ack may follow it) or an IN timeout (the reply may
        still come); a clean acked transaction leaves the IN endpoint empty.
        """
        if not self._needs_drain:
            return 0
        return self.drain(_STALE_TIMEOUT_MS if self._last_timed_out else DRAIN_TIMEOUT_MS)

    # -- scanning ----------------------------------------------------------------------------

    def scan_channels(
        self,
        start: int = 0,
        stop: int = MAX_CHANNEL,
        *,
        datarates: Sequence[DataRate] = (DataRate.RATE_250K, DataRate.RATE_1M, DataRate.RATE_2M),
        address: int = DEFAULT_ADDRESS,
        packet: bytes = b"\xff",
    ) -> list[tuple[int, DataRate]]:
        """Software scan, as cflib does: probe every (rate, channel) with ARC 1 (crtp.md §1.6).

        The previous ARC is restored afterwards. Returns the (channel, rate) pairs that acked.
        """
        previous_arc = self._arc
        found: list[tuple[int, DataRate]] = []
        self.set_arc(1)
        try:
            for rate in datarates:
                for channel in range(start, stop + 1):
                    self.configure(channel, rate, address)
                    if self.send(packet).ack:
                        found.append((channel, DataRate(rate)))
        finally:
            self.set_arc(previous_arc)
        self.drain_if_needed()
        return found

    def scan_channels_firmware(
        self, start: int, stop: int, packet: bytes = b"\xff"
    ) -> tuple[int, ...]:
        """The dongle's own scan (0x21): faster, but cflib avoids it (crtp.md §1.6, ticket #9).

        The dongle ends on the last channel it probed, so the channel cache is dropped.
        """
        _check_packet(packet)
        self._control(ControlRequest.vendor_out(VendorRequest.SCAN_CHANNELS, start, stop, packet))
        self._cache.pop(VendorRequest.SET_RADIO_CHANNEL, None)
        self._target = (stop, self._target[1], self._target[2])
        answer = self._control(ControlRequest.vendor_in(VendorRequest.SCAN_CHANNELS, 64))
        return ScanResult.decode(answer).channels

    def statistics(self) -> CrazyradioStatistics:
        """A snapshot of the counters."""
        return CrazyradioStatistics(**self._counts)


def _check_channel(channel: int) -> None:
    if not 0 <= channel <= MAX_CHANNEL:
        raise EncodeError(f"channel: expected 0..{MAX_CHANNEL}, got {channel}")


def _check_packet(packet: bytes) -> None:
    if not 1 <= len(packet) <= MAX_RADIO_PAYLOAD:
        raise EncodeError(f"radio packet: expected 1..{MAX_RADIO_PAYLOAD} bytes, got {len(packet)}")


#: Requests after which a CR2 leaves inline mode (crtp.md §1.9).
_LEAVES_INLINE_MODE = frozenset(
    {
        VendorRequest.SET_RADIO_CHANNEL,
        VendorRequest.SET_RADIO_ADDRESS,
        VendorRequest.SET_DATA_RATE,
        VendorRequest.ACK_ENABLE,
    }
)
