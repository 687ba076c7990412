"""Faults a simulated Crazyradio injects on its links: loss, bursts, latency, late acks, unplug.

The configuration names faults by vehicle (``SimConfig.faults``, ``FAULT_KINDS``); the dongle
only knows radio pipes, so ``dongle_faults_from_config`` resolves each vehicle to its pipe
(channel, data rate, address). Faults that concern the vehicle itself (silent, reboot, battery,
wind, motors) and two vehicles sharing an address (``same_address``: the vehicles are built on
one pipe and the dongle sees their acks collide) are not the dongle's business.

Percentages become probabilities per radio attempt (uplink and ack loss, as the CR2 firmware's
own packet-loss simulation does) or per acknowledged transaction (late acks).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import TYPE_CHECKING

from swarmctl.sim.air import RadioPipe

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping

    from swarmctl.config.schema import FaultConfig, VehicleConfig

__all__ = ["DongleFaults", "LinkFaults", "dongle_faults_from_config"]

#: Fault kinds this module turns into link or dongle behaviour.
_LINK_KINDS = frozenset({"uplink_loss", "ack_loss", "burst_loss", "latency", "late_ack"})


@dataclass(frozen=True, slots=True)
class LinkFaults:
    """What goes wrong on one pipe; probabilities are 0..1."""

    uplink_loss: float = 0.0
    """Chance that one radio attempt never reaches the vehicle."""
    ack_loss: float = 0.0
    """Chance that the vehicle's ack to one attempt is lost (the vehicle did get the packet)."""
    late_ack: float = 0.0
    """Chance that an acked transaction's ack arrives after the ack window: the dongle reports
    "no ack" and the real ack stays in its IN endpoint for the next read (seed §4.5)."""
    extra_latency_s: float = 0.0
    """Added before the IN data of every transaction on this pipe becomes readable."""
    bursts: tuple[tuple[float, float], ...] = ()
    """``(start_s, end_s)`` windows in which every packet and ack on the pipe is lost."""

    def in_burst(self, now: float) -> bool:
        """True while a burst-loss window is open."""
        bursts = self.bursts  # asked twice per radio attempt; usually there are none
        return bool(bursts) and any(start <= now < end for start, end in bursts)

    def combined(self, other: LinkFaults) -> LinkFaults:
        """Both sets of faults at once: independent losses compound, latencies add."""
        return LinkFaults(
            uplink_loss=_either(self.uplink_loss, other.uplink_loss),
            ack_loss=_either(self.ack_loss, other.ack_loss),
            late_ack=_either(self.late_ack, other.late_ack),
            extra_latency_s=self.extra_latency_s + other.extra_latency_s,
            bursts=self.bursts + other.bursts,
        )


def _either(p: float, q: float) -> float:
    """Probability that at least one of two independent events happens."""
    return 1.0 - (1.0 - p) * (1.0 - q)


_NO_FAULTS = LinkFaults()


@dataclass(frozen=True, slots=True)
class DongleFaults:
    """All faults of one simulated dongle."""

    links: Mapping[RadioPipe, LinkFaults] = field(default_factory=lambda: MappingProxyType({}))
    unplug_at_s: float | None = None
    """Simulated time at which the dongle leaves the bus (never when None)."""

    def for_pipe(self, pipe: RadioPipe) -> LinkFaults:
        """The faults of one pipe (none when it is not listed)."""
        links = self.links  # asked for every radio packet: most dongles have no link faults
        return links.get(pipe, _NO_FAULTS) if links else _NO_FAULTS

    def with_link(self, pipe: RadioPipe, faults: LinkFaults) -> DongleFaults:
        """A copy with ``faults`` added to ``pipe``."""
        links = dict(self.links)
        links[pipe] = links.get(pipe, _NO_FAULTS).combined(faults)
        return replace(self, links=MappingProxyType(links))


def _percent(fault: FaultConfig) -> float:
    value = fault.params.get("percent", 0.0)
    return float(value) / 100.0 if isinstance(value, int | float) else 0.0


def _number(fault: FaultConfig, key: str) -> float:
    value = fault.params.get(key, 0.0)
    return float(value) if isinstance(value, int | float) else 0.0


def _link_faults(fault: FaultConfig) -> LinkFaults:
    """Translate one validated link fault into probabilities and seconds."""
    if fault.kind == "uplink_loss":
        return LinkFaults(uplink_loss=_percent(fault))
    if fault.kind == "ack_loss":
        return LinkFaults(ack_loss=_percent(fault))
    if fault.kind == "late_ack":
        return LinkFaults(late_ack=_percent(fault))
    if fault.kind == "latency":
        return LinkFaults(extra_latency_s=_number(fault, "ms") / 1000.0)
    return LinkFaults(bursts=((fault.at_s, fault.at_s + _number(fault, "duration_s")),))


def dongle_faults_from_config(
    faults: Iterable[FaultConfig], vehicles: Iterable[VehicleConfig], radio_index: int
) -> DongleFaults:
    """The faults of radio ``radio_index``, given the vehicles it serves.

    Link faults naming a vehicle that is not in ``vehicles`` belong to another dongle and are
    skipped; an ``unplug`` fault applies when its ``radio`` is this index (the earliest wins).
    """
    pipes = {v.name: RadioPipe(v.uri.channel, v.uri.datarate, v.uri.address) for v in vehicles}
    result = DongleFaults()
    for fault in faults:
        if fault.kind == "unplug" and fault.radio == radio_index:
            earliest = fault.at_s
            if result.unplug_at_s is not None:
                earliest = min(earliest, result.unplug_at_s)
            result = replace(result, unplug_at_s=earliest)
        elif fault.kind in _LINK_KINDS and fault.vehicle in pipes:
            result = result.with_link(pipes[fault.vehicle], _link_faults(fault))
    return result
