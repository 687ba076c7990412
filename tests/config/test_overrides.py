"""``KEY.PATH=VALUE`` settings (``swarmctl campaign --set``) applied before validation."""

from __future__ import annotations

from pathlib import Path

import pytest

from swarmctl.config import load, loads
from swarmctl.errors import ConfigError

FOUR = Path(__file__).resolve().parents[2] / "configs" / "four.yaml"


def test_a_setting_changes_the_profile_every_vehicle_flies() -> None:
    default = load(FOUR)
    tuned = load(FOUR, ["control.profile=tuned"])
    assert {v.gains.name for v in default.vehicles} == {"default"}
    assert {v.gains.name for v in tuned.vehicles} == {"tuned"}
    assert tuned.vehicles[0].gains.xy != default.vehicles[0].gains.xy


def test_values_are_yaml_and_list_items_are_reached_by_index() -> None:
    config = load(
        FOUR,
        [
            "vehicles[1].gains.profile=seed",
            "flight.takeoff_height_m=0.75",
            "sim.faults=[{kind: uplink_loss, vehicle: cf1, percent: 5}]",
        ],
    )
    assert [v.gains.name for v in config.vehicles] == ["default", "seed", "default", "default"]
    assert config.flight.takeoff_height_m == 0.75
    assert [(f.kind, f.vehicle) for f in config.sim.faults] == [("uplink_loss", "cf1")]


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ("control.profile", "--set 'control.profile': expected KEY.PATH=VALUE"),
        ("control.profile=fast", "control.profile: unknown profile 'fast'"),
        ("control.profle=tuned", "control.profle: unknown key (did you mean 'profile'?)"),
        ("vehicles[9].name=x", "--set vehicles[9].name: '9' does not fit vehicles"),
        ("flight.takeoff_height_m=[1", "--set flight.takeoff_height_m: the value is not valid"),
    ],
)
def test_a_bad_setting_is_one_line_naming_it(setting: str, message: str) -> None:
    with pytest.raises(ConfigError) as caught:
        load(FOUR, [setting])
    assert message in str(caught.value)
    assert "\n" not in str(caught.value)


def test_settings_apply_to_text_as_well() -> None:
    text = FOUR.read_text()
    assert loads(text, "four.yaml", ["sim.seed=7"]).sim.seed == 7
