"""Estimate the radio traffic each dongle must carry for a configuration, against its budget.

Pure arithmetic over a ``StationConfig``: no USB, no clock. Every duration comes from the one
timing model (``swarmctl.radio.timing``) that the simulated dongle also charges its transfers
with, so the estimate and ``--sim`` agree.

*Offboard* (``control.mode: offboard``): the station sends one setpoint per vehicle per mocap
frame, plus a few null packets a second to pull log and parameter replies out of the Crazyflie
(downlink data only rides on acks, crtp.md §2.4). A dongle serves its vehicles one transaction
at a time, so each packet costs one host round trip, and moving from one vehicle to the next
costs one USB control transfer for each of channel, address and data rate that differs
(crtp.md §12). That is why the seed found "no more than 3 Crazyflies per radio" at 100 Hz
(seed.md, radio findings), and why the Crazyradio 2.0's inline mode, which carries the channel
and address inside each bulk transfer (crtp.md §1.9), scales further.

*Onboard* (``control.mode: onboard``): each mocap frame is broadcast, packed 4 positions or
2 poses per packet (crtp.md §5), once per channel and rate the dongle's vehicles use; the time
left over carries the unicast polls that bring telemetry back and the high-level commands
(``radio.broadcast_budget``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

from swarmctl.model import DataRate
from swarmctl.radio.broadcast_budget import (
    ONBOARD_POLL_HZ_PER_VEHICLE,
    OnboardLoad,
    frame_packet_sizes,
    onboard_split,
    onboard_vehicles_that_fit,
    out_transfers,
)
from swarmctl.radio.timing import CR2_TIMING, PA_TIMING, DongleTiming, on_air_s

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from swarmctl.config.schema import BroadcastPayload, StationConfig, VehicleConfig
    from swarmctl.model import RadioUri

__all__ = [
    "AIRTIME_S",
    "DONGLE_COSTS",
    "ONBOARD_POLL_HZ_PER_VEHICLE",
    "POLL_HZ_PER_VEHICLE",
    "DongleBudget",
    "DongleCost",
    "OnboardLoad",
    "cost_from_timing",
    "estimate_budget",
    "frame_packet_sizes",
    "onboard_load",
    "onboard_split",
    "onboard_vehicles_that_fit",
    "out_transfers",
    "switch_transfers",
]


@dataclass(frozen=True, slots=True)
class DongleCost:
    """What one radio transaction and one settings switch cost a dongle model, for the budget.

    The defaults (``DONGLE_COSTS``) are the timing model's (``swarmctl.radio.timing``); a
    measured ``transaction_s`` can replace them. ``timing`` is the full model the onboard
    budget's broadcasts and polls are computed with (None: the model's default timing).
    """

    model: str
    transaction_s: float
    """Host time for one OUT + IN bulk round trip, radio included (a ping at 2M)."""
    switch_transfer_s: float
    """Time for one control transfer that changes channel, address or data rate (0 = inline)."""
    timing: DongleTiming | None = None
    inline: bool = False
    """CR2 inline mode: the target rides in every OUT frame (crtp.md §1.9)."""

    @property
    def model_timing(self) -> DongleTiming:
        """The timing model behind these costs."""
        if self.timing is not None:
            return self.timing
        return CR2_TIMING if self.model == "CR2" else PA_TIMING


def cost_from_timing(model: str, timing: DongleTiming, *, inline: bool) -> DongleCost:
    """The budget's costs of a dongle whose transfers take what ``timing`` says.

    A transaction is the ping of the calibration (1-byte ``FF``, 1-byte ``F3`` ack, 2M): the
    model gives 2.000 ms on a PA, "about 500 packets per second", and 0.730 ms on a CR2 in
    inline mode, ≈1370 packets/s (crtp.md §12, crazyradio2-firmware issue #23).
    """
    return DongleCost(
        model=model,
        transaction_s=timing.transaction_s(DataRate.RATE_2M, 1, 1, inline=inline),
        switch_transfer_s=timing.switch_s(1, inline=inline),
        timing=timing,
        inline=inline,
    )


#: Crazyradio PA with the original USB protocol (a control transfer per switch), and the
#: Crazyradio 2.0 in inline mode (no control transfers between vehicles), as swarmctl runs them.
DONGLE_COSTS: Mapping[str, DongleCost] = MappingProxyType(
    {
        "PA": cost_from_timing("PA", PA_TIMING, inline=False),
        "CR2": cost_from_timing("CR2", CR2_TIMING, inline=True),
    }
)

#: Radio-only time of one 32-byte packet plus a 32-byte ack, by data rate: two 130 µs
#: turnarounds plus both frames on the air (crtp.md §12; 2M 0.59 ms, 1M 0.92 ms, 250K 2.89 ms).
#: A transaction can never be faster than this, which is what makes 250K expensive.
AIRTIME_S: Mapping[DataRate, float] = MappingProxyType(
    {
        rate: 2 * PA_TIMING.ramp_up_s + 2 * on_air_s(rate, 32)
        for rate in (DataRate.RATE_2M, DataRate.RATE_1M, DataRate.RATE_250K)
    }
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
    onboard: OnboardLoad | None = None
    """The broadcast and unicast split in onboard mode; None in offboard mode."""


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


def _pipes(vehicles: Sequence[VehicleConfig]) -> dict[tuple[int, DataRate], int]:
    pipes: dict[tuple[int, DataRate], int] = {}
    for vehicle in vehicles:
        key = (vehicle.uri.channel, vehicle.uri.datarate)
        pipes[key] = pipes.get(key, 0) + 1
    return pipes


def onboard_load(
    cost: DongleCost, vehicles: Sequence[VehicleConfig], rate_hz: float, payload: str
) -> OnboardLoad:
    """The broadcast/unicast split of one dongle serving ``vehicles`` in onboard mode."""
    transfers = _round_robin_transfers(vehicles) / len(vehicles) if len(vehicles) > 1 else 0.0
    return onboard_split(cost, _pipes(vehicles), transfers, rate_hz, payload)


def _onboard_dongle(
    index: int,
    model: str,
    vehicles: Sequence[VehicleConfig],
    rate_hz: float,
    cost: DongleCost,
    payload: str,
    poll_hz: float,
) -> DongleBudget:
    load = onboard_load(cost, vehicles, rate_hz, payload)
    needed_polls = poll_hz * len(vehicles)
    busy = load.broadcast_share + needed_polls * load.poll_s
    packets = load.transfers_per_frame * rate_hz + needed_polls
    datarate = vehicles[0].uri.datarate if vehicles else DataRate.RATE_2M
    fit = onboard_vehicles_that_fit(cost, rate_hz, payload, datarate=datarate, poll_hz=poll_hz)
    warning = None
    if busy > 1.0:
        warning = (
            f"radio {index} ({model}) is over budget in onboard mode: {len(vehicles)} vehicles "
            f"need {load.broadcast_packets_per_s:.0f} broadcast packets/s ({payload}) and "
            f"{needed_polls:.0f} polls/s, {busy:.0%} of its time; about {fit} fit at "
            f"{rate_hz:g} Hz. Move a vehicle to another radio, lower mocap.rate_hz"
            + (", broadcast positions instead of poses" if payload == "poses" else "")
            + (", or use a Crazyradio 2.0" if model == "PA" else "")
        )
    return DongleBudget(
        radio_index=index,
        model=model,
        vehicles=tuple(vehicle.name for vehicle in vehicles),
        packets_per_s=packets,
        switches_per_s=load.switches_per_frame * rate_hz,
        capacity_packets_per_s=packets / busy if busy > 0 else 1.0 / cost.transaction_s,
        utilisation=busy,
        vehicles_that_fit=fit,
        warning=warning,
        onboard=load,
    )


def estimate_budget(
    config: StationConfig,
    *,
    models: Mapping[int, str] | None = None,
    costs: Mapping[str, DongleCost] = DONGLE_COSTS,
    poll_hz: float | None = None,
) -> tuple[DongleBudget, ...]:
    """One budget per declared radio, in ``config.radios`` order, for the configured mode.

    Offboard: setpoints plus ``poll_hz`` (default ``POLL_HZ_PER_VEHICLE``) polls per vehicle.
    Onboard (``control.mode: onboard``): the mocap broadcasts in ``control.broadcast``'s
    packing plus ``poll_hz`` (default ``ONBOARD_POLL_HZ_PER_VEHICLE``) telemetry polls.

    ``models`` gives the dongle model per radio index (``PA`` or ``CR2``); radios it does not
    name use ``config.sim.model_of(index)``, which is what ``--sim`` builds. Real dongles are
    only identified when they are opened, so pass the detected models once they are known.

    Raises:
        KeyError: when a model has no entry in ``costs``.
    """
    chosen = models or {}
    onboard = config.onboard
    payload: BroadcastPayload = config.control.broadcast
    budgets = []
    for radio in config.radios:
        model = chosen.get(radio.index, config.sim.model_of(radio.index))
        vehicles = config.vehicles_on(radio.index)
        rate_hz = config.mocap.rate_hz
        if onboard:
            polls = ONBOARD_POLL_HZ_PER_VEHICLE if poll_hz is None else poll_hz
            budgets.append(
                _onboard_dongle(
                    radio.index, model, vehicles, rate_hz, costs[model], payload.value, polls
                )
            )
        else:
            polls = POLL_HZ_PER_VEHICLE if poll_hz is None else poll_hz
            budgets.append(_one_dongle(radio.index, model, vehicles, rate_hz, costs[model], polls))
    return tuple(budgets)
