"""Estimate the radio traffic each dongle must carry for a configuration, against its budget.

Pure arithmetic over a ``StationConfig``: no USB, no clock. The station sends one setpoint per
vehicle per mocap frame, plus a few null packets a second to pull log and parameter replies out
of the Crazyflie (downlink data only rides on acks, crtp.md §2.4). A dongle serves its vehicles
one transaction at a time, so each packet costs one host round trip, and moving from one vehicle
to the next costs one USB control transfer for each of channel, address and data rate that
differs (crtp.md §12). That is why the seed found "no more than 3 Crazyflies per radio" at
100 Hz (seed.md, radio findings), and why the Crazyradio 2.0's inline mode, which carries the
channel and address inside each bulk transfer (crtp.md §1.9), scales further.

The numbers live in ``DONGLE_COSTS`` and ``AIRTIME_S``; a calibrated timing model replaces
them by passing its own ``costs`` to ``estimate_budget``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

from swarmctl.model import DataRate

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from swarmctl.config.schema import StationConfig, VehicleConfig
    from swarmctl.model import RadioUri

__all__ = [
    "AIRTIME_S",
    "DONGLE_COSTS",
    "POLL_HZ_PER_VEHICLE",
    "DongleBudget",
    "DongleCost",
    "estimate_budget",
    "switch_transfers",
]


@dataclass(frozen=True, slots=True)
class DongleCost:
    """What one radio transaction and one settings switch cost a dongle model, for the budget.

    Two published figures per model; the simulated dongle's full timing model (USB stages,
    ramp-up, ack windows) is :class:`swarmctl.sim.usb.timing.DongleTiming`.
    """

    model: str
    transaction_s: float
    """Host time for one OUT + IN bulk round trip, radio included (at 2M)."""
    switch_transfer_s: float
    """Time for one control transfer that changes channel, address or data rate (0 = inline)."""


#: Crazyradio PA: "about 500 packets per second" with the original USB protocol, and "about
#: 1 ms" per channel change by control request (crtp.md §12). Crazyradio 2.0 in inline mode:
#: ≈1370 packets/s and no control transfers between vehicles (crtp.md §1.9, §12).
DONGLE_COSTS: Mapping[str, DongleCost] = MappingProxyType(
    {
        "PA": DongleCost(model="PA", transaction_s=1 / 500, switch_transfer_s=1e-3),
        "CR2": DongleCost(model="CR2", transaction_s=1 / 1370, switch_transfer_s=0.0),
    }
)

#: Radio-only time of one 32-byte packet plus a 32-byte ack, by data rate (crtp.md §12, from
#: the nRF24 timing model: 2 × 130 µs turnaround + both frames on air). A transaction can never
#: be faster than this, which is what makes 250K expensive.
AIRTIME_S: Mapping[DataRate, float] = MappingProxyType(
    {DataRate.RATE_2M: 0.6e-3, DataRate.RATE_1M: 0.92e-3, DataRate.RATE_250K: 2.9e-3}
)

#: Extra null packets per vehicle per second that drain the Crazyflie's downlink queue (log
#: blocks, parameter replies) beyond what the setpoint acks carry (crtp.md §2.4). The firmware
#: also needs one packet a second to count the link as alive (crtp.md §2.4).
POLL_HZ_PER_VEHICLE = 10.0


@dataclass(frozen=True, slots=True)
class DongleBudget:
    """The estimated load of one dongle: who it serves, what they need, what it can carry."""

    radio_index: int
    model: str
    vehicles: tuple[str, ...]
    packets_per_s: float
    """Radio transactions per second the vehicles need (setpoints plus polls)."""
    switches_per_s: float
    """Control transfers per second spent changing channel/address/rate between vehicles."""
    capacity_packets_per_s: float
    """Transactions per second the dongle can carry with this mix of vehicles and switches."""
    utilisation: float
    """Fraction of the dongle's time the traffic needs; above 1.0 it cannot keep up."""
    vehicles_that_fit: int
    """How many vehicles like these the dongle could serve at this rate."""
    warning: str | None
    """Set when the dongle is over budget, saying what to change."""


def switch_transfers(before: RadioUri, after: RadioUri) -> int:
    """Control transfers needed to go from one vehicle's radio settings to another's."""
    return sum(
        (
            before.channel != after.channel,
            before.datarate != after.datarate,
            before.address != after.address,
        )
    )


def _round_robin_transfers(vehicles: Sequence[VehicleConfig]) -> int:
    """Control transfers per control period when the dongle visits each vehicle in turn."""
    if len(vehicles) < 2:
        return 0
    uris = [vehicle.uri for vehicle in vehicles]
    return sum(switch_transfers(a, b) for a, b in zip(uris, uris[1:] + uris[:1], strict=True))


def _packet_s(cost: DongleCost, datarate: DataRate) -> float:
    """One transaction: the host round trip, but never less than the time on air."""
    return max(cost.transaction_s, AIRTIME_S[datarate])


def _vehicles_that_fit(
    vehicles: Sequence[VehicleConfig], rate_hz: float, cost: DongleCost, poll_hz: float
) -> int:
    """How many vehicles like the average one here a dongle serves within its time.

    A lone vehicle needs no switches; from two on, each visit costs the average number of
    control transfers seen here (one, an address change, when there is nothing to average).
    """
    per_vehicle_hz = rate_hz + poll_hz
    if vehicles:
        packet_s = sum(_packet_s(cost, v.uri.datarate) for v in vehicles) / len(vehicles)
    else:
        packet_s = _packet_s(cost, DataRate.RATE_2M)
    transfers = _round_robin_transfers(vehicles) / len(vehicles) if len(vehicles) > 1 else 1.0
    alone = per_vehicle_hz * packet_s
    shared = alone + transfers * rate_hz * cost.switch_transfer_s
    fit = math.floor(1.0 / shared)
    if fit < 2:
        fit = 1 if alone <= 1.0 else 0
    return fit


def _one_dongle(
    index: int,
    model: str,
    vehicles: Sequence[VehicleConfig],
    rate_hz: float,
    cost: DongleCost,
    poll_hz: float,
) -> DongleBudget:
    per_vehicle_hz = rate_hz + poll_hz
    packets = per_vehicle_hz * len(vehicles)
    switches = _round_robin_transfers(vehicles) * rate_hz
    busy = switches * cost.switch_transfer_s
    busy += sum(per_vehicle_hz * _packet_s(cost, v.uri.datarate) for v in vehicles)
    capacity = packets / busy if busy > 0 else 1.0 / cost.transaction_s
    fit = _vehicles_that_fit(vehicles, rate_hz, cost, poll_hz)
    warning = None
    if busy > 1.0:
        warning = (
            f"radio {index} ({model}) is over budget: {len(vehicles)} vehicles need "
            f"{packets:.0f} packets/s and {switches:.0f} switches/s, {busy:.0%} of its time; "
            f"about {fit} fit at {rate_hz:g} Hz. Move a vehicle to another radio, lower "
            "mocap.rate_hz, or use a Crazyradio 2.0"
        )
    return DongleBudget(
        radio_index=index,
        model=model,
        vehicles=tuple(vehicle.name for vehicle in vehicles),
        packets_per_s=packets,
        switches_per_s=switches,
        capacity_packets_per_s=capacity,
        utilisation=busy,
        vehicles_that_fit=fit,
        warning=warning,
    )


def estimate_budget(
    config: StationConfig,
    *,
    models: Mapping[int, str] | None = None,
    costs: Mapping[str, DongleCost] = DONGLE_COSTS,
    poll_hz: float = POLL_HZ_PER_VEHICLE,
) -> tuple[DongleBudget, ...]:
    """One budget per declared radio, in ``config.radios`` order.

    ``models`` gives the dongle model per radio index (``PA`` or ``CR2``); radios it does not
    name use ``config.sim.model_of(index)``, which is what ``--sim`` builds. Real dongles are
    only identified when they are opened, so pass the detected models once they are known.

    Raises:
        KeyError: when a model has no entry in ``costs``.
    """
    chosen = models or {}
    budgets = []
    for radio in config.radios:
        model = chosen.get(radio.index, config.sim.model_of(radio.index))
        budgets.append(
            _one_dongle(
                radio.index,
                model,
                config.vehicles_on(radio.index),
                config.mocap.rate_hz,
                costs[model],
                poll_hz,
            )
        )
    return tuple(budgets)
