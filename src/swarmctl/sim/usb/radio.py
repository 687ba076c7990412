"""The simulated dongle's radio: Enhanced ShockBurst attempts, retries and acks over ``Air``.

One ``Transceiver`` belongs to one simulated dongle. ``transmit`` sends a packet the way the
dongle's PTX radio does (crtp.md §1.3-§1.4, §12): up to ARC + 1 attempts; an attempt fails
when the packet or its ack is lost, nobody listens, the listeners' acks collide, or the ack does
not fit the ack window; each failure costs the air time plus the ack window. ``broadcast`` is
the no-ack path: one attempt, never acked. Peers get the time their packet ended on the air.

Collisions: when several peers answer on one pipe (the ``same_address`` fault), their acks go
out at the same instant. Identical acks (two idle Crazyflies both sending ``F3``) superpose and
decode as one; different acks corrupt each other's CRC and the attempt fails — the dongle never
sees garbage, because ESB drops frames with a bad CRC.

Pure computation with ``now`` arguments; the caller holds the lock that serialises peers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

from swarmctl.model import BROADCAST_ADDRESS, DataRate
from swarmctl.protocol.crazyradio import MAX_RADIO_PAYLOAD
from swarmctl.radio.timing import DongleTiming, datasheet_max_ack_bytes
from swarmctl.sim.air import Air, AirPeer, RadioPipe

if TYPE_CHECKING:
    import random

    from swarmctl.sim.usb.faults import DongleFaults, LinkFaults

__all__ = ["RadioSettings", "Transceiver", "Transmission"]


@dataclass(frozen=True, slots=True)
class RadioSettings:
    """What one transmission uses: the pipe, the retry count and the ack window."""

    channel: int
    datarate: DataRate
    address: int
    arc: int
    ack_window_s: float
    pipe: RadioPipe = field(init=False, repr=False, compare=False)
    """Channel, data rate and address as the air sees them (built once: every attempt asks)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "pipe", RadioPipe(self.channel, self.datarate, self.address))


class Transmission(NamedTuple):
    """What one acked transmission produced (a ``NamedTuple``: one per transaction, cheap)."""

    acked: bool
    retries: int
    ack_payload: bytes
    duration_s: float
    late: bool = False
    """The ack arrived after the window (late-ack fault): reported as lost, kept for later."""
    extra_latency_s: float = 0.0


class _Attempt(NamedTuple):
    ack: bytes | None
    ack_delay_s: float = 0.0


_FAILED = _Attempt(None)


class Transceiver:
    """The PTX radio of one simulated dongle."""

    def __init__(
        self,
        air: Air,
        timing: DongleTiming,
        faults: DongleFaults,
        rng: random.Random,
    ) -> None:
        self._air = air
        self._timing = timing
        self.faults = faults
        self._rng = rng
        self._free_at: dict[int, tuple[AirPeer, float]] = {}
        self.uplink_loss_override = 0.0
        """Extra per-attempt uplink loss set by the CR2 packet-loss request (0x30)."""
        self.ack_loss_override = 0.0
        self.radio_packets = 0
        self._largest_ack: dict[tuple[DataRate, float], int] = {}
        """Packets put on the air, retransmissions included."""

    def transmit(self, settings: RadioSettings, packet: bytes, start: float) -> Transmission:
        """Send ``packet`` with acks and retries, starting at ``start``."""
        link = self.faults.for_pipe(settings.pipe)
        elapsed = self._timing.upload_byte_s * len(packet)
        for attempt in range(settings.arc + 1):
            elapsed += self._timing.attempt_s(settings.datarate, len(packet))
            result = self._one_attempt(settings, packet, start + elapsed, link)
            if result.ack is not None:
                elapsed += result.ack_delay_s + self._timing.attempt_s(
                    settings.datarate, len(result.ack)
                )
                late = link.late_ack > 0 and self._rng.random() < link.late_ack
                return Transmission(
                    True,
                    attempt,
                    result.ack,
                    elapsed + self._timing.irq_s,
                    late,
                    link.extra_latency_s,
                )
            elapsed += settings.ack_window_s
        return Transmission(
            False, settings.arc, b"", elapsed + self._timing.irq_s, False, link.extra_latency_s
        )

    def broadcast(self, settings: RadioSettings, packet: bytes, start: float) -> float:
        """Send ``packet`` once without an ack; returns the time the dongle's radio is busy.

        That is the timing model's ``no_ack_radio_s``: upload, one attempt, IRQ, no ack window.
        """
        timing = self._timing
        arrival = start + (
            timing.upload_byte_s * len(packet) + timing.attempt_s(settings.datarate, len(packet))
        )
        self.radio_packets += 1
        for peer in self._air.listeners(settings.channel, settings.datarate, settings.address):
            if self._uplink_lost(self.faults.for_pipe(peer.pipe), arrival):
                continue
            if settings.address == BROADCAST_ADDRESS:
                peer.on_broadcast(packet, arrival)
            else:
                peer.on_unicast(
                    packet, arrival
                )  # its ack goes unheard: the dongle is not listening
        return timing.no_ack_radio_s(settings.datarate, len(packet))

    def _uplink_lost(self, link: LinkFaults, now: float) -> bool:
        if link.in_burst(now):
            return True
        loss = 1.0 - (1.0 - link.uplink_loss) * (1.0 - self.uplink_loss_override)
        return loss > 0 and self._rng.random() < loss

    def _ack_lost(self, link: LinkFaults, now: float) -> bool:
        if link.in_burst(now):
            return True
        loss = 1.0 - (1.0 - link.ack_loss) * (1.0 - self.ack_loss_override)
        return loss > 0 and self._rng.random() < loss

    def _accept(self, peer: AirPeer, arrival: float) -> float:
        """When ``peer`` can take a packet that arrives at ``arrival`` (vehicle pacing)."""
        _, free_at = self._free_at.get(id(peer), (peer, arrival))
        accepted = max(arrival, free_at)
        self._free_at[id(peer)] = (peer, accepted + self._timing.vehicle_service_s)
        return accepted - arrival

    def _one_attempt(
        self, settings: RadioSettings, packet: bytes, arrival: float, link: LinkFaults
    ) -> _Attempt:
        self.radio_packets += 1
        if self._uplink_lost(link, arrival):
            return _FAILED
        listeners = self._air.listeners(settings.channel, settings.datarate, settings.address)
        answers: list[bytes] = []
        delay = 0.0
        for peer in listeners:
            ack = peer.on_unicast(packet, arrival)
            if ack is not None:
                answers.append(bytes(ack))
                delay = max(delay, self._accept(peer, arrival))
        if (
            not answers
            or (len(answers) > 1 and any(a != answers[0] for a in answers))
            or len(answers[0]) > MAX_RADIO_PAYLOAD
        ):
            return _FAILED
        if self._ack_lost(link, arrival) or not self._fits(settings, answers[0], delay):
            return _FAILED
        return _Attempt(answers[0], delay)

    def _fits(self, settings: RadioSettings, ack: bytes, delay: float) -> bool:
        """Whether an ack delayed by ``delay`` still lands inside the ack window."""
        if self._timing.fixed_ack_window_s is not None:
            needed = delay + self._timing.attempt_s(settings.datarate, len(ack))
            return needed <= self._timing.fixed_ack_window_s
        window_us = (settings.ack_window_s - delay) * 1e6
        key = (settings.datarate, window_us)
        largest = self._largest_ack.get(key)  # the window hardly ever changes: look it up once
        if largest is None:
            if len(self._largest_ack) >= 256:
                self._largest_ack.clear()  # vehicle pacing delays vary: stay bounded
            largest = self._largest_ack[key] = datasheet_max_ack_bytes(
                settings.datarate, window_us + 1e-6
            )
        return len(ack) <= largest
