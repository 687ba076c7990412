"""How long a Crazyradio takes: USB transfers, air time, ack windows, vehicle pacing.

One timing model for two users: the simulated dongle (``swarmctl.sim.usb``) charges every
transfer with it, and the radio budget (``swarmctl.radio.budget``) predicts a configuration's
load from it, so the estimate and the simulation cannot drift apart. It lives in the radio layer
because the budget needs it and the radio layer never imports the simulator.

The model and every constant are explained, with sources, in ``docs/radio.md``. In short:

* USB: each vendor control transfer costs about 1 ms (crtp.md §1.2 "about 1 ms", §12); a bulk
  OUT and a bulk IN each cost a fixed turnaround plus the bytes at 12 Mbit/s. The PA and CR2
  turnarounds are *calibrated* so that a plain ping loop reproduces the published figures:
  ≈500 packets/s on a PA (crtp.md §12, old wiki) and ≈1370 packets/s in total on a CR2 in inline
  mode (crazyradio2-firmware issue #23).
* Air: one Enhanced ShockBurst transmission is ``8·(1 + 5 + n + 2) + 9`` bits (preamble,
  address, payload, CRC, control field) at the data rate, after a 130 µs settling time; an
  attempt that is acked adds the 130 µs turnaround and the ack's own air time (nRF24LU1+
  datasheet Table 18, crtp.md §12).
* A vehicle accepts at most one packet per ``vehicle_service_s`` (0.785 ms = 1/1274 s): the
  Crazyflie hands one downlink packet to its nRF per uplink packet over syslink (crtp.md §2.4).
  This is the calibration that makes one vehicle top out at ≈1274 packets/s on a CR2 while two
  or three share ≈1370 (issue #23); on a PA the USB is slower than that and it never binds.
* A broadcast (ack off, crtp.md §1.3, §1.7) has no IN transfer and no ack window: the bulk OUT
  ends when the bytes are on the bus, and the dongle is busy for the upload, one attempt per
  packet (two for a 34-64 byte OUT, split in halves) and the IRQ; the next transfer waits for
  that. ``broadcast_s`` is that cost, ``transaction_s`` the acked round trip's.

Pure arithmetic on numbers; no clock is read here.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.model import DataRate
from swarmctl.protocol.crazyradio import RadioModel

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = [
    "CR2_TIMING",
    "INLINE_IN_HEADER",
    "INLINE_OUT_HEADER",
    "PA_TIMING",
    "DongleTiming",
    "datasheet_max_ack_bytes",
    "on_air_s",
    "timing_for",
]

#: CR2 inline OUT frame: ``[len][flags][channel][5-byte address]`` before the payload (§1.9).
INLINE_OUT_HEADER = 8
#: CR2 inline IN frame (mode 1): ``[len][status]`` before the ack payload (§1.9).
INLINE_IN_HEADER = 2
#: Legacy IN transfer: the status byte before the ack payload (§1.3).
_LEGACY_IN_HEADER = 1

#: Full-speed USB moves 12 Mbit/s; one byte is 8 bit times (protocol overhead is in the fixed part).
_USB_BYTE_S = 8 / 12e6


@dataclass(frozen=True, slots=True)
class DongleTiming:
    """Every duration the simulated dongle uses, in seconds."""

    control_transfer_s: float
    """One vendor control transfer (SETUP + status stage, handled by the firmware)."""
    standard_request_s: float
    """A standard request answered by the USB stack (GET_DESCRIPTOR, SET_CONFIGURATION)."""
    reset_s: float
    """A USB port reset and re-enumeration."""
    bulk_out_s: float
    """Fixed cost of one bulk OUT transfer, bytes not included."""
    bulk_in_s: float
    """Fixed cost of one bulk IN transfer once the data is ready, bytes not included."""
    usb_byte_s: float
    """Per byte on the bus."""
    ramp_up_s: float
    """Radio settling before each transmission and the receiver's RX→TX turnaround."""
    upload_byte_s: float
    """Moving one payload byte into the radio before the first attempt (nRF24LU1 SPI)."""
    irq_s: float
    """Interrupt handling after the transaction."""
    fixed_ack_window_s: float | None
    """CR2: every attempt waits 500 µs for the ack and ignores ARD; PA: None (ARD decides)."""
    vehicle_service_s: float
    """Shortest time between two packets a vehicle accepts (see the module docstring)."""

    def usb_bytes_s(self, count: int) -> float:
        """Bus time of ``count`` bytes."""
        return count * self.usb_byte_s

    # -- the radio side (what the dongle does after the OUT transfer) ------------------------

    def attempt_s(self, datarate: DataRate, size: int) -> float:
        """One transmission of ``size`` bytes: settling (or turnaround), then the air time."""
        return self.ramp_up_s + on_air_s(datarate, size)

    def no_ack_radio_s(self, datarate: DataRate, size: int) -> float:
        """The radio time of one packet sent with the ack off: upload, one attempt, IRQ."""
        return self.upload_byte_s * size + self.attempt_s(datarate, size) + self.irq_s

    def acked_radio_s(self, datarate: DataRate, size: int, ack_size: int) -> float:
        """The radio time of a packet acked at its first attempt, the ack's air time included."""
        return (
            self.upload_byte_s * size
            + self.attempt_s(datarate, size)
            + self.attempt_s(datarate, ack_size)
            + self.irq_s
        )

    # -- the host's view (USB transfers included) --------------------------------------------

    def transaction_s(
        self, datarate: DataRate, size: int, ack_size: int, *, inline: bool = False
    ) -> float:
        """One acked round trip as the host sees it: bulk OUT, radio, bulk IN.

        ``inline`` adds the CR2 inline frame headers (crtp.md §1.9); a PA ping (1-byte ``FF``,
        1-byte ``F3`` ack, 2M) comes to 2.000 ms, the published ≈500 packets/s (§12).
        """
        out_bytes = size + (INLINE_OUT_HEADER if inline else 0)
        in_bytes = ack_size + (INLINE_IN_HEADER if inline else _LEGACY_IN_HEADER)
        return (
            self.bulk_out_s
            + self.usb_bytes_s(out_bytes)
            + self.acked_radio_s(datarate, size, ack_size)
            + self.bulk_in_s
            + self.usb_bytes_s(in_bytes)
        )

    def broadcast_s(
        self, datarate: DataRate, sizes: Sequence[int], *, inline: bool = False
    ) -> float:
        """One no-ack OUT transfer carrying ``sizes`` packets (1, or 2 halves on a PA), done.

        No IN transfer and no ack window (crtp.md §1.3): the bulk OUT, then the dongle's radio
        time per packet, which the next transfer waits for. In inline mode each OUT carries one
        packet of at most 32 bytes behind the 8-byte header.
        """
        out_bytes = sum(sizes) + (INLINE_OUT_HEADER if inline else 0)
        radio = sum(self.no_ack_radio_s(datarate, size) for size in sizes)
        return self.bulk_out_s + self.usb_bytes_s(out_bytes) + radio

    def switch_s(self, transfers: int, *, inline: bool = False) -> float:
        """Control transfers that change channel, address, rate or the ack (0 inline, §1.9)."""
        return 0.0 if inline else transfers * self.control_transfer_s


#: Crazyradio PA: 2 × 0.825 ms of USB turnaround + ≈0.35 ms of air time ≈ 2 ms per ping
#: (500 packets/s). The nRF24LU1's 8 MHz internal SPI moves one byte per µs.
PA_TIMING = DongleTiming(
    control_transfer_s=1.0e-3,
    standard_request_s=0.1e-3,
    reset_s=20e-3,
    bulk_out_s=0.825e-3,
    bulk_in_s=0.825e-3,
    usb_byte_s=_USB_BYTE_S,
    ramp_up_s=130e-6,
    upload_byte_s=1e-6,
    irq_s=6e-6,
    fixed_ack_window_s=None,
    vehicle_service_s=1 / 1274,
)

#: Crazyradio 2.0: 2 × 0.1875 ms of USB turnaround + ≈0.35 ms of air ≈ 0.73 ms per ping
#: (1370 packets/s); the nRF52840 radio reads its payload by DMA, so there is no upload time.
CR2_TIMING = DongleTiming(
    control_transfer_s=1.0e-3,
    standard_request_s=0.1e-3,
    reset_s=20e-3,
    bulk_out_s=0.1875e-3,
    bulk_in_s=0.1875e-3,
    usb_byte_s=_USB_BYTE_S,
    ramp_up_s=130e-6,
    upload_byte_s=0.0,
    irq_s=6e-6,
    fixed_ack_window_s=500e-6,
    vehicle_service_s=1 / 1274,
)


def timing_for(model: RadioModel) -> DongleTiming:
    """The default timing of a dongle model."""
    return CR2_TIMING if model is RadioModel.CR2 else PA_TIMING


@functools.cache  # three rates × 33 lengths, asked for on every attempt
def on_air_s(datarate: DataRate, payload_bytes: int) -> float:
    """Air time of one ESB packet: preamble, 5-byte address, payload, 2-byte CRC, 9 control bits.

    2 Mbps: 1 byte → 40.5 µs, 32 bytes → 164.5 µs (crtp.md §12).
    """
    bits = 8 * (1 + 5 + payload_bytes + 2) + 9
    return bits / datarate.bits_per_second


#: Datasheet rule for the largest ack payload an ARD step leaves room for (DS p.41, crtp.md
#: §1.4): ``(delay µs, largest ack bytes)`` in increasing delay; longer delays fit anything.
_DS_ACK_LIMITS: dict[DataRate, tuple[tuple[int, int], ...]] = {
    DataRate.RATE_2M: ((250, 15),),
    DataRate.RATE_1M: ((250, 5),),
    DataRate.RATE_250K: ((250, -1), (500, 0), (750, 7), (1000, 15), (1250, 23)),
}


def datasheet_max_ack_bytes(datarate: DataRate, window_us: float) -> int:
    """The longest ack payload the nRF24 still receives inside a ``window_us`` ARD (−1 = none).

    Windows between steps round down to the step below, as the hardware only has 250 µs steps.
    """
    steps = _DS_ACK_LIMITS[datarate]
    limit = -1
    for delay_us, step_limit in steps:
        if window_us < delay_us:
            return limit
        limit = step_limit
    return 32 if window_us >= steps[-1][0] + 250 else limit
