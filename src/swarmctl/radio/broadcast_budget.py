"""What the mocap broadcasts of onboard mode cost a dongle, and what they leave for unicast.

Pure arithmetic over the timing model (``swarmctl.radio.timing``), for ``radio.budget``'s
onboard estimate and the scheduler's frame packing (``radio.frames``): each frame is broadcast
once per channel and rate, packed 4 positions or 2 poses per packet (crtp.md §5); a PA carries
two equal packets per bulk OUT (§1.3) and spends control transfers switching to the broadcast
address and the ack off and back (§1.7); a Crazyradio 2.0 in inline mode sends one packet per
OUT and switches for free (§1.9).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

from swarmctl.model import DataRate
from swarmctl.protocol.crazyradio import MAX_RADIO_PAYLOAD
from swarmctl.radio.link.config import ONBOARD_KEEPALIVE_S

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from swarmctl.radio.budget import DongleCost

__all__ = [
    "ONBOARD_POLL_HZ_PER_VEHICLE",
    "OnboardLoad",
    "frame_packet_sizes",
    "onboard_split",
    "onboard_vehicles_that_fit",
    "out_transfers",
]


@dataclass(frozen=True, slots=True)
class OnboardLoad:
    """One dongle in onboard mode: what the mocap broadcasts take and what is left for unicast."""

    payload: str
    """``positions`` (4 vehicles per packet) or ``poses`` (2 per packet), crtp.md §5."""
    pipes: int
    """Channel/rate pairs among the dongle's vehicles: each gets its own broadcasts."""
    packets_per_frame: int
    """Broadcast packets per mocap frame, all pipes together."""
    transfers_per_frame: int
    """Bulk OUT transfers they take (a PA carries two equal-size packets in one, §1.3)."""
    switches_per_frame: int
    """Control transfers per frame: to the broadcast address and ack off, and back (PA)."""
    frame_s: float
    """Dongle time of one frame's broadcasts, switches included."""
    broadcast_packets_per_s: float
    broadcast_share: float
    """Fraction of the dongle's time the broadcasts take."""
    unicast_share: float
    """Fraction left for commands and telemetry polls (can be negative: over budget)."""
    poll_s: float
    """One telemetry poll (a ping answered by a full 32-byte log block), its switch included."""
    polls_per_s: float
    """Unicast polls per second the share left carries, all vehicles together."""
    telemetry_hz: float
    """``polls_per_s`` per vehicle: how often each vehicle's telemetry can be fetched."""


#: The least unicast traffic an onboard-mode vehicle needs: its telemetry polled twice a second,
#: the keep-alive of ``ONBOARD_KEEPALIVE_S`` (the commands ride on the same transactions).
#: Broadcasts keep the firmware's 1 s radio-activity rule happy on their own (crtp.md §2.4).
ONBOARD_POLL_HZ_PER_VEHICLE = 1.0 / ONBOARD_KEEPALIVE_S

#: Packed items per broadcast packet, item bytes and bytes before the items (CRTP header, and
#: the type byte of a packed pose), crtp.md §5.
_PACKING: Mapping[str, tuple[int, int, int]] = MappingProxyType(
    {"positions": (4, 7, 1), "poses": (2, 11, 2)}
)
#: Control transfers a PA spends per frame: address to 0xFFE7E7E7E7 and ack off before the
#: broadcasts, ack on and a vehicle's address after them (crtp.md §1.7).
_BROADCAST_SWITCHES = 4


def frame_packet_sizes(count: int, payload: str) -> list[int]:
    """Byte sizes of the broadcast packets that carry ``count`` vehicles' positions or poses."""
    per_packet, item, overhead = _PACKING[payload]
    full, rest = divmod(count, per_packet)
    return [overhead + per_packet * item] * full + ([overhead + rest * item] if rest else [])


def out_transfers(sizes: Sequence[int], *, inline: bool) -> list[list[int]]:
    """Group broadcast packets into bulk OUT transfers as the scheduler sends them.

    In inline mode each OUT carries one packet; otherwise two consecutive packets of the same
    size share one OUT, which the dongle splits into halves (crtp.md §1.3, Crazyswarm's
    ``send2PacketsNoAck``), saving a bulk OUT's fixed cost. The dongle splits only an OUT of
    more than 32 bytes, so only packets of 17 bytes or more pair (a packed position packet of
    3-4 items, a packed pose packet of 2); two smaller ones would go out as one garbled packet.
    """
    groups: list[list[int]] = []
    for size in sizes:
        last = groups[-1] if groups else None
        pairs = not inline and 2 * size > MAX_RADIO_PAYLOAD
        if pairs and last is not None and len(last) == 1 and last[0] == size:
            last.append(size)
        else:
            groups.append([size])
    return groups


def _pipe_hops(pipes: Sequence[tuple[int, DataRate]]) -> int:
    """Channel and rate changes while visiting every pipe in turn and coming back."""
    if len(pipes) < 2:
        return 0
    return sum(
        (a[0] != b[0]) + (a[1] != b[1]) for a, b in zip(pipes, [*pipes[1:], pipes[0]], strict=True)
    )


def onboard_split(
    cost: DongleCost,
    pipes: Mapping[tuple[int, DataRate], int],
    poll_switches: float,
    rate_hz: float,
    payload: str,
) -> OnboardLoad:
    """``onboard_load`` from the vehicle count per (channel, rate) and the average control
    transfers a poll costs to reach its vehicle (0 inline or for a lone vehicle, 1 when the
    vehicles differ only in address)."""
    timing, inline = cost.model_timing, cost.inline
    packets = transfers = 0
    frame_s = 0.0
    for (_, datarate), count in pipes.items():
        sizes = frame_packet_sizes(count, payload)
        groups = out_transfers(sizes, inline=inline)
        packets += len(sizes)
        transfers += len(groups)
        frame_s += sum(timing.broadcast_s(datarate, group, inline=inline) for group in groups)
    switches = 0 if inline or not pipes else _BROADCAST_SWITCHES + _pipe_hops(list(pipes))
    frame_s += timing.switch_s(switches, inline=inline)
    broadcast_share = rate_hz * frame_s
    unicast_share = 1.0 - broadcast_share
    # A telemetry poll: a ping answered by a full log block, plus the average switch from the
    # previous vehicle (none for a lone vehicle or in inline mode).
    datarate = next(iter(pipes))[1] if pipes else DataRate.RATE_2M
    poll_s = timing.transaction_s(datarate, 1, 32, inline=inline)
    poll_s += poll_switches * cost.switch_transfer_s
    polls = max(unicast_share, 0.0) / poll_s
    vehicles = sum(pipes.values())
    return OnboardLoad(
        payload=payload,
        pipes=len(pipes),
        packets_per_frame=packets,
        transfers_per_frame=transfers,
        switches_per_frame=switches,
        frame_s=frame_s,
        broadcast_packets_per_s=packets * rate_hz,
        broadcast_share=broadcast_share,
        unicast_share=unicast_share,
        poll_s=poll_s,
        polls_per_s=polls,
        telemetry_hz=polls / vehicles if vehicles else 0.0,
    )


def onboard_vehicles_that_fit(
    cost: DongleCost,
    rate_hz: float,
    payload: str,
    *,
    datarate: DataRate = DataRate.RATE_2M,
    poll_hz: float = ONBOARD_POLL_HZ_PER_VEHICLE,
) -> int:
    """The most vehicles one dongle serves on one channel, differing only in address.

    Served = every frame broadcast and ``poll_hz`` telemetry polls per vehicle within the
    dongle's time, by the same model as ``onboard_load``.
    """
    fit = 0
    for count in range(1, 1001):
        switches = 1.0 if count > 1 else 0.0  # an address change per poll
        load = onboard_split(cost, {(0, datarate): count}, switches, rate_hz, payload)
        if load.broadcast_share + poll_hz * count * load.poll_s > 1.0:
            break
        fit = count
    return fit
