"""The memory subsystem, port 4: the memories a Crazyflie 2.1 lists, read and written in place.

Channel 0 answers the count (``01`` → ``01 n``) and each memory's details (``02 id`` →
``02 id type size:u32 serial[8]``); channel 1 reads (``id addr:u32 len`` → ``id addr:u32
status data``, at most 24 bytes), channel 2 writes (``id addr:u32 data`` → ``id addr:u32
status``); an access outside a memory answers status EIO with no data (crtp_mem.c). The
memories, in id order:

- one 1-wire memory (type 1) per fitted deck, 112 bytes as the deck's EEPROM holds them:
  header ``EB``, used pins u32, vendor, product, CRC; then version 0, length, the elements
  (1 = board name, 2 = revision) and their CRC — each CRC the low byte of the CRC-32;
- the LED-ring driver memory (type 0x10): 12 LEDs × RGB565, read back as written;
- the trajectory memory (type 0x12, 4096 bytes) the high-level commander reads trajectories
  from (``firmware.trajectory``);
- the memory tester (type 0x15, 4096 bytes): byte ``a`` reads ``a & 0xFF``; a written byte
  that differs counts as an error in ``memTst.errCntW`` until ``memTst.resetW`` clears it;
- the deck memory (type 0x19, deck_memory.c), always there: 0x10000000 bytes per section, five
  sections (the info section, two per deck slot). The info section reads version 3, then two
  32-byte records per detected deck, zero (not valid) for a deck whose driver has no memory
  definition — the Flow deck v2 and the LED ring have none, so cflib's ``query_decks`` finds
  nothing on them, as on hardware — and zeros past the last deck. Writes to the info section
  (its command area) succeed and do nothing; the deck sections answer EIO, as a deck without
  a memory does.

Pure.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field

from swarmctl.protocol import (
    CrtpPacket,
    MemoryCountReply,
    MemoryCountRequest,
    MemoryDetailsReply,
    MemoryDetailsRequest,
    Port,
)
from swarmctl.sim.firmware.stats import IgnoreReason, Outcome

__all__ = ["DECK_IDENTITIES", "MemoryService", "one_wire_image"]

TYPE_ONE_WIRE, TYPE_LED, TYPE_TRAJECTORY, TYPE_TESTER = 0x01, 0x10, 0x12, 0x15
TYPE_DECK_MEMORY = 0x19
DECK_SECTION_SIZE = 0x1000_0000
DECK_SLOTS = 4
DECK_INFO_VERSION = 3
DECK_INFO_RECORD = 0x20
TRAJECTORY_SIZE = 4096
TESTER_SIZE = 4096
LED_SIZE = 12 * 2
ONE_WIRE_SIZE = 112
MAX_READ = 24
EIO = 5
_ACCESS = struct.Struct("<BI")

#: Deck parameter name → (vendor id, product id, board name, revision) in its 1-wire EEPROM.
DECK_IDENTITIES = {
    "bcFlow2": (0xBC, 0x0F, "bcFlow2", "B"),
    "bcLedRing": (0xBC, 0x01, "bcLedRing", "C"),
}


def _crc8(data: bytes) -> int:
    return zlib.crc32(data) & 0xFF


def one_wire_image(vendor: int, product: int, name: str, revision: str) -> bytes:
    """A deck's 112-byte 1-wire EEPROM image (module docstring)."""
    header = struct.pack("<BIBB", 0xEB, 0, vendor, product)
    header += bytes((_crc8(header),))
    elements = b""
    for key, text in ((1, name), (2, revision)):
        raw = text.encode("ascii")
        elements += bytes((key, len(raw))) + raw
    block = bytes((0x00, len(elements))) + elements
    block += bytes((_crc8(block),))
    return (header + block).ljust(ONE_WIRE_SIZE, b"\xff")


@dataclass(slots=True)
class _Memory:
    kind: int
    data: bytearray
    serial: bytes = b"\x00" * 8
    tester: bool = False
    read_only: bool = False
    write_errors: list[int] = field(default_factory=lambda: [0])

    @property
    def size(self) -> int:
        """The size the memory's details announce."""
        return len(self.data)

    def read(self, address: int, length: int) -> bytes | None:
        if address < 0 or length > MAX_READ or address + length > len(self.data):
            return None
        if self.tester:
            return bytes((address + i) & 0xFF for i in range(length))
        return bytes(self.data[address : address + length])

    def write(self, address: int, payload: bytes) -> bool:
        if self.read_only or address < 0 or address + len(payload) > len(self.data):
            return False
        if self.tester:
            bad = sum(byte != (address + i) & 0xFF for i, byte in enumerate(payload))
            self.write_errors[0] += bad
            return True
        self.data[address : address + len(payload)] = payload
        return True


@dataclass(frozen=True, slots=True)
class _DeckMemory:
    """The deck memory of ``decks`` detected decks, none with a memory definition."""

    decks: int
    kind: int = TYPE_DECK_MEMORY
    serial: bytes = b"\x00" * 8
    size: int = DECK_SECTION_SIZE * (DECK_SLOTS + 1)

    def read(self, address: int, length: int) -> bytes | None:
        if address < 0 or length > MAX_READ or address + length > DECK_SECTION_SIZE:
            return None  # a deck section: no memory definition behind it
        info = bytes((DECK_INFO_VERSION,)) + bytes(2 * DECK_INFO_RECORD * self.decks)
        return info[address : address + length].ljust(length, b"\x00")

    def write(self, address: int, payload: bytes) -> bool:
        return address >= 0 and address + len(payload) <= DECK_SECTION_SIZE


class MemoryService:
    """Port 4 of one simulated firmware (module docstring); ``decks`` are the fitted decks."""

    def __init__(self, decks: tuple[str, ...], chip_id: int) -> None:
        self._memories: list[_Memory | _DeckMemory] = []
        for n, deck in enumerate(decks):
            identity = DECK_IDENTITIES.get(deck)
            if identity is not None:
                image = bytearray(one_wire_image(*identity))
                serial = struct.pack("<BHI", 0x2D, n, chip_id & 0xFFFF_FFFF) + b"\x00"
                self._memories.append(_Memory(TYPE_ONE_WIRE, image, serial, read_only=True))
        self._led = _Memory(TYPE_LED, bytearray(LED_SIZE))
        self._trajectory = _Memory(TYPE_TRAJECTORY, bytearray(TRAJECTORY_SIZE))
        self._tester = _Memory(TYPE_TESTER, bytearray(TESTER_SIZE), tester=True)
        self._memories += [self._led, self._trajectory, self._tester, _DeckMemory(len(decks))]

    @property
    def trajectory(self) -> bytes:
        """The trajectory memory's bytes."""
        return bytes(self._trajectory.data)

    @property
    def led_colors(self) -> bytes:
        """The LED-ring memory: 12 × RGB565, little-endian."""
        return bytes(self._led.data)

    @property
    def tester_write_errors(self) -> int:
        """Bytes written to the memory tester that were not the pattern (memTst.errCntW)."""
        return self._tester.write_errors[0]

    def reset_tester(self) -> None:
        """memTst.resetW: clear the write-error count."""
        self._tester.write_errors[0] = 0

    def reset(self) -> None:
        """Boot: RAM memories are cleared; the decks' EEPROMs keep their contents."""
        self._led.data[:] = bytes(LED_SIZE)
        self._trajectory.data[:] = bytes(TRAJECTORY_SIZE)
        self.reset_tester()

    def handle(self, channel: int, data: bytes) -> Outcome:
        """Answer one port 4 packet.

        Raises:
            DecodeError: for a malformed info request.
        """
        if channel == 0:
            if data == MemoryCountRequest().encode():
                return Outcome.answer(MemoryCountReply(len(self._memories)))
            request = MemoryDetailsRequest.decode(data)
            if request.memory_id >= len(self._memories):
                return Outcome.ignore(IgnoreReason.MALFORMED)
            memory = self._memories[request.memory_id]
            reply = MemoryDetailsReply(request.memory_id, memory.kind, memory.size, memory.serial)
            return Outcome.answer(reply)
        if channel not in (1, 2) or len(data) < _ACCESS.size + (channel == 1):
            return Outcome.ignore(IgnoreReason.MALFORMED)
        ident, address = _ACCESS.unpack(data[: _ACCESS.size])
        if ident >= len(self._memories):
            return Outcome.ignore(IgnoreReason.MALFORMED)
        memory = self._memories[ident]
        head = data[: _ACCESS.size]
        if channel == 1:
            read = memory.read(address, data[_ACCESS.size])
            body = head + (bytes((EIO,)) if read is None else b"\x00" + read)
        else:
            ok = memory.write(address, bytes(data[_ACCESS.size :]))
            body = head + bytes((0 if ok else EIO,))
        return Outcome.of(CrtpPacket(Port.MEMORY, channel, body, up=False, down=False))
