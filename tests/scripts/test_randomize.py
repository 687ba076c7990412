"""The ``randomize:`` section: parsing, messages, and draws that depend on the seed only."""

from __future__ import annotations

from pathlib import Path

import pytest

from swarmctl.config import load
from swarmctl.errors import ScriptError
from swarmctl.scripts import FaultStep, MocapFaultStep, bind_script, load_script, loads_script
from swarmctl.scripts.randomize import Range, draw_faults

ROOT = Path(__file__).resolve().parents[2]
FOUR = str(ROOT / "configs" / "four.yaml")
NAMES = {
    "vehicles": ["cf1", "cf2", "cf3", "cf4"],
    "bodies": ["cf1", "cf2", "cf3", "cf4"],
    "radios": [0, 1],
}

SCRIPT = f"""
config: {FOUR}
duration_s: 20
steps:
  - {{at: 2.5, takeoff: all}}
randomize:
  - {{mocap_dropout: [cf1, cf2], at: [5, 15], duration_s: [0.05, 1.5]}}
  - {{server_stop: [0.05, 0.5], at: [5, 15], chance: 0.5}}
  - {{radio_loss: all, percent: [0, 40]}}
  - {{wind: [[-0.03, 0.03], 0.01, 0], vehicle: all, at: [4, 15], duration_s: [0.3, 2]}}
  - {{unplug: [0, 1], at: [6, 15], chance: 0.25}}
"""


def _draw(seed: int, text: str = SCRIPT) -> list[str]:
    return [d.text for d in draw_faults(loads_script(text).randomize, seed, **NAMES)]  # type: ignore[arg-type]


def test_parses_ranges_choices_and_all() -> None:
    generators = loads_script(SCRIPT).randomize
    assert [g.kind for g in generators] == [
        "mocap_dropout",
        "server_stop",
        "radio_loss",
        "wind",
        "unplug",
    ]
    dropout, stop, loss, wind, unplug = generators
    assert dropout.targets == ("cf1", "cf2")
    assert not dropout.every
    assert dropout.numbers["duration_s"] == Range(0.05, 1.5)
    assert stop.numbers["duration_s"] == Range(0.05, 0.5)
    assert stop.chance == 0.5
    assert loss.every
    assert loss.numbers["percent"] == Range(0.0, 40.0)
    assert wind.force_n == (Range(-0.03, 0.03), Range(0.01, 0.01), Range(0.0, 0.0))
    assert unplug.targets == (0, 1)


def test_the_same_seed_draws_the_same_faults_and_another_seed_others() -> None:
    assert _draw(7) == _draw(7)
    assert _draw(7) != _draw(8)


def test_all_gives_each_target_its_own_draw_within_the_ranges() -> None:
    for seed in range(20):
        drawn = draw_faults(loads_script(SCRIPT).randomize, seed, **NAMES)  # type: ignore[arg-type]
        losses = [d.step for d in drawn if d.text.startswith("radio_loss")]
        assert [s.fault.vehicle for s in losses if isinstance(s, FaultStep)] == NAMES["vehicles"]
        for step in losses:
            assert isinstance(step, FaultStep)
            assert 0.0 <= float(step.fault.params["percent"]) <= 40.0  # type: ignore[arg-type]
        dropouts = [d.step for d in drawn if isinstance(d.step, MocapFaultStep) and d.step.body]
        assert len(dropouts) == 1
        assert 5 <= dropouts[0].at <= 15
        assert 0.05 <= dropouts[0].duration_s <= 1.5
        gusts = [d.step for d in drawn if d.text.startswith("wind")]
        assert len(gusts) == 4
        assert all(isinstance(g, FaultStep) and g.fault.kind == "gust" for g in gusts)


def test_chance_keeps_the_other_draws_in_place() -> None:
    """A generator that does not fire still makes its draws, so the others do not shift."""
    never = SCRIPT.replace("chance: 0.5", "chance: 0")
    always = SCRIPT.replace("chance: 0.5", "chance: 1")
    for seed in range(10):
        without = [t for t in _draw(seed, never) if not t.startswith("server_stop")]
        with_it = [t for t in _draw(seed, always) if not t.startswith("server_stop")]
        assert without == with_it
        assert any(t.startswith("server_stop") for t in _draw(seed, always))
        assert not any(t.startswith("server_stop") for t in _draw(seed, never))


def test_chance_fires_in_about_that_share_of_runs() -> None:
    fired = sum(any(t.startswith("unplug") for t in _draw(seed)) for seed in range(400))
    assert 60 <= fired <= 140  # 25 % of 400 is 100; the bounds are > 4 standard deviations


def test_the_drawn_text_gives_the_values_the_step_uses() -> None:
    text = (
        SCRIPT.split("randomize:")[0]
        + "randomize:\n  - {mocap_dropout: cf3, at: 7.25, duration_s: 0.5}\n"
    )
    (drawn,) = draw_faults(loads_script(text).randomize, 1, **NAMES)  # type: ignore[arg-type]
    assert drawn.text == "mocap_dropout cf3 at 7.25 s for 0.50 s"
    assert drawn.step == MocapFaultStep(7.25, 0.5, "cf3", 0)


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("{mocap_dropout: cf1, at: [5, 1], duration_s: 1}", "randomize[0].at: range [5, 1] ends"),
        ("{radio_loss: all, percent: [0, 140]}", "randomize[0].percent: 140 is more than 100"),
        ("{radio_loss: all}", "randomize[0]: radio_loss needs percent"),
        ("{unplug: [0, x]}", "randomize[0].unplug: expected a radio index"),
        ("{wind: [0, 0], at: 1}", "randomize[0].wind: expected [fx, fy, fz]"),
        ("{server_stop: 0.5, chance: [0, 1]}", "randomize[0].chance: expected one probability"),
        ("{mocap_dropout: cf1, duration: 1}", "unknown key `duration`"),
        ("{takeoff: all}", "randomize[0]"),
    ],
)
def test_errors_name_the_entry_and_the_key(entry: str, message: str) -> None:
    text = f"duration_s: 20\nrandomize:\n  - {entry}\n"
    with pytest.raises(ScriptError, match=r"<script>:3: ") as caught:
        loads_script(text)
    assert message in str(caught.value)


def test_bind_refuses_a_target_the_configuration_lacks() -> None:
    text = SCRIPT.replace("[cf1, cf2]", "[cf1, cf9]")
    with pytest.raises(ScriptError, match=r"randomize\[0\]: unknown body 'cf9'"):
        bind_script(loads_script(text, "x.yaml"), load(FOUR))


def test_a_wind_step_with_a_duration_is_a_gust() -> None:
    text = "duration_s: 9\nsteps:\n  - {at: 3, wind: [0.02, 0, 0], vehicle: cf2, duration_s: 1.5}\n"
    (step,) = loads_script(text).steps
    assert isinstance(step, FaultStep)
    assert step.fault.kind == "gust"
    assert step.fault.vehicle == "cf2"
    assert step.fault.params["duration_s"] == 1.5


def test_the_shipped_campaign_loads_and_binds() -> None:
    path = ROOT / "configs" / "campaigns" / "faults-4.yaml"
    script = load_script(path)
    assert script.randomize
    assert script.config is not None
    bind_script(script, load(script.config))
