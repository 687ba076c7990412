"""The conformance suite against a real dongle and Crazyflie (``pytest -m hardware``).

Needs one Crazyradio and one powered Crazyflie. ``SWARMCTL_TEST_URI`` names the vehicle
(default ``radio://0/80/2M/E7E7E7E7E7``); ``SWARMCTL_TEST_URI2`` optionally names a second one
for the two-vehicle timing checks; ``SWARMCTL_TEST_EMPTY_CHANNEL`` is a channel where nothing
answers (default 40). Checks that need an unplug on demand or a dongle-side request counter
skip themselves.
"""

from __future__ import annotations

import os
import time
from typing import TYPE_CHECKING

import pytest

from swarmctl.model import parse_radio_uri
from swarmctl.radio.crazyradio import Crazyradio
from tests.radio.conformance import CHECKS, Rig, Target, run_check

if TYPE_CHECKING:
    from collections.abc import Iterator

pytestmark = pytest.mark.hardware


def _target(text: str) -> Target:
    uri = parse_radio_uri(text)
    return Target(uri.channel, uri.datarate, uri.address)


@pytest.fixture
def rig() -> Iterator[Rig]:
    uri = parse_radio_uri(os.environ.get("SWARMCTL_TEST_URI", "radio://0/80/2M/E7E7E7E7E7"))
    second = os.environ.get("SWARMCTL_TEST_URI2")
    dongle = uri.dongle
    radio = (
        Crazyradio.open(index=dongle) if isinstance(dongle, int) else Crazyradio.open(serial=dongle)
    )
    yield Rig(
        radio=radio,
        backend=None,
        vehicle=Target(uri.channel, uri.datarate, uri.address),
        empty_channel=int(os.environ.get("SWARMCTL_TEST_EMPTY_CHANNEL", "40")),
        now=time.monotonic,
        second_vehicle=_target(second) if second else None,
    )
    radio.close()


@pytest.mark.parametrize(("function", "needs"), CHECKS, ids=[f.__name__ for f, _ in CHECKS])
def test_conformance(function, needs, rig: Rig) -> None:  # type: ignore[no-untyped-def]
    run_check(function, needs, rig)
