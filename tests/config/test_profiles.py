"""Built-in gain profiles, custom profiles derived from a base, and per-vehicle overrides."""

from __future__ import annotations

import dataclasses

import pytest

from swarmctl.config import BUILTIN_PROFILES, DEFAULT, SEED, PidGains
from swarmctl.config.profiles import HOVER_THRUST, LOOP_NAMES, PID_FIELDS, derive_profile
from tests.config.build import build, load_data


def test_seed_is_table_4_1_as_published() -> None:
    assert (SEED.xy.kp, SEED.xy.ki, SEED.xy.kd) == (20.0, 10.0, 22.0)
    assert (SEED.z.kp, SEED.z.ki, SEED.z.kd) == (10_000.0, 15_000.0, 2_000.0)
    assert (SEED.yaw.kp, SEED.yaw.ki, SEED.yaw.kd) == (10.0, 0.35, 1.0)
    assert all(getattr(SEED, loop).d_filter_hz == 0.0 for loop in LOOP_NAMES)


def test_default_is_the_retuned_profile() -> None:
    assert (DEFAULT.xy.kp, DEFAULT.xy.ki, DEFAULT.xy.kd, DEFAULT.xy.d_filter_hz) == (
        20.0,
        10.0,
        22.0,
        10.0,
    )
    assert (DEFAULT.z.kp, DEFAULT.z.ki, DEFAULT.z.kd, DEFAULT.z.d_filter_hz) == (
        9_600.0,
        1_100.0,
        15_000.0,
        10.0,
    )
    assert DEFAULT.z.ki * DEFAULT.z.i_limit == pytest.approx(7_500.0)  # integral authority
    assert (DEFAULT.yaw.kp, DEFAULT.yaw.ki, DEFAULT.yaw.kd) == (3.0, 0.0, 0.0)


def test_default_z_meets_the_routh_bound_and_seed_z_does_not() -> None:
    # ki < kp·kd·S/m with S = 4 × 0.12 N / 65535 per count and m = 29 g (sim.md §4).
    slope = 4 * 0.12 / 65535
    bound = lambda gains: gains.kp * gains.kd * slope / 0.029  # noqa: E731
    assert bound(SEED.z) == pytest.approx(5050, rel=0.01)
    assert SEED.z.ki > bound(SEED.z)
    assert DEFAULT.z.ki < bound(DEFAULT.z)


def test_limits_of_both_profiles() -> None:
    for profile in (SEED, DEFAULT):
        assert profile.hover_thrust == HOVER_THRUST == 38_800
        assert profile.xy.out_limit == 20.0
        assert profile.z.out_limit == 20_000.0
        assert profile.yaw.out_limit == 90.0
        # The Z integral can add the same 7500 counts whatever its ki.
        assert profile.z.ki * profile.z.i_limit == pytest.approx(7_500.0)
        # Hover ± the Z clamp stays inside the RPYT commander's 1000..60000 (sim.md §0).
        assert profile.hover_thrust - profile.z.out_limit > 7_000
        assert profile.hover_thrust + profile.z.out_limit < 60_000
    assert BUILTIN_PROFILES == {"seed": SEED, "default": DEFAULT}


def test_pid_fields_are_the_yaml_keys() -> None:
    assert PID_FIELDS == ("kp", "ki", "kd", "i_limit", "out_limit", "d_filter_hz")


def test_derive_profile_changes_only_what_is_named() -> None:
    derived = derive_profile(SEED, "mine", {"z": {"ki": 4000.0}}, hover_thrust=40_000)
    assert derived.name == "mine"
    assert derived.z == dataclasses.replace(SEED.z, ki=4000.0)
    assert (derived.xy, derived.yaw) == (SEED.xy, SEED.yaw)
    assert derived.hover_thrust == 40_000
    assert SEED.z.ki == 15_000.0, "the built-in profile is untouched"


def test_derive_profile_rejects_unknown_loops_and_fields() -> None:
    with pytest.raises(KeyError):
        derive_profile(SEED, "x", {"roll": {"kp": 1.0}})
    with pytest.raises(TypeError):
        derive_profile(SEED, "x", {"z": {"gain": 1.0}})


def test_vehicles_fly_the_default_profile_unless_told() -> None:
    config = load_data(build())
    assert all(v.gains is DEFAULT for v in config.vehicles)
    config = load_data(build({"control.profile": "seed"}))
    assert all(v.gains is SEED for v in config.vehicles)


def test_custom_profiles_derive_from_a_base_and_from_each_other() -> None:
    config = load_data(
        build(
            {
                "control.profiles": {
                    "softer": {"base": "stiff", "xy": {"kp": 15}},
                    "stiff": {"base": "default", "z": {"kp": 12000}, "hover_thrust": 40000},
                },
                "control.profile": "softer",
            }
        )
    )
    stiff, softer = config.profiles["stiff"], config.profiles["softer"]
    assert stiff.z == PidGains(
        kp=12000.0, ki=1100.0, kd=15000.0, i_limit=7500 / 1100, out_limit=20000.0, d_filter_hz=10.0
    )
    assert stiff.hover_thrust == 40_000
    assert (softer.xy.kp, softer.z.kp, softer.hover_thrust) == (15.0, 12000.0, 40_000)
    assert config.vehicles[0].gains is softer
    assert set(config.profiles) == {"seed", "default", "stiff", "softer"}


def test_vehicle_gains_override_the_chosen_profile() -> None:
    config = load_data(
        build({"vehicles[1].gains": {"profile": "seed", "z": {"ki": 4000}, "hover_thrust": 41000}})
    )
    tuned = config.vehicle("cf2").gains
    assert tuned.name == "seed+cf2"
    assert tuned.z == dataclasses.replace(SEED.z, ki=4000.0)
    assert (tuned.xy, tuned.yaw, tuned.hover_thrust) == (SEED.xy, SEED.yaw, 41_000)
    assert config.vehicle("cf1").gains is DEFAULT
    assert "seed+cf2" not in config.profiles


def test_vehicle_naming_a_profile_without_overrides_shares_it() -> None:
    config = load_data(build({"vehicles[2].gains": {"profile": "seed"}}))
    assert config.vehicle("cf3").gains is SEED
