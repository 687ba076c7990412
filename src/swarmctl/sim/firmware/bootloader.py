"""The Crazyflie 2.x bootloaders as the radio sees them: where they listen, what they answer.

After ``F3 FE F0 00`` (reset into the bootloader) the nRF51 restarts into its bootloader, which
listens on channel 0 at 2 Mbit/s on address ``B1`` + the low four bytes of the chip address the
reset-init reply carried; cflib's ``Cloader`` reads that reply and opens exactly this URI (with
safelink off). Every bootloader packet has the header ``FF`` and starts ``[target, command]``,
target ``FF`` the STM32 and ``FE`` the nRF51 (the nRF forwards STM32 commands over syslink; here
both are answered in one place):

- ``10`` get info: page size, buffer pages, flash pages, first application page, the 12-byte
  CPU id, the protocol version (``10`` = Crazyflie 2.x) and the bootloader version;
- ``12`` get mapping (STM32): the flash sectors, as (count, pages) pairs;
- ``FE FF`` reset init and ``FE F0 01`` reset into the firmware, as in the firmware's nRF;
- ``18`` write flash is *refused*: the answer says "not written" with error code
  :data:`FLASH_REFUSED` — flashing is not simulated; ``14`` load buffer is taken and dropped
  (the real bootloader does not answer it either).

Pure: the answers are bytes, nothing is timed here.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from swarmctl.model import DataRate

__all__ = [
    "BOOTLOADER_CHANNEL",
    "BOOTLOADER_DATARATE",
    "BOOTLOADER_HEADER",
    "FLASH_REFUSED",
    "NRF51",
    "STM32",
    "BootTarget",
    "bootloader_address",
    "bootloader_answer",
]

BOOTLOADER_CHANNEL = 0
BOOTLOADER_DATARATE = DataRate.RATE_2M
#: Header of every bootloader packet, both ways (port 15, channel 3, both link bits set).
BOOTLOADER_HEADER = 0xFF
STM32, NRF51 = 0xFF, 0xFE
#: Error code of a refused flash write (the bootloader's ``18`` answer: ``done=0, error``).
FLASH_REFUSED = 0x05
#: The Crazyflie 2.x bootloader protocol version.
PROTOCOL_VERSION = 0x10

_GET_INFO, _GET_MAPPING, _LOAD_BUFFER, _WRITE_FLASH = 0x10, 0x12, 0x14, 0x18
_RESET_INIT, _RESET = 0xFF, 0xF0
_NULL_CLASS = 0xF3
_INFO = struct.Struct("<BBHHHH12sBHBB")
_WRITE_ANSWER = struct.Struct("<BBBB")
#: STM32F405 sectors in 1 KiB pages: 4 × 16, 1 × 64, 7 × 128 (the 1 MiB flash).
_STM32_MAPPING = bytes((4, 16, 1, 64, 7, 128))


@dataclass(frozen=True, slots=True)
class BootTarget:
    """What one bootloader reports about its chip's flash."""

    page_size: int
    buffer_pages: int
    flash_pages: int
    start_page: int
    version: tuple[int, int, int]


#: The two chips of a Crazyflie 2.1: the STM32F405 (1 MiB, the bootloader in the first 16 KiB)
#: and the nRF51822 (256 KiB; softdevice and bootloader around the application).
TARGETS = {
    STM32: BootTarget(page_size=1024, buffer_pages=10, flash_pages=1024, start_page=16,
                      version=(2025, 1, 0)),
    NRF51: BootTarget(page_size=1024, buffer_pages=10, flash_pages=232, start_page=88,
                      version=(2025, 1, 0)),
}  # fmt: skip


def bootloader_address(chip_address: bytes) -> int:
    """The radio address the bootloader listens on: ``B1`` + the chip address's low 4 bytes.

    ``chip_address`` is the little-endian 6-byte address of the reset-init reply.
    """
    return (0xB1 << 32) | int.from_bytes(chip_address[:4], "little")


def _info(target: int, cpu_id: bytes) -> bytes:
    spec = TARGETS[target]
    major, minor, patch = spec.version
    return bytes((BOOTLOADER_HEADER,)) + _INFO.pack(
        target, _GET_INFO, spec.page_size, spec.buffer_pages, spec.flash_pages,
        spec.start_page, cpu_id[:12].ljust(12, b"\0"), PROTOCOL_VERSION, major, minor, patch,
    )  # fmt: skip


@dataclass(frozen=True, slots=True)
class BootloaderAnswer:
    """The bootloader's reaction to one packet: a downlink reply and/or a reboot."""

    reply: bytes | None = None
    to_firmware: bool = False
    flash_refused: bool = False


def bootloader_answer(packet: bytes, chip_address: bytes, cpu_id: bytes) -> BootloaderAnswer:
    """What the bootloader does with one delivered packet (see the module docstring)."""
    # The header is matched as the nRF matches it, by class (``h & F3 == F3``): cflib sends
    # ``FF``, a safelink host would stamp its link bits into it.
    if len(packet) < 3 or packet[0] & _NULL_CLASS != _NULL_CLASS or packet[1] not in TARGETS:
        return BootloaderAnswer()
    target, command = packet[1], packet[2]
    if command == _GET_INFO:
        return BootloaderAnswer(reply=_info(target, cpu_id))
    if command == _GET_MAPPING and target == STM32:
        return BootloaderAnswer(reply=bytes((BOOTLOADER_HEADER, target, command)) + _STM32_MAPPING)
    if command == _WRITE_FLASH:
        refusal = _WRITE_ANSWER.pack(target, command, 0, FLASH_REFUSED)
        return BootloaderAnswer(reply=bytes((BOOTLOADER_HEADER,)) + refusal, flash_refused=True)
    if target == NRF51 and command == _RESET_INIT:
        return BootloaderAnswer(reply=bytes((BOOTLOADER_HEADER, target, command)) + chip_address)
    if target == NRF51 and command == _RESET and len(packet) == 4 and packet[3]:
        return BootloaderAnswer(to_firmware=True)
    return BootloaderAnswer()  # load buffer, read flash, anything else: no answer
