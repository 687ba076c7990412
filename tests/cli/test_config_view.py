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
