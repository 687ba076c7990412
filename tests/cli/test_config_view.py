"""The ``config check`` summary rendered headless, compared with golden text at width 80."""

from __future__ import annotations

import io

from rich.console import Console

from swarmctl.config import StationConfig, loads
from swarmctl.radio.budget import estimate_budget
from swarmctl.ui import config_summary, print_config_summary
from tests.config.build import CONFIGS, build, load_data

ONE_GOLDEN = """\
configs/one.yaml: valid — 1 vehicle(s) on 1 radio(s)
Radios
radio model power ARC ARD  vehicles
───────────────────────────────────
0     PA    3     3   auto cf1
Vehicles
vehicle uri                        ch rate address    body start m profile
──────────────────────────────────────────────────────────────────────────
cf1     radio://0/80/2M/E7E7E7E7E7 80 2M   E7E7E7E7E7 cf1  0 0 0   default
Mocap VRPN 127.0.0.1:3883, TCP only, 100 Hz, z up [x y z], trackers, stale 0.1 s
Radio budget (estimate)
radio model vehicles packets/s capacity/s load fit
──────────────────────────────────────────────────
0     PA           1       110        500  22%   3
"""


def _shipped(name: str) -> StationConfig:
    """A shipped config, named by its repository path whatever the checkout's location."""
    return loads((CONFIGS / name).read_text(encoding="utf-8"), f"configs/{name}")


def _render(renderable: object, width: int = 80) -> str:
    console = Console(file=io.StringIO(), width=width, color_system=None)
    console.print(renderable)
    output = console.file.getvalue()  # type: ignore[attr-defined]
    return "".join(line.rstrip() + "\n" for line in output.splitlines())


def test_one_yaml_summary_matches_the_golden_text() -> None:
    config = _shipped("one.yaml")
    summary = config_summary(config, estimate_budget(config))
    assert _render(summary) == ONE_GOLDEN


def test_four_yaml_summary_fits_80_columns() -> None:
    config = _shipped("four.yaml")
    text = _render(config_summary(config, estimate_budget(config)))
    assert max(len(line) for line in text.splitlines()) <= 80
    assert "cf4     radio://1/90/2M/E7E7E7E704 90 2M   E7E7E7E704 cf4  0.5 0.5 0   default" in text
    assert "Gesture leader hand: take off above 1.6 m, land below 0.4 m" in text
    assert "1     PA    3     3   auto cf3, cf4" in text


def test_warnings_serials_trackers_and_tuned_profiles_are_shown() -> None:
    vehicles = [
        {
            "name": f"cf{i}",
            "uri": f"radio://0/80/2M/E7E7E7E7{i:02X}",
            "start": [i * 0.3, 0, 0],
            "body": f"T0:{i}",
        }
        for i in range(4)
    ]
    vehicles[0]["gains"] = {"z": {"ki": 2000}}
    data = build(
        {
            "radios": [{"index": 0, "serial": "CAFEBABE00", "ard_us": 500}],
            "vehicles": vehicles,
            "mocap.body_mode": "sensors",
            "mocap.server": "192.168.1.5",
        }
    )
    config = load_data(data)
    text = _render(config_summary(config, estimate_budget(config)), width=120)
    assert text.splitlines()[0] == "t.yaml: valid — 4 vehicle(s) on 1 radio(s), 1 warning(s)"
    assert "0 (serial CAFEBABE00) PA    3     3   500 µs cf0, cf1, cf2, cf3" in text
    assert "default+cf0" in text
    assert "UDP lob + TCP" in text
    assert "sensors of T0" in text
    assert "warning: radio 0 (PA) is over budget" in text


def test_print_config_summary_writes_to_the_stream() -> None:
    config = _shipped("one.yaml")
    stream = io.StringIO()
    print_config_summary(config, estimate_budget(config), stream, width=80)
    lines = stream.getvalue().splitlines()
    assert "".join(line.rstrip() + "\n" for line in lines) == ONE_GOLDEN


ONBOARD_GOLDEN = """\
Radio budget (estimate, onboard: 100 Hz broadcasts of positions)
radio model vehicles pkts/frame pkts/s broadcast left polls/s     each load fit
───────────────────────────────────────────────────────────────────────────────
0     PA           2          1    100       51%  49%     156  78.2 Hz  52%  20
1     PA           1          1    100       50%  50%     231 231.1 Hz  51%  20
"""


def test_onboard_mode_shows_the_broadcast_budget() -> None:
    """Radio 0 serves cf1 and cf2 on channel 80, radio 1 serves cf3 on channel 90, 100 Hz.

    Radio 0: one 15-byte packet (1 + 2 × 7): 0.825 ms + 15 × 0.6667 µs (10 µs) + 15 µs upload
    + 130 µs + 96.5 µs air + 6 µs = 1.0825 ms, plus 4 × 1 ms of switches = 5.0825 ms per frame:
    50.8 % broadcast, 49.2 % left. A poll is 2.14467 ms (test_budget_onboard.py) + a 1 ms
    address switch = 3.14467 ms: 156.4 polls/s, 78.2 Hz each; load 50.8 % + 4 × 3.14467 ms
    = 52.1 %. Radio 1: one 8-byte packet, 1.04283 + 4 ms = 5.04283 ms: 50.4 %, 49.6 % left;
    a poll without a switch, 2.14467 ms: 231.1 polls/s; load 50.4 % + 2 × 2.14467 ms = 50.9 %.
    Either fits 20 such vehicles (test_budget_onboard.py's PA figures).
    """
    config = load_data(build({"control.mode": "onboard"}))
    text = _render(config_summary(config, estimate_budget(config)))
    assert max(len(line) for line in text.splitlines()) <= 80
    assert text.endswith(ONBOARD_GOLDEN)
    assert "packets/s capacity/s" not in text  # the offboard table is not shown
