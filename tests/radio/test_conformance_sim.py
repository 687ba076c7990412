"""The conformance suite against the simulated Crazyradio PA and 2.0 (virtual time)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

from swarmctl.model import DataRate
from swarmctl.protocol.crazyradio import RadioModel
from swarmctl.radio.crazyradio import Crazyradio
from swarmctl.sim.air import Air
from swarmctl.sim.clock import ManualClock
from swarmctl.sim.usb.backend import SimDongleSpec, SimUsbBackend
from tests.radio.conformance import CHECKS, Rig, Target, run_check
from tests.radio.peers import LinkPeer

if TYPE_CHECKING:
    from collections.abc import Iterator

VEHICLE = Target(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
SECOND = Target(90, DataRate.RATE_2M, 0xE7E7E7E7E7)  # same address: one switch per visit


@pytest.fixture(params=[RadioModel.PA, RadioModel.CR2], ids=["PA", "CR2"])
def rig(request: pytest.FixtureRequest) -> Iterator[Rig]:
    air = Air()
    for target in (VEHICLE, SECOND):
        air.add(LinkPeer(target.channel, target.datarate, target.address))
    clock = ManualClock()
    backend = SimUsbBackend(air, clock, [SimDongleSpec(model=request.param)])
    radio = Crazyradio.open(backend=backend)
    yield Rig(
        radio=radio,
        backend=backend,
        vehicle=VEHICLE,
        empty_channel=40,
        now=clock.now,
        second_vehicle=SECOND,
        dongle_requests=lambda: backend.dongles[0].control_transfer_count,
        unplug=lambda: backend.unplug(0),
    )
    radio.close()


@pytest.mark.parametrize(("function", "needs"), CHECKS, ids=[f.__name__ for f, _ in CHECKS])
def test_conformance(function, needs, rig: Rig) -> None:  # type: ignore[no-untyped-def]
    run_check(function, needs, rig)
