"""The radio budget estimate: packets per dongle against each model's capacity."""

from __future__ import annotations

import pytest

from swarmctl.config import load
from swarmctl.model import DataRate, RadioUri
from swarmctl.radio.budget import (
    AIRTIME_S,
    DONGLE_COSTS,
    POLL_HZ_PER_VEHICLE,
    DongleCost,
    estimate_budget,
    switch_transfers,
)
from tests.config.build import CONFIGS, build, load_data


def _vehicles_on_radio_0(count: int, **changes: object) -> dict[str, object]:
    vehicles = [
        {"name": f"cf{i}", "uri": f"radio://0/80/2M/E7E7E7E7{i:02X}", "start": [i * 0.3, 0, 0]}
        for i in range(count)
    ]
    return build({"radios": [{"index": 0}], "vehicles": vehicles, **changes})


def test_one_vehicle_on_a_pa() -> None:
    (budget,) = estimate_budget(load(CONFIGS / "one.yaml"))
    assert (budget.radio_index, budget.model, budget.vehicles) == (0, "PA", ("cf1",))
    assert budget.packets_per_s == 100 + POLL_HZ_PER_VEHICLE == 110
    assert budget.switches_per_s == 0
    assert budget.utilisation == pytest.approx(110 / 500)
    assert budget.capacity_packets_per_s == pytest.approx(500)
    assert budget.vehicles_that_fit == 3
    assert budget.warning is None


def test_four_yaml_two_per_pa() -> None:
    budgets = estimate_budget(load(CONFIGS / "four.yaml"))
    assert [b.vehicles for b in budgets] == [("cf1", "cf2"), ("cf3", "cf4")]
    for budget in budgets:
        assert budget.packets_per_s == 220
        # Same channel and rate, different address: one transfer per switch, two per period.
        assert budget.switches_per_s == 200
        assert budget.utilisation == pytest.approx(0.64)  # 220 × 2 ms + 200 × 1 ms
        assert budget.capacity_packets_per_s == pytest.approx(343.75)
        assert budget.warning is None


def test_three_fit_on_a_pa_at_100_hz_and_four_do_not() -> None:
    (three,) = estimate_budget(load_data(_vehicles_on_radio_0(3)))
    assert three.utilisation == pytest.approx(0.96)
    assert three.warning is None
    (four,) = estimate_budget(load_data(_vehicles_on_radio_0(4)))
    assert four.utilisation == pytest.approx(1.28)
    assert four.vehicles_that_fit == 3
    assert four.warning == (
        "radio 0 (PA) is over budget: 4 vehicles need 440 packets/s and 400 switches/s, 128% of "
        "its time; about 3 fit at 100 Hz. Move a vehicle to another radio, lower mocap.rate_hz, "
        "or use a Crazyradio 2.0"
    )


def test_a_slower_mocap_rate_frees_the_dongle() -> None:
    (budget,) = estimate_budget(load_data(_vehicles_on_radio_0(4, **{"mocap.rate_hz": 50})))
    assert budget.packets_per_s == 4 * 60
    assert budget.utilisation == pytest.approx((240 * 2 + 200 * 1) / 1000)
    assert budget.warning is None


def test_crazyradio_2_has_no_switch_cost() -> None:
    config = load_data(_vehicles_on_radio_0(4, **{"sim.dongle_model": "CR2"}))
    (budget,) = estimate_budget(config)
    assert budget.model == "CR2"
    # The timing model's CR2 ping is 0.730 ms (1369.9/s), the published ≈1370/s.
    assert budget.utilisation == pytest.approx(440 / 1370, rel=1e-3)
    assert budget.capacity_packets_per_s == pytest.approx(1370, rel=1e-3)
    assert budget.vehicles_that_fit == 12
    assert budget.warning is None


def test_changing_channel_and_address_costs_two_transfers() -> None:
    data = _vehicles_on_radio_0(2)
    data["vehicles"][1]["uri"] = "radio://0/90/2M/E7E7E7E701"
    (budget,) = estimate_budget(load_data(data))
    assert budget.switches_per_s == 400
    assert budget.utilisation == pytest.approx(0.44 + 0.4)


def test_250k_is_limited_by_airtime() -> None:
    data = _vehicles_on_radio_0(1)
    data["vehicles"][0]["uri"] = "radio://0/80/250K/E7E7E7E700"
    (budget,) = estimate_budget(load_data(data))
    assert budget.utilisation == pytest.approx(110 * AIRTIME_S[DataRate.RATE_250K])


def test_detected_models_and_calibrated_timings_replace_the_defaults() -> None:
    config = load(CONFIGS / "four.yaml")
    budgets = estimate_budget(config, models={1: "CR2"})
    assert [b.model for b in budgets] == ["PA", "CR2"]
    slow = {"PA": DongleCost(model="PA", transaction_s=0.004, switch_transfer_s=0.002)}
    (first, second) = estimate_budget(config, costs=slow, poll_hz=0)
    assert first.packets_per_s == 200
    assert first.utilisation == pytest.approx(200 * 0.004 + 200 * 0.002)
    assert first.warning is not None
    assert first.warning.startswith("radio 0 (PA) is over budget")
    assert second.utilisation == first.utilisation


def test_a_radio_without_vehicles() -> None:
    data = build({"radios": [{"index": 0}, {"index": 1}, {"index": 2}]})
    budgets = estimate_budget(load_data(data))
    empty = budgets[2]
    assert (empty.vehicles, empty.packets_per_s, empty.utilisation) == ((), 0, 0)
    assert empty.capacity_packets_per_s == pytest.approx(500)
    assert empty.vehicles_that_fit == 3


def test_switch_transfers_counts_each_setting() -> None:
    a = RadioUri(0, 80, DataRate.RATE_2M, 0xE7E7E7E701)
    assert switch_transfers(a, a) == 0
    assert switch_transfers(a, RadioUri(0, 80, DataRate.RATE_2M, 0xE7E7E7E702)) == 1
    assert switch_transfers(a, RadioUri(0, 90, DataRate.RATE_1M, 0xE7E7E7E702)) == 3


def test_default_timings_come_from_crtp_md() -> None:
    """The timing model's ping reproduces the published figures: 2.000 ms on a PA (500/s), and
    on a CR2 in inline mode 0.1875 + 9 B USB + 130 + 40.5 + 130 + 40.5 + 6 µs + 0.1875 + 3 B USB
    = 0.730 ms, 1369.9/s for the published ≈1370/s (crtp.md §12)."""
    assert 1 / DONGLE_COSTS["PA"].transaction_s == pytest.approx(500)
    assert DONGLE_COSTS["PA"].switch_transfer_s == 1e-3
    assert 1 / DONGLE_COSTS["CR2"].transaction_s == pytest.approx(1370, rel=1e-3)
    assert DONGLE_COSTS["CR2"].switch_transfer_s == 0
