"""One conformance suite for the Crazyradio driver, run against simulated and real dongles.

After trio's ``check_one_way_stream`` and python-can's back-to-back tests (design.md lesson 7):
each ``check_*`` function takes a ``Rig`` — an open driver plus a description of the vehicle(s)
it can reach — and asserts only what a real dongle with a real Crazyflie also shows.
``test_conformance_sim.py`` runs every check against the simulated PA and CR2;
``test_conformance_hardware.py`` runs them under ``-m hardware``. A check that needs something a
rig cannot offer (an unplug on demand, a second vehicle, a dongle-side request counter) lists it
in ``needs`` and is skipped where it is missing.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import pytest

from swarmctl.errors import RadioError, RadioNotFound, RadioUnplugged
from swarmctl.model import BROADCAST_ADDRESS, DataRate
from swarmctl.protocol.crazyradio import InlineMode, RadioModel
from swarmctl.radio.crazyradio import Crazyradio, find_crazyradios


@dataclass(frozen=True)
class Target:
    """Where a vehicle listens."""

    channel: int
    datarate: DataRate
    address: int


@dataclass
class Rig:
    """An open dongle and what it can reach."""

    radio: Crazyradio
    backend: object
    """The pyusb backend the radio was opened with (None = libusb)."""
    vehicle: Target
    empty_channel: int
    """A channel on which nobody answers."""
    now: Callable[[], float]
    """The clock transfers are measured with (virtual in the simulator)."""
    second_vehicle: Target | None = None
    dongle_requests: Callable[[], int] | None = None
    """Vendor requests the dongle itself has received (simulator only)."""
    unplug: Callable[[], None] | None = None

    def has(self, need: str) -> bool:
        """Whether the rig offers ``need``."""
        return {
            "second_vehicle": self.second_vehicle is not None,
            "dongle_requests": self.dongle_requests is not None,
            "unplug": self.unplug is not None,
            "cr2": self.radio.model is RadioModel.CR2,
            "pa": self.radio.model is RadioModel.PA,
        }[need]


Check = Callable[[Rig], None]
CHECKS: list[tuple[Check, tuple[str, ...]]] = []


def check(*needs: str) -> Callable[[Check], Check]:
    """Register a conformance check and what it needs from the rig."""

    def register(function: Check) -> Check:
        CHECKS.append((function, needs))
        return function

    return register


def run_check(function: Check, needs: tuple[str, ...], rig: Rig) -> None:
    """Run one check, skipping it when the rig lacks something it needs."""
    missing = [need for need in needs if not rig.has(need)]
    if missing:
        pytest.skip(f"rig has no {', '.join(missing)}")
    function(rig)


def _aim(rig: Rig, target: Target) -> int:
    return rig.radio.configure(target.channel, target.datarate, target.address)


def _ping_rate(rig: Rig, count: int) -> float:
    start = rig.now()
    for _ in range(count):
        assert rig.radio.send(b"\xff").ack
    return count / (rig.now() - start)


def _is_empty_ack(payload: bytes) -> bool:
    return len(payload) == 1 and payload[0] & 0xF3 == 0xF3


# -- identity -----------------------------------------------------------------------------------


@check()
def check_identity(rig: Rig) -> None:
    """The dongle enumerates with a serial, a version and a model that agree."""
    infos = find_crazyradios(rig.backend)
    assert rig.radio.info.index < len(infos)
    info = infos[rig.radio.info.index]
    assert info.serial == rig.radio.info.serial
    assert info.serial is not None
    assert len(info.serial) >= 1
    assert info.model is rig.radio.model
    if rig.radio.model is RadioModel.CR2:
        assert rig.radio.info.version.major not in (0x00, 0x99)
    else:
        assert rig.radio.info.version.major in (0x00, 0x99)


@check()
def check_missing_dongle_is_not_found(rig: Rig) -> None:
    """Asking for a dongle that is not there raises ``RadioNotFound``."""
    with pytest.raises(RadioNotFound):
        Crazyradio.open(index=99, backend=rig.backend)
    with pytest.raises(RadioNotFound):
        Crazyradio.open(serial="NO-SUCH-SERIAL", backend=rig.backend)


# -- vendor requests and the cache ---------------------------------------------------------------


@check()
def check_every_vendor_request(rig: Rig) -> None:
    """Every setting request is accepted and the link still works afterwards."""
    radio = rig.radio
    radio.set_datarate(DataRate.RATE_1M)
    radio.set_channel(rig.empty_channel)
    radio.set_address(0xE7E7E7E701)
    for power in range(4):
        radio.set_power(power)  # type: ignore[arg-type]
    radio.set_arc(0)
    radio.set_arc(15)
    radio.set_ard_us(2000)
    radio.set_ard_bytes(32)
    radio.set_ack_enable(False)
    radio.set_ack_enable(True)
    radio.set_cont_carrier(True)
    radio.set_cont_carrier(False)
    if radio.model is RadioModel.CR2:
        for mode in (InlineMode.ON, InlineMode.ON_WITH_RSSI, InlineMode.OFF):
            radio.set_inline_mode(mode)
    else:
        with pytest.raises(RadioError):
            radio.set_inline_mode(InlineMode.ON)
    radio.reset_settings()
    _aim(rig, rig.vehicle)
    assert radio.send(b"\xff").ack


@check()
def check_unchanged_settings_are_not_sent(rig: Rig) -> None:
    """``configure`` only sends what differs; repeating a target costs nothing."""
    radio = rig.radio
    _aim(rig, rig.vehicle)
    before = radio.statistics().control_transfers
    dongle_before = rig.dongle_requests() if rig.dongle_requests else 0
    assert _aim(rig, rig.vehicle) == 0
    assert radio.configure(rig.empty_channel, rig.vehicle.datarate, rig.vehicle.address) == 1
    assert radio.configure(rig.empty_channel, DataRate.RATE_1M, 0xE7E7E7E742) == 2
    assert _aim(rig, rig.vehicle) == 3
    assert radio.statistics().control_transfers - before == 6
    if rig.dongle_requests is not None:
        assert rig.dongle_requests() - dongle_before == 6


# -- the data path ------------------------------------------------------------------------------


@check()
def check_ack_and_status_byte(rig: Rig) -> None:
    """A vehicle acks a ping with an empty ack; the status fields are in range."""
    _aim(rig, rig.vehicle)
    ack = rig.radio.send(b"\xff")
    assert ack.ack
    assert 0 <= ack.retries <= rig.radio.arc
    assert _is_empty_ack(ack.payload) or ack.payload
    assert isinstance(ack.power_detector, bool)


@check()
def check_echo_comes_back(rig: Rig) -> None:
    """A port 15 echo packet comes back in a later ack (downlink only rides on acks)."""
    _aim(rig, rig.vehicle)
    echo = b"\xfc\x5a\xa5\x01\x02"  # port 15 ch 0 with both link bits set, as cflib sends
    assert rig.radio.send(echo).ack
    replies = [rig.radio.send(b"\xff").payload for _ in range(10)]
    assert echo in replies


@check()
def check_no_ack_where_nobody_listens(rig: Rig) -> None:
    """On an empty channel every retry is used and no payload comes back."""
    rig.radio.configure(rig.empty_channel, rig.vehicle.datarate, rig.vehicle.address)
    ack = rig.radio.send(b"\xff")
    assert not ack.ack
    assert ack.retries == rig.radio.arc
    assert ack.payload == b""
    assert rig.radio.drain_if_needed() == 0


@check()
def check_broadcast_has_no_in_transfer(rig: Rig) -> None:
    """Broadcasts with the ack off produce no IN data at all, and unicast works after."""
    radio = rig.radio
    radio.configure(rig.vehicle.channel, rig.vehicle.datarate, BROADCAST_ADDRESS)
    for _ in range(5):
        radio.send_no_ack(b"\x60\x00\x01\x02")
    radio.send_no_ack(bytes(range(40)))  # two 20-byte packets in one OUT transfer
    assert radio.drain() == 0
    _aim(rig, rig.vehicle)
    ack = radio.send(b"\xff")
    assert ack.ack


@check()
def check_software_scan_finds_the_vehicle(rig: Rig) -> None:
    """The cflib-style scan reports the vehicle's channel and restores ARC."""
    radio, vehicle = rig.radio, rig.vehicle
    radio.set_arc(3)
    found = radio.scan_channels(
        vehicle.channel - 2, vehicle.channel + 2, datarates=(vehicle.datarate,),
        address=vehicle.address,
    )  # fmt: skip
    assert (vehicle.channel, vehicle.datarate) in found
    assert radio.arc == 3


@check()
def check_firmware_scan_finds_the_vehicle(rig: Rig) -> None:
    """The dongle's own scan (0x21) finds the vehicle's channel at its rate."""
    radio, vehicle = rig.radio, rig.vehicle
    radio.set_datarate(vehicle.datarate)
    radio.set_address(vehicle.address)
    channels = radio.scan_channels_firmware(vehicle.channel, vehicle.channel + 1)
    assert vehicle.channel in channels
    _aim(rig, rig.vehicle)
    assert radio.send(b"\xff").ack


# -- Crazyradio 2.0 ------------------------------------------------------------------------------


@check("cr2")
def check_inline_mode(rig: Rig) -> None:
    """Inline mode reaches vehicles without any control transfer, with RSSI in mode 2."""
    radio = rig.radio
    radio.set_inline_mode(InlineMode.ON)
    before = radio.statistics().control_transfers
    _aim(rig, rig.vehicle)
    assert radio.send(b"\xff").ack
    radio.configure(rig.empty_channel, rig.vehicle.datarate, rig.vehicle.address)
    assert not radio.send(b"\xff").ack
    radio.configure(101, rig.vehicle.datarate, rig.vehicle.address)  # beyond the CR2's range
    assert not radio.send(b"\xff").ack
    assert radio.statistics().control_transfers == before
    radio.set_inline_mode(InlineMode.ON_WITH_RSSI)
    _aim(rig, rig.vehicle)
    ack = radio.send(b"\xff")
    assert ack.ack
    assert ack.rssi_dbm is not None
    assert -128 <= ack.rssi_dbm <= 0
    radio.set_inline_mode(InlineMode.OFF)
    assert radio.configure(rig.vehicle.channel, rig.vehicle.datarate, rig.vehicle.address) == 0
    assert radio.send(b"\xff").ack


@check("cr2")
def check_cr2_legacy_limits(rig: Rig) -> None:
    """Outside inline mode a CR2 stays silent above channel 100 and at 250 kbps."""
    radio = rig.radio
    radio.configure(101, rig.vehicle.datarate, rig.vehicle.address)
    assert not radio.send(b"\xff").ack
    radio.configure(rig.vehicle.channel, DataRate.RATE_250K, rig.vehicle.address)
    assert not radio.send(b"\xff").ack


@check("cr2")
def check_cr2_packet_loss_simulation(rig: Rig) -> None:
    """The CR2's own 30 % uplink loss (0x30) shows as a ≈70 % ack rate with ARC 0."""
    radio = rig.radio
    _aim(rig, rig.vehicle)
    radio.set_arc(0)
    radio.set_packet_loss_simulation(30, 0)
    try:
        acked = sum(radio.send(b"\xff").ack for _ in range(2000))
    finally:
        radio.set_packet_loss_simulation(0, 0)
    assert abs(acked / 2000 - 0.70) <= 0.03


# -- timing --------------------------------------------------------------------------------------


@check("pa")
def check_pa_rate_to_one_vehicle(rig: Rig) -> None:
    """A PA pings one vehicle ≈500 times a second (crtp.md §12), within ±10 %."""
    _aim(rig, rig.vehicle)
    assert _ping_rate(rig, 500) == pytest.approx(500, rel=0.10)


@check("pa", "second_vehicle")
def check_pa_switching_costs_a_control_transfer(rig: Rig) -> None:
    """Each setting that differs between two vehicles costs one ≈1 ms control transfer.

    With one switch per visit (two channels, one address) that is ≈333 packets/s in total.
    """
    assert rig.second_vehicle is not None
    targets = (rig.vehicle, rig.second_vehicle)
    start, transfers = rig.now(), 0
    for i in range(400):
        transfers += _aim(rig, targets[i % 2])
        assert rig.radio.send(b"\xff").ack
    elapsed = rig.now() - start
    assert (elapsed - transfers * 1e-3) / 400 == pytest.approx(2e-3, rel=0.10)
    if transfers == 400:
        assert 400 / elapsed == pytest.approx(333, rel=0.10)


@check("cr2")
def check_cr2_inline_rate_to_one_vehicle(rig: Rig) -> None:
    """A CR2 in inline mode reaches ≈1270 packets/s with one vehicle (issue #23), ±10 %."""
    rig.radio.set_inline_mode(InlineMode.ON)
    _aim(rig, rig.vehicle)
    assert _ping_rate(rig, 1000) == pytest.approx(1274, rel=0.10)


@check("cr2", "second_vehicle")
def check_cr2_inline_rate_to_two_vehicles(rig: Rig) -> None:
    """Two vehicles in inline mode share ≈1370 packets/s (issue #23), ±10 %."""
    assert rig.second_vehicle is not None
    rig.radio.set_inline_mode(InlineMode.ON)
    targets = (rig.vehicle, rig.second_vehicle)
    start = rig.now()
    for i in range(1000):
        assert _aim(rig, targets[i % 2]) == 0
        assert rig.radio.send(b"\xff").ack
    assert 1000 / (rig.now() - start) == pytest.approx(1370, rel=0.10)


# -- errors --------------------------------------------------------------------------------------


@check("unplug")
def check_unplug_raises_radio_unplugged(rig: Rig) -> None:
    """After the dongle leaves the bus every call raises ``RadioUnplugged``; close still works."""
    assert rig.unplug is not None
    _aim(rig, rig.vehicle)
    rig.unplug()
    with pytest.raises(RadioUnplugged):
        rig.radio.send(b"\xff")
    with pytest.raises(RadioUnplugged):
        rig.radio.set_channel(rig.empty_channel)
    rig.radio.close()
    rig.radio.close()
