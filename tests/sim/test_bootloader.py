"""The simulated bootloader: its pipe, its answers, the refused flash write, the way back."""

from __future__ import annotations

import struct
from typing import TYPE_CHECKING

from swarmctl.model import DataRate
from swarmctl.sim.firmware.bootloader import FLASH_REFUSED, NRF51, STM32, bootloader_address
from swarmctl.sim.firmware.nrf import NrfAction
from tests.sim._firmware_host import PIPE, make_vehicle

if TYPE_CHECKING:
    from swarmctl.sim.firmware.crazyflie import SimCrazyflie


def _into_bootloader() -> SimCrazyflie:
    _, vehicle = make_vehicle()
    vehicle.on_unicast(b"\xf3\xfe\xf0\x00", 0.01)
    return vehicle


def test_reset_into_the_bootloader_moves_the_radio_to_channel_0_at_the_b1_address() -> None:
    vehicle = _into_bootloader()
    chip = PIPE.address.to_bytes(6, "little")
    assert vehicle.pipe.channel == 0
    assert vehicle.pipe.datarate is DataRate.RATE_2M
    assert vehicle.pipe.address == bootloader_address(chip)
    assert f"{vehicle.pipe.address:010X}" == "B1" + f"{PIPE.address:010X}"[2:]


def test_the_bootloader_answers_info_and_mapping_and_ignores_the_safelink_handshake() -> None:
    vehicle = _into_bootloader()
    assert vehicle.on_unicast(b"\xff\x05\x01", 0.02) == b""  # no echo: cflib keeps safelink off
    vehicle.on_unicast(bytes((0xFF, STM32, 0x10)), 0.03)
    info = vehicle.on_unicast(b"\xff", 0.04)
    assert info is not None
    assert info[:3] == bytes((0xFF, STM32, 0x10))
    page_size, buffers, pages, start = struct.unpack("<HHHH", info[3:11])
    assert (page_size, pages, start) == (1024, 1024, 16)
    assert buffers > 0
    assert info[23] == 0x10  # protocol version: Crazyflie 2.x
    vehicle.on_unicast(bytes((0xFF, STM32, 0x12)), 0.05)
    mapping = vehicle.on_unicast(b"\xff", 0.06)
    assert mapping == bytes((0xFF, STM32, 0x12, 4, 16, 1, 64, 7, 128))


def test_a_flash_write_is_refused_with_its_error_code_and_counted() -> None:
    vehicle = _into_bootloader()
    vehicle.on_unicast(struct.pack("<BBBHHH", 0xFF, STM32, 0x18, 0, 16, 1), 0.02)
    answer = vehicle.on_unicast(b"\xff", 0.03)
    assert answer == bytes((0xFF, STM32, 0x18, 0, FLASH_REFUSED))
    assert vehicle.statistics().side_channel >= 1


def test_reset_to_firmware_from_the_bootloader_reboots_on_the_configured_pipe() -> None:
    vehicle = _into_bootloader()
    vehicle.on_unicast(bytes((0xFF, NRF51, 0xFF)), 0.02)
    reply = vehicle.on_unicast(b"\xff", 0.03)
    assert reply is not None
    assert reply[:3] == bytes((0xFF, NRF51, 0xFF))
    reboots = vehicle.statistics().reboots
    vehicle.on_unicast(bytes((0xFF, NRF51, 0xF0, 0x01)), 0.04)
    assert vehicle.pipe == PIPE
    assert vehicle.statistics().reboots == reboots + 1
    assert NrfAction.REBOOT_FIRMWARE.value == "reboot into the firmware"
