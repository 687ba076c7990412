"""The onboard-mode radio budget: mocap broadcasts per frame, and what is left for unicast.

The golden numbers are worked out by hand from the timing model's constants (docs/radio.md
"Timing model"): USB bytes at 12 Mbit/s = 0.6667 µs each; air time of n bytes at 2M =
(8·(1 + 5 + n + 2) + 9) / 2 µs.
"""

from __future__ import annotations

from typing import Any

import pytest

from swarmctl.model import DataRate
from swarmctl.radio.budget import (
    DONGLE_COSTS,
    estimate_budget,
    frame_packet_sizes,
    onboard_vehicles_that_fit,
    out_transfers,
)
from tests.config.build import build, load_data


def _onboard(counts: list[int], model: str, payload: str, **changes: object) -> dict[str, Any]:
    """``counts[i]`` vehicles on radio i, each dongle on its own 2M channel."""
    vehicles = []
    for radio, count in enumerate(counts):
        for _ in range(count):
            k = len(vehicles)
            vehicles.append(
                {
                    "name": f"cf{k}",
                    "uri": f"radio://{radio}/{80 + 5 * radio}/2M/E7E7E7E7{k:02X}",
                    "start": [(k % 10) * 0.5 - 2.5, (k // 10) * 0.4 - 2.5, 0],
                }
            )
    return build(
        {
            "radios": [{"index": i} for i in range(len(counts))],
            "vehicles": vehicles,
            "control.mode": "onboard",
            "control.broadcast": payload,
            "sim.dongle_model": model,
            **changes,
        }
    )


def test_packing_follows_crtp_md_section_5() -> None:
    """Positions: 1 header + 4 × 7 bytes = 29; poses: header + type byte + 2 × 11 = 24."""
    assert frame_packet_sizes(17, "positions") == [29, 29, 29, 29, 8]
    assert frame_packet_sizes(5, "poses") == [24, 24, 13]
    assert out_transfers([29, 29, 29, 29, 8], inline=False) == [[29, 29], [29, 29], [8]]
    assert out_transfers([24, 24, 13], inline=True) == [[24], [24], [13]]
    # Only an OUT over 32 bytes is split in two: smaller packets never pair.
    assert out_transfers([24, 24, 13, 13], inline=False) == [[24, 24], [13], [13]]
    assert out_transfers([8, 8, 15, 15, 22, 22], inline=False) == [[8], [8], [15], [15], [22, 22]]


def test_seventeen_positions_on_a_pa() -> None:
    """17 vehicles, one channel, 100 Hz, positions: 5 packets in 3 OUTs, 4 control transfers.

    A 58-byte pair: 0.825 ms bulk OUT + 58 × 0.6667 µs = 38.67 µs + 2 × (29 µs upload +
    130 µs + 152.5 µs air + 6 µs IRQ) = 1.49867 ms; the 8-byte rest: 0.825 + 5.33 µs + 8 +
    130 + 68.5 + 6 µs = 1.04283 ms. Frame = 2 × 1.49867 + 1.04283 + 4 × 1 ms = 8.04017 ms, so
    80.40 % of the time at 100 Hz and 19.60 % left. A poll (1-byte ping, 32-byte log block
    back): 0.825 + 0.67 µs + (1 + 130 + 40.5 + 130 + 164.5 + 6 µs) + 0.825 + 33 × 0.6667 µs =
    2.14467 ms, plus a 1 ms address switch = 3.14467 ms: 0.19598 / 0.00314467 = 62.32 polls/s,
    3.666 Hz per vehicle. Needed: 80.40 % + 34 polls × 3.14467 ms = 91.09 %.

    20 fit: five 29-byte packets, 2 pairs + one (0.825 + 19.33 µs + 317.5 µs = 1.16183 ms), so
    8.15917 ms = 81.59 % + 40 × 3.14467 ms = 94.17 %; a 21st adds an 8-byte packet: 9.20200 ms
    = 92.02 % + 42 × 3.14467 ms = 105.2 %.
    """
    budget = estimate_budget(load_data(_onboard([17], "PA", "positions")))[0]
    split = budget.onboard
    assert split is not None
    assert (split.packets_per_frame, split.transfers_per_frame) == (5, 3)
    assert split.switches_per_frame == 4
    assert split.frame_s == pytest.approx(8.04017e-3, abs=1e-8)
    assert split.broadcast_packets_per_s == 500
    assert split.broadcast_share == pytest.approx(0.804017, abs=1e-6)
    assert split.unicast_share == pytest.approx(0.195983, abs=1e-6)
    assert split.poll_s == pytest.approx(3.14467e-3, abs=1e-8)
    assert split.polls_per_s == pytest.approx(62.32, abs=0.01)
    assert split.telemetry_hz == pytest.approx(3.666, abs=0.001)
    assert budget.utilisation == pytest.approx(0.9109, abs=1e-4)
    assert budget.vehicles_that_fit == 20
    assert budget.warning is None


def test_thirty_eight_poses_fill_a_crazyradio_2() -> None:
    """38 vehicles, poses, CR2 inline: 19 packets of 24 bytes, one OUT each, no switches.

    One OUT: 0.1875 ms + (8 + 24) × 0.6667 µs = 21.33 µs + 130 µs + 132.5 µs air + 6 µs =
    0.47733 ms; × 19 = 9.06933 ms, 90.69 % at 100 Hz, 9.31 % left. A poll: 0.1875 + 9 B
    (6 µs) + (130 + 40.5 + 130 + 164.5 + 6 µs) + 0.1875 + 34 B (22.67 µs) = 0.87467 ms:
    0.093067 / 0.00087467 = 106.40 polls/s, 2.800 Hz per vehicle. Needed: 90.69 % + 76 ×
    0.87467 ms = 97.34 %. A 39th vehicle takes a 20th packet of 13 bytes: 0.1875 ms + 21 ×
    0.6667 µs (14 µs) + 130 + 88.5 µs air + 6 µs = 0.42600 ms, so 94.953 % + 78 × 0.87467 ms =
    101.78 %: 38 fit.
    """
    budgets = estimate_budget(load_data(_onboard([38, 38, 38], "CR2", "poses")))
    for budget in budgets:
        split = budget.onboard
        assert split is not None
        assert (split.packets_per_frame, split.transfers_per_frame) == (19, 19)
        assert split.switches_per_frame == 0
        assert split.frame_s == pytest.approx(9.06933e-3, abs=1e-8)
        assert split.polls_per_s == pytest.approx(106.40, abs=0.01)
        assert split.telemetry_hz == pytest.approx(2.800, abs=0.001)
        assert budget.utilisation == pytest.approx(0.9734, abs=1e-4)
        assert budget.vehicles_that_fit == 38
        assert budget.warning is None
    assert onboard_vehicles_that_fit(DONGLE_COSTS["CR2"], 100, "poses") == 38
    (over,) = estimate_budget(load_data(_onboard([39], "CR2", "poses")))
    assert over.utilisation == pytest.approx(1.0178, abs=1e-4)
    assert over.warning == (
        "radio 0 (CR2) is over budget in onboard mode: 39 vehicles need 2000 broadcast "
        "packets/s (poses) and 78 polls/s, 102% of its time; about 38 fit at 100 Hz. Move a "
        "vehicle to another radio, lower mocap.rate_hz, broadcast positions instead of poses"
    )


def test_vehicles_on_two_channels_need_a_broadcast_on_each() -> None:
    """Two PA vehicles on channels 80 and 90: one 8-byte packet per channel, and besides the
    4 broadcast switches, 2 channel hops (there and back) per frame."""
    data = _onboard([2], "PA", "positions")
    data["vehicles"][1]["uri"] = "radio://0/90/2M/E7E7E7E701"
    (budget,) = estimate_budget(load_data(data))
    split = budget.onboard
    assert split is not None
    assert (split.pipes, split.packets_per_frame, split.switches_per_frame) == (2, 2, 6)


def test_offboard_is_unchanged_by_the_mode_keys() -> None:
    offboard = _onboard([3], "PA", "positions", **{"control.mode": "offboard"})
    (budget,) = estimate_budget(load_data(offboard))
    assert budget.onboard is None
    assert budget.utilisation == pytest.approx(0.96)  # test_budget.py's three-on-a-PA case


def test_a_250k_broadcast_costs_its_air_time() -> None:
    """One vehicle at 250K: an 8-byte packet on air (8·16 + 9) / 250 kbit/s = 548 µs."""
    data = _onboard([1], "PA", "positions")
    data["vehicles"][0]["uri"] = "radio://0/80/250K/E7E7E7E700"
    (slow,) = estimate_budget(load_data(data))
    (fast,) = estimate_budget(load_data(_onboard([1], "PA", "positions")))
    assert slow.onboard is not None
    assert fast.onboard is not None
    assert slow.onboard.frame_s - fast.onboard.frame_s == pytest.approx(548e-6 - 68.5e-6)
    assert DataRate.RATE_250K.bits_per_second == 250_000
