"""How the driver turns USB failures and misuse into the swarmctl error tree."""

from __future__ import annotations

import errno

import pytest
import usb.core

from swarmctl.errors import (
    EncodeError,
    RadioBusy,
    RadioError,
    RadioNotFound,
    RadioPermissionError,
    RadioTimeout,
    RadioUnplugged,
)
from swarmctl.model import DataRate
from swarmctl.protocol.crazyradio import RadioModel
from swarmctl.radio.crazyradio import UDEV_RULE, Crazyradio, find_crazyradios
from swarmctl.radio.crazyradio._usb import translated
from swarmctl.sim.usb.backend import SimDongleSpec
from tests.radio.helpers import sim_bus


@pytest.mark.parametrize(
    ("error", "expected"),
    [
        (usb.core.USBTimeoutError("Operation timed out", -7, errno.ETIMEDOUT), RadioTimeout),
        (usb.core.USBError("No such device", -4, errno.ENODEV), RadioUnplugged),
        (usb.core.USBError("Resource busy", -6, errno.EBUSY), RadioBusy),
        (usb.core.USBError("Access denied", -3, errno.EACCES), RadioPermissionError),
        (usb.core.USBError("Pipe error", -9, errno.EPIPE), RadioError),
        (usb.core.USBError("Overflow", -8, errno.EOVERFLOW), RadioError),
    ],
)
def test_usb_errors_map_by_errno(error: usb.core.USBError, expected: type[RadioError]) -> None:
    with pytest.raises(expected) as caught, translated("doing it"):
        raise error
    assert type(caught.value) is expected
    assert caught.value.__cause__ is error


def test_a_pipe_error_is_an_unplug_when_the_dongle_is_gone() -> None:
    error = usb.core.USBError("Pipe error", -9, errno.EPIPE)
    with pytest.raises(RadioUnplugged), translated("sending", present=lambda: False):
        raise error


def test_no_backend_is_not_found() -> None:
    with pytest.raises(RadioNotFound), translated("looking"):
        raise usb.core.NoBackendError("No backend available")


def test_a_second_program_gets_radio_busy() -> None:
    bus = sim_bus()
    first = bus.open()
    with pytest.raises(RadioBusy):
        bus.open()
    first.close()
    bus.open().close()


def test_missing_permission_names_the_udev_rule() -> None:
    bus = sim_bus(SimDongleSpec(permission_denied=True))
    (info,) = find_crazyradios(bus.backend)
    assert info.serial is None  # the strings cannot be read either
    with pytest.raises(RadioPermissionError) as caught:
        bus.open()
    assert UDEV_RULE in str(caught.value)
    assert "/etc/udev/rules.d/99-crazyradio.rules" in str(caught.value)
    assert isinstance(caught.value, PermissionError)


def test_a_stalled_request_is_a_radio_error_not_an_unplug() -> None:
    radio = sim_bus(RadioModel.PA).open()
    # A PA mistaken for a CR2 sends a request its firmware does not know: the dongle stalls.
    radio.info = type(radio.info)(0, "x", radio.info.version, RadioModel.CR2, 1, 2)
    with pytest.raises(RadioError, match="stall") as caught:
        radio.set_packet_loss_simulation(10, 10)  # the PA does not know request 0x30
    assert not isinstance(caught.value, RadioUnplugged)


def test_pa_refuses_cr2_only_features() -> None:
    radio = sim_bus().open()
    with pytest.raises(RadioError, match="no inline mode"):
        radio.set_inline_mode(1)  # type: ignore[arg-type]
    with pytest.raises(RadioError, match="no loss simulation"):
        radio.set_packet_loss_simulation(10, 0)


def test_bad_arguments() -> None:
    bus = sim_bus()
    radio = bus.open()
    with pytest.raises(EncodeError):
        radio.send(b"")
    with pytest.raises(EncodeError):
        radio.send(bytes(33))
    with pytest.raises(EncodeError):
        radio.send_no_ack(bytes(33))  # an odd long no-ack OUT cannot be split in two
    with pytest.raises(EncodeError):
        radio.set_channel(126)
    with pytest.raises(EncodeError):
        radio.set_arc(16)
    with pytest.raises(EncodeError):
        radio.configure(80, DataRate.RATE_2M, 1 << 40)
    with pytest.raises(ValueError, match="not both"):
        Crazyradio.open(index=0, serial="CAFE000000", backend=bus.backend)


def test_a_closed_radio_says_so() -> None:
    radio = sim_bus().open()
    radio.close()
    radio.close()
    with pytest.raises(RadioError, match="closed"):
        radio.send(b"\xff")


def test_open_by_serial() -> None:
    bus = sim_bus(RadioModel.PA, SimDongleSpec(model=RadioModel.CR2, serial="E7E7E7E7E7CC"))
    with Crazyradio.open(serial="E7E7E7E7E7CC", backend=bus.backend) as radio:
        assert (radio.info.index, radio.model) == (1, RadioModel.CR2)
    with pytest.raises(RadioNotFound, match="CAFE000000, E7E7E7E7E7CC"):
        Crazyradio.open(serial="nope", backend=bus.backend)
