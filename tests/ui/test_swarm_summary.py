"""The per-dongle summary lines and the attention line: pure functions of snapshot and layout."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from rich.console import Group

from swarmctl.config import load
from swarmctl.model import Alert, SwarmSnapshot, VehicleSnapshot
from swarmctl.ui.swarm_summary import (
    DongleGroup,
    SwarmLayout,
    attention,
    attention_text,
    dongle_summaries,
    summary_lines,
)
from swarmctl.ui.views import ViewThresholds
from tests.ui.snapshots import CONNECTING, HOVERING, LOST, WEAK
from tests.ui.test_views import colour, render

CONFIGS = Path(__file__).resolve().parents[2] / "configs"

GROUNDED = replace(HOVERING, name="cf5", state="GROUNDED", ready=True, setpoint=None)
DOWN = replace(HOVERING, name="cf6", state="EMERGENCY")
LAYOUT = SwarmLayout(
    (
        DongleGroup("radio 0", ("cf1", "cf2", "cf3"), budget=0.64),
        DongleGroup("radio 1", ("cf4-long-name", "cf5", "cf6"), budget=1.2),
    )
)
SWARM = SwarmSnapshot(t_s=30.0, vehicles=(HOVERING, WEAK, CONNECTING, LOST, GROUNDED, DOWN))


def test_the_layout_follows_the_configuration_with_its_budget() -> None:
    config = load(CONFIGS / "sixteen.yaml")
    layout = SwarmLayout.from_config(config)
    assert [group.label for group in layout.dongles] == [f"radio {n}" for n in range(4)]
    assert layout.dongles[1].vehicles == ("cf5", "cf6", "cf7", "cf8")
    assert all(group.budget is not None and 0 < group.budget < 1 for group in layout.dongles)


def test_each_dongle_counts_its_vehicles_per_state_and_its_link_health() -> None:
    first, second = dongle_summaries(SWARM, LAYOUT)
    assert first.label == "radio 0"
    assert first.vehicles == 3
    assert dict(first.states) == {"HOVER": 2, "connecting": 1}
    assert first.ack_mean is not None
    assert abs(first.ack_mean - (0.995 + 0.72) / 2) < 1e-9  # the connecting link is not judged
    assert first.ack_min == 0.72
    assert first.attention == 1  # cf2: stale mocap
    assert dict(second.states) == {"LOST": 1, "ready": 1, "EMERGENCY": 1}
    assert second.attention == 2
    assert second.budget == 1.2


def test_vehicles_no_dongle_serves_are_summed_up_last() -> None:
    summaries = dongle_summaries(SWARM, SwarmLayout((DongleGroup("radio 0", ("cf1",)),)))
    assert [(s.label, s.vehicles) for s in summaries] == [("radio 0", 1), ("swarm", 5)]
    (everyone,) = dongle_summaries(SWARM, SwarmLayout())
    assert everyone.vehicles == 6


def test_a_dongle_is_saturated_while_the_station_says_so_in_its_alerts() -> None:
    text = "radio 1 saturated: cf5 gets 80 of 100 setpoints/s; cause: the dongle is full"
    recent = replace(SWARM, alerts=(Alert(25.0, "warning", text),))
    assert [s.saturated for s in dongle_summaries(recent, LAYOUT)] == [False, True]
    old = replace(SWARM, alerts=(Alert(5.0, "warning", text),))
    assert not any(s.saturated for s in dongle_summaries(old, LAYOUT))
    line = summary_lines(dongle_summaries(recent, LAYOUT))
    assert "SATURATED" in render(line).splitlines()[1]
    assert colour(line, "SATURATED") == {"red"}


def test_the_summary_line_puts_attention_and_saturation_before_the_state_counts() -> None:
    lines = render(summary_lines(dongle_summaries(SWARM, LAYOUT))).splitlines()
    assert " ".join(lines[0].split()) == (
        "radio 0 3 cf ! 1 ack 86% min 72% budget 64% 2 HOVER 1 connecting"
    )
    assert lines[1].index("! 2") < lines[1].index("LOST")
    assert "budget 120%" in lines[1]


def test_summary_lines_never_wrap() -> None:
    # In a Group, as the live view shows them: printed alone, rich would re-wrap the Text.
    lines = render(Group(summary_lines(dongle_summaries(SWARM, LAYOUT))), width=40).splitlines()
    assert len(lines) == 2
    assert all(len(line) <= 40 for line in lines)


def test_attention_reasons_worst_first() -> None:
    thresholds = ViewThresholds()
    assert attention(DOWN, thresholds) == "EMERGENCY"
    assert attention(LOST, thresholds) == "LOST"
    assert attention(WEAK, thresholds) == "STALE"
    assert attention(CONNECTING, thresholds) is None
    assert attention(HOVERING, thresholds) is None
    assert attention(replace(HOVERING, mocap_age_ms=None), thresholds) == "NO MOCAP"
    assert attention(replace(HOVERING, vbat_v=3.0), thresholds) == "LOW BAT"
    assert attention(replace(HOVERING, ack_rate=0.5), thresholds) == "WEAK LINK"


def test_the_attention_line_names_the_worst_first_and_counts_the_rest() -> None:
    text = render(attention_text(SWARM)).strip()
    assert text == "attention 3: cf6 EMERGENCY, cf4-long-name LOST, cf2 STALE"
    many = SwarmSnapshot(
        t_s=0.0,
        vehicles=tuple(
            VehicleSnapshot(f"cf{n}", "HOVER", "lost" if n % 2 else "ready", mocap_age_ms=5.0)
            for n in range(20)
        ),
    )
    assert render(attention_text(many, shown=3)).strip().endswith("cf5 LOST, +7 more")
    assert render(attention_text(replace(SWARM, vehicles=(HOVERING,)))).strip() == (
        "attention: none"
    )
