"""The firmware of a simulated Crazyradio PA or 2.0: vendor requests, bulk OUT/IN, IN endpoint.

``SimDongle`` behaves as crtp.md §1 says the real firmwares do: a status byte after every acked
OUT; a single ``00`` after all retries fail; no IN data at all when the ack is off; an OUT of
more than 32 bytes with the ack off goes out as two half-size packets; the CR2's inline mode,
its channel ≤ 100 and no-250K limits, its fixed ack window and its packet-loss request; the PA's
ARD by time or by ack size, and its every-second-channel firmware scan at 2 Mbps.

It never blocks and never raises: every call takes ``now`` and returns a ``Completion`` saying
when the transfer ends and whether USB reported a failure. ``sim.usb.backend`` turns that into
pyusb return values, ``USBError`` and sleeps on the injected clock.

The IN endpoint is a FIFO of (ready time, bytes). A read returns the head once it is ready; a
frame that misses the host's read timeout stays queued and answers the next read — the packet
swap of the seed thesis (§4.5), which the driver's ``drain`` fixes.
"""

from __future__ import annotations

import enum
from collections import Counter, deque
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

from swarmctl.errors import DecodeError
from swarmctl.model import DEFAULT_ADDRESS, DataRate
from swarmctl.protocol.crazyradio import (
    CR2_MAX_CHANNEL,
    MAX_ARC,
    MAX_CHANNEL,
    MAX_RADIO_PAYLOAD,
    ControlRequest,
    InlineAckFrame,
    InlineMode,
    InlineOutFrame,
    RadioAck,
    RadioModel,
    ScanResult,
    VendorRequest,
    ard_ack_bytes,
    ard_delay_us,
    decode_address,
    pa_ard_delay_for_ack_bytes,
)
from swarmctl.sim.usb.radio import RadioSettings, Transceiver, Transmission

if TYPE_CHECKING:
    from swarmctl.radio.timing import DongleTiming

__all__ = ["Completion", "DongleRegisters", "SimDongle", "UsbFailure"]

#: Frames the IN endpoint holds before the oldest is dropped (a simplification, docs/radio.md).
IN_FIFO_DEPTH = 8
#: Distinct radio settings remembered (one per vehicle a dongle serves, normally).
_SETTINGS_CACHE_SIZE = 64
#: With libusb a timeout of 0 waits forever; an empty endpoint then answers like pyusb's default.
_FOREVER_EMPTY_S = 1.0


class UsbFailure(enum.Enum):
    """The USB-level outcomes a transfer can have besides success."""

    STALL = "stall"
    TIMEOUT = "timeout"
    NO_DEVICE = "no device"
    OVERFLOW = "overflow"


class Completion(NamedTuple):
    """When a transfer ends and what it returned.

    A ``NamedTuple`` rather than a frozen dataclass: every simulated transfer makes one, and a
    tuple is built several times faster (it is just as immutable).
    """

    end: float
    failure: UsbFailure | None = None
    data: bytes = b""
    written: int = 0


@dataclass
class DongleRegisters:
    """The firmware's radio settings; power-up defaults of crtp.md §1.2."""

    channel: int = 2
    datarate: DataRate = DataRate.RATE_2M
    address: int = DEFAULT_ADDRESS
    power: int = 3
    arc: int = 3
    ard: int = 0x80 | MAX_RADIO_PAYLOAD
    ack_enabled: bool = True
    cont_carrier: bool = False
    inline_mode: InlineMode = InlineMode.OFF
    scan_result: tuple[int, ...] = ()


class SimDongle:
    """One simulated dongle's firmware (see the module docstring)."""

    def __init__(
        self,
        model: RadioModel,
        transceiver: Transceiver,
        timing: DongleTiming,
        *,
        unplug_at_s: float | None = None,
        rssi_dbm: int = -45,
    ) -> None:
        self.model = model
        self.radio = transceiver
        self.timing = timing
        self.registers = DongleRegisters()
        self.unplug_at_s = unplug_at_s
        self.rssi_dbm = rssi_dbm
        self.in_bootloader = False
        self.requests: Counter[int] = Counter()
        """Vendor control transfers received, by bRequest."""
        self.recent_requests: deque[ControlRequest] = deque(maxlen=256)
        self.bulk_out_count = 0
        self.bulk_in_count = 0
        self.dropped_in_frames = 0
        self._in_fifo: deque[tuple[float, bytes]] = deque()
        self._busy_until = 0.0
        # Every transaction needs the settings; they change only on a vendor request or an
        # inline frame, so they are built once per distinct register combination.
        self._settings_cache: dict[tuple[int, DataRate, int, int, int], RadioSettings] = {}
        self._status_bytes: dict[tuple[bool, bool, int], bytes] = {}

    # -- presence ----------------------------------------------------------------------------

    def present(self, now: float) -> bool:
        """Whether the dongle is on the bus at ``now``."""
        return self.unplug_at_s is None or now < self.unplug_at_s

    def unplug(self, now: float) -> None:
        """Pull the dongle out at ``now`` (every later transfer fails with "no device")."""
        if self.unplug_at_s is None or now < self.unplug_at_s:
            self.unplug_at_s = now

    def flush_in(self) -> None:
        """Forget every frame waiting in the IN endpoint (a USB reset does this)."""
        self._in_fifo.clear()

    @property
    def control_transfer_count(self) -> int:
        """How many vendor control transfers the firmware has handled."""
        return sum(self.requests.values())

    def _finish(
        self,
        start: float,
        end: float,
        failure: UsbFailure | None = None,
        data: bytes = b"",
        written: int = 0,
    ) -> Completion:
        """Complete a transfer at ``end``, unless the dongle disappears first."""
        if not self.present(start):
            return Completion(start, UsbFailure.NO_DEVICE)
        if self.unplug_at_s is not None and end >= self.unplug_at_s:
            return Completion(self.unplug_at_s, UsbFailure.NO_DEVICE)
        return Completion(end, failure, data, written)

    # -- control transfers -------------------------------------------------------------------

    def vendor_request(self, request: ControlRequest, now: float) -> Completion:
        """Handle one vendor control transfer; unknown or unsupported requests stall."""
        start = max(now, self._busy_until)
        self.requests[request.request] += 1
        self.recent_requests.append(request)
        end = start + self.timing.control_transfer_s
        if not self.present(start):
            return Completion(start, UsbFailure.NO_DEVICE)
        if request.is_in:
            return self._vendor_in(request, start, end)
        handled, end = self._vendor_out(request, end)
        self._busy_until = end
        return self._finish(start, end, failure=None if handled else UsbFailure.STALL)

    def _vendor_in(self, request: ControlRequest, start: float, end: float) -> Completion:
        if request.request == VendorRequest.SCAN_CHANNELS:
            data = ScanResult(self.registers.scan_result).encode()[: request.length]
            return self._finish(start, end, data=data)
        if request.request == VendorRequest.GET_SNIFFER_DROP_COUNT and self.model is RadioModel.CR2:
            return self._finish(start, end, data=bytes(4)[: request.length])
        return self._finish(start, end, failure=UsbFailure.STALL)

    def _vendor_out(self, request: ControlRequest, end: float) -> tuple[bool, float]:
        """Apply a host→device request; returns (accepted, completion time)."""
        regs, value, cr2 = self.registers, request.value, self.model is RadioModel.CR2
        code = request.request
        if code == VendorRequest.SET_RADIO_CHANNEL:
            if cr2 or value <= MAX_CHANNEL:  # CR2 stores >100 and then stays silent
                regs.channel = value
        elif code == VendorRequest.SET_RADIO_ADDRESS:
            if not 3 <= len(request.data) <= 5 or (cr2 and len(request.data) != 5):
                return cr2, end  # the PA stalls a bad length, the CR2 ignores it
            regs.address = decode_address(request.data)
        elif code == VendorRequest.SET_DATA_RATE:
            if value <= DataRate.RATE_2M:
                regs.datarate = DataRate(value)
        elif code == VendorRequest.SET_RADIO_POWER:
            regs.power = min(value, 3)
        elif code == VendorRequest.SET_RADIO_ARD:
            regs.ard = value & 0xFF  # the CR2 stores nothing it uses: its window is fixed
        elif code == VendorRequest.SET_RADIO_ARC:
            regs.arc = value & MAX_ARC
        elif code == VendorRequest.ACK_ENABLE:
            regs.ack_enabled = value != 0
        elif code == VendorRequest.SET_CONT_CARRIER:
            regs.cont_carrier = value != 0
        elif code == VendorRequest.SCAN_CHANNELS:
            return True, self._firmware_scan(value, request.index, request.data, end)
        elif code == VendorRequest.LAUNCH_BOOTLOADER:
            self.in_bootloader = True
            if cr2:  # reboots into its UF2 bootloader right after the request: gone from the bus
                self.unplug(end + self.timing.reset_s)
            return True, end
        else:
            return self._cr2_only_request(request), end
        if code in _LEAVES_INLINE_MODE:
            regs.inline_mode = InlineMode.OFF
        return True, end

    def _cr2_only_request(self, request: ControlRequest) -> bool:
        """Requests only the CR2 knows; the PA stalls them, and sniffer mode is not simulated."""
        if self.model is not RadioModel.CR2:
            # SET_MODE 0 (legacy) is the PA's power-up mode; PRX/command modes are not simulated.
            return request.request == VendorRequest.SET_MODE and request.value == 0
        code, value = request.request, request.value
        if code == VendorRequest.SET_INLINE_MODE and value <= InlineMode.ON_WITH_RSSI:
            self.registers.inline_mode = InlineMode(value)
            return True
        if code == VendorRequest.SET_PACKET_LOSS_SIMULATION and len(request.data) == 2:
            self.radio.uplink_loss_override = min(request.data[0], 100) / 100.0
            self.radio.ack_loss_override = min(request.data[1], 100) / 100.0
            return True
        if code == VendorRequest.SET_SNIFFER_ADDRESS:
            return len(request.data) == 5
        return code == VendorRequest.SET_MODE or (
            code == VendorRequest.SET_RADIO_MODE and value == 0
        )

    def _firmware_scan(self, first: int, last: int, probe: bytes, start: float) -> float:
        """START_SCAN_CHANNELS: probe each channel with the current settings (crtp.md §1.6)."""
        regs = self.registers
        step = 2 if self.model is RadioModel.PA and regs.datarate is DataRate.RATE_2M else 1
        top = min(last, CR2_MAX_CHANNEL if self.model is RadioModel.CR2 else MAX_CHANNEL)
        found: list[int] = []
        now = start
        for channel in range(first, top + 1, step):
            regs.channel = channel
            result = self.radio.transmit(self._settings(), probe[:MAX_RADIO_PAYLOAD], now)
            now += result.duration_s
            if result.acked and len(found) < 63:
                found.append(channel)
        regs.scan_result = tuple(found)
        return now

    # -- radio settings ----------------------------------------------------------------------

    def _ack_window_s(self) -> float:
        if self.timing.fixed_ack_window_s is not None:
            return self.timing.fixed_ack_window_s
        regs = self.registers
        delay = ard_delay_us(regs.ard)
        if delay is None:
            delay = pa_ard_delay_for_ack_bytes(regs.datarate, ard_ack_bytes(regs.ard) or 0)
        return delay * 1e-6

    def _settings(self) -> RadioSettings:
        regs = self.registers
        key = (regs.channel, regs.datarate, regs.address, regs.arc, regs.ard)
        settings = self._settings_cache.get(key)
        if settings is None:
            if len(self._settings_cache) >= _SETTINGS_CACHE_SIZE:
                self._settings_cache.clear()  # a scan walks every channel: keep it bounded
            settings = RadioSettings(
                regs.channel, regs.datarate, regs.address, regs.arc, self._ack_window_s()
            )
            self._settings_cache[key] = settings
        return settings

    def _can_transmit(self) -> bool:
        regs = self.registers
        if regs.cont_carrier:
            return False
        if self.model is RadioModel.CR2:
            return regs.channel <= CR2_MAX_CHANNEL and regs.datarate is not DataRate.RATE_250K
        return True

    # -- bulk transfers ----------------------------------------------------------------------

    def bulk_out(self, data: bytes, now: float) -> Completion:
        """Accept one OUT transfer and run its radio transaction."""
        start = max(now, self._busy_until)
        end = start + self.timing.bulk_out_s + self.timing.usb_bytes_s(len(data))
        done = self._finish(start, end, written=len(data))
        if done.failure is not None:
            return done
        self.bulk_out_count += 1
        regs = self.registers
        if regs.inline_mode is not InlineMode.OFF:
            self._busy_until = self._inline_out(data, end)
        elif not regs.ack_enabled:
            self._busy_until = self._broadcast(data, end)
        else:
            self._busy_until = self._unicast(data[:MAX_RADIO_PAYLOAD], end)
        return done

    def _broadcast(self, data: bytes, start: float) -> float:
        if not self._can_transmit():
            return start
        halves = [data]
        if len(data) > MAX_RADIO_PAYLOAD:  # two packets of len/2 each (crtp.md §1.3)
            half = len(data) // 2
            halves = [data[:half], data[half : 2 * half]]
        now = start
        for packet in halves:
            now += self.radio.broadcast(self._settings(), packet, now)
        return now

    def _unicast(self, packet: bytes, start: float) -> float:
        if not self._can_transmit():
            self._push(start, _NO_ACK)
            return start
        result = self.radio.transmit(self._settings(), packet, start)
        done = start + result.duration_s
        acked = result.acked
        # The status byte takes a handful of values: encode each once. The transceiver
        # never returns an ack payload over 32 bytes, the one thing ``encode`` would refuse.
        key = (acked, acked and self.rssi_dbm > -64, result.retries if acked else 0)
        status = self._status_bytes.get(key)
        if status is None:
            status = self._status_bytes[key] = RadioAck(*key).encode()
        self._queue_result(result, done, status + result.ack_payload, _NO_ACK)
        return done

    def _inline_out(self, data: bytes, start: float) -> float:
        regs = self.registers
        try:
            frame = InlineOutFrame.decode(data)
        except DecodeError:
            return start  # the firmware drops a frame it cannot parse
        regs.channel, regs.datarate, regs.address = frame.channel, frame.datarate, frame.address
        regs.ack_enabled = frame.ack_enabled
        with_rssi = regs.inline_mode is InlineMode.ON_WITH_RSSI
        rssi = self.rssi_dbm if with_rssi else None
        if not frame.ack_enabled:
            return self._broadcast(frame.payload, start)
        if not self._can_transmit():
            invalid = InlineAckFrame(
                False, invalid_settings=True, rssi_dbm=0 if with_rssi else None
            )
            self._push(start, invalid.encode())
            return start
        result = self.radio.transmit(self._settings(), frame.payload, start)
        done = start + result.duration_s
        answer = InlineAckFrame(
            result.acked,
            result.retries if result.acked else 0,
            result.ack_payload,
            weak_signal=self.rssi_dbm < -64,
            rssi_dbm=rssi,
        )
        lost = InlineAckFrame(False, rssi_dbm=0 if with_rssi else None)
        self._queue_result(result, done, answer.encode(), lost.encode())
        return done

    def _queue_result(self, result: Transmission, done: float, answer: bytes, lost: bytes) -> None:
        ready = done + result.extra_latency_s
        if result.late:  # reported as lost now; the real ack lands one window later
            self._push(ready, lost)
            self._push(ready + self._ack_window_s(), answer)
        else:
            self._push(ready, answer)

    def _push(self, ready: float, frame: bytes) -> None:
        if len(self._in_fifo) >= IN_FIFO_DEPTH:
            self._in_fifo.popleft()
            self.dropped_in_frames += 1
        self._in_fifo.append((ready, frame))

    def bulk_in(self, size: int, timeout_s: float, now: float) -> Completion:
        """Read the IN endpoint: the head frame once ready, or a timeout."""
        if not self.present(now):
            return Completion(now, UsbFailure.NO_DEVICE)
        if not self._in_fifo:
            wait = timeout_s if timeout_s > 0 else _FOREVER_EMPTY_S
            return self._finish(now, now + wait, failure=UsbFailure.TIMEOUT)
        ready, frame = self._in_fifo[0]
        if timeout_s > 0 and ready > now + timeout_s:
            return self._finish(now, now + timeout_s, failure=UsbFailure.TIMEOUT)
        end = max(now, ready) + self.timing.bulk_in_s + self.timing.usb_bytes_s(len(frame))
        done = self._finish(now, end, data=frame)
        if done.failure is not None:
            return done
        self._in_fifo.popleft()
        self.bulk_in_count += 1
        if len(frame) > size:
            return Completion(end, UsbFailure.OVERFLOW)
        return done


#: The lone ``00`` of a legacy transaction whose retries all failed (crtp.md §1.3).
_NO_ACK = RadioAck(False).encode()

#: Requests after which the CR2 leaves inline mode (crtp.md §1.9).
_LEAVES_INLINE_MODE = frozenset(
    {
        VendorRequest.SET_RADIO_CHANNEL,
        VendorRequest.SET_RADIO_ADDRESS,
        VendorRequest.SET_DATA_RATE,
        VendorRequest.ACK_ENABLE,
    }
)
