"""``swarmctl scan``: dongles and vehicles found, on the simulated hardware."""

from __future__ import annotations

import io
from typing import TYPE_CHECKING

import pytest

from swarmctl.cli import main
from swarmctl.cli.scan_cmd import collect_scan
from swarmctl.config import loads
from swarmctl.errors import RadioNotFound, RadioPermissionError
from swarmctl.model import DEFAULT_ADDRESS
from swarmctl.protocol.crazyradio import RadioModel
from swarmctl.sim.air import Air
from swarmctl.sim.clock import ManualClock
from swarmctl.sim.usb.backend import SimDongleSpec, SimUsbBackend
from swarmctl.ui.scan_view import DongleRow, FoundRow, ScanProgressBar, print_scan
from tests.vehicle.fakes import SafelinkPeer

if TYPE_CHECKING:
    from pathlib import Path

CONFIG = """
radios:
  - index: 0
  - index: 1
mocap:
  server: tcp://127.0.0.1:3883
vehicles:
  - {name: cf1, uri: radio://0/80/2M/E7E7E7E701, start: [0, 0, 0]}
  - {name: cf2, uri: radio://1/7/250K/E7E7E7E702, start: [1, 0, 0]}
sim:
  dongle_models: {1: CR2}
"""


def test_scan_sim_lists_the_dongles_and_exactly_the_configured_vehicles(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "two.yaml"
    path.write_text(CONFIG.replace("250K", "1M"), encoding="utf-8")
    assert main(["scan", str(path), "--sim"]) == 0
    out = capsys.readouterr().out
    assert "CAFE000000" in out
    assert "99.55" in out
    assert "CR2" in out
    # the PA reaches both vehicles; the CR2 too (both at 1M/2M, channels ≤ 100)
    for uri in ("radio://0/80/2M/E7E7E7E701", "radio://0/7/1M/E7E7E7E702",
                "radio://1/80/2M/E7E7E7E701", "radio://1/7/1M/E7E7E7E702"):  # fmt: skip
        assert uri in out
    assert out.count("radio://") == 4


def test_a_cr2_cannot_see_a_250k_vehicle_but_a_pa_can() -> None:
    config = loads(CONFIG.replace("dongle_models: {1: CR2}", "dongle_model: PA"))
    air = Air()
    for vehicle in config.vehicles:
        air.add(SafelinkPeer(vehicle.uri.channel, vehicle.uri.datarate, vehicle.uri.address))
    backend = SimUsbBackend(
        air,
        ManualClock(),
        [SimDongleSpec(model=RadioModel.PA), SimDongleSpec(model=RadioModel.CR2)],
    )
    addresses = [v.uri.address for v in config.vehicles]
    dongles, found = collect_scan(backend, config, addresses, ScanProgressBar(io.StringIO()))
    assert [d.model for d in dongles] == ["PA", "CR2"]
    seen = {(row.dongle, row.uri, row.name) for row in found}
    assert seen == {
        (0, "radio://0/80/2M/E7E7E7E701", "cf1"),
        (0, "radio://0/7/250K/E7E7E7E702", "cf2"),
        (1, "radio://1/80/2M/E7E7E7E701", "cf1"),
    }


def test_no_dongle_is_one_clear_error() -> None:
    backend = SimUsbBackend(Air(), ManualClock(), [])
    with pytest.raises(RadioNotFound, match="no Crazyradio found"):
        collect_scan(backend, None, [DEFAULT_ADDRESS], ScanProgressBar(io.StringIO()))


def test_a_permission_problem_names_the_udev_rule() -> None:
    backend = SimUsbBackend(Air(), ManualClock(), [SimDongleSpec(permission_denied=True)])
    with pytest.raises(RadioPermissionError, match=r"udev rule .*1915"):
        collect_scan(backend, None, [DEFAULT_ADDRESS], ScanProgressBar(io.StringIO()))


def test_scan_sim_needs_a_config(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scan", "--sim"]) == 1
    assert "needs a CONFIG" in capsys.readouterr().err


def test_the_view_says_when_nobody_answered() -> None:
    out = io.StringIO()
    print_scan([DongleRow(0, None, "99.55", "PA")], [], [DEFAULT_ADDRESS], out)
    assert "no permission" in out.getvalue()
    assert "No vehicle answered on any channel (addresses E7E7E7E7E7)" in out.getvalue()
    out = io.StringIO()
    row = FoundRow(0, 80, "2M", DEFAULT_ADDRESS, "radio://0/80/2M/E7E7E7E7E7", "cf1")
    print_scan([DongleRow(0, "CAFE", "99.55", "PA")], [row], [DEFAULT_ADDRESS], out)
    assert "radio://0/80/2M/E7E7E7E7E7" in out.getvalue()
