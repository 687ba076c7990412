"""Port 4 memories and the trajectories the high-level commander flies from them."""

from __future__ import annotations

import struct
from typing import TYPE_CHECKING

import pytest
from cflib.crazyflie.mem import Memory, MemoryElement

from swarmctl import protocol as p
from swarmctl.sim.firmware.memory import one_wire_image
from swarmctl.sim.firmware.param_table import FirmwareBuild
from tests.sim._firmware_host import HostLink, make_vehicle, packet
from tests.sim.test_firmware_cflib import CflibOverSim

if TYPE_CHECKING:
    from swarmctl.sim.swarm import SimSwarm


def _details(link: HostLink, ident: int) -> p.MemoryDetailsReply:
    reply = link.request(p.MemoryDetailsRequest(ident), port=p.Port.MEMORY, channel=0)
    return p.MemoryDetailsReply.decode(reply.data)


def _read(link: HostLink, ident: int, address: int, length: int) -> bytes:
    """The bytes read; a failed read gives its status byte alone."""
    request = struct.pack("<BIB", ident, address, length)
    reply = link.request(packet(p.Port.MEMORY, 1, request), port=p.Port.MEMORY, channel=1)
    assert reply.data[:5] == request[:5]
    status = reply.data[5]
    return bytes(reply.data[6:]) if status == 0 else bytes((status,))


def _write(link: HostLink, ident: int, address: int, data: bytes) -> int:
    request = struct.pack("<BI", ident, address) + data
    reply = link.request(packet(p.Port.MEMORY, 2, request), port=p.Port.MEMORY, channel=2)
    return reply.data[5]


def test_memories_are_listed_read_and_written() -> None:
    _, vehicle = make_vehicle(build=FirmwareBuild(decks=("bcFlow2",)))
    link = HostLink(vehicle)
    count = link.request(p.MemoryCountRequest(), port=p.Port.MEMORY, channel=0)
    assert p.MemoryCountReply.decode(count.data).count == 5
    kinds = [(_details(link, i).memory_type, _details(link, i).size) for i in range(5)]
    assert kinds == [(0x01, 112), (0x10, 24), (0x12, 4096), (0x15, 4096), (0x19, 0x5000_0000)]
    image = b"".join(_read(link, 0, a, 16) for a in range(0, 112, 16))
    assert image == one_wire_image(0xBC, 0x0F, "bcFlow2", "B")
    assert image[0] == 0xEB
    assert b"bcFlow2" in image
    assert _write(link, 1, 0, b"\x1f\x00" * 12) == 0  # LED ring: 12 × RGB565
    assert _read(link, 1, 0, 24) == b"\x1f\x00" * 12
    assert _read(link, 3, 0x100, 4) == bytes((0, 1, 2, 3))  # the tester's pattern
    assert _write(link, 3, 0x10, bytes((0x10, 0x11, 0x99))) == 0
    assert vehicle._read("memTst.errCntW") == 1.0
    assert _read(link, 2, 4090, 10) == bytes((5,))  # past the end: EIO, no data


def _poly4d(pieces: list[tuple[list[float], list[float], list[float], float]]) -> bytes:
    raw = b""
    for x, y, z, duration in pieces:
        axes = [x + [0.0] * (8 - len(x)), y + [0.0] * (8 - len(y)), z + [0.0] * (8 - len(z))]
        raw += struct.pack("<32ff", *axes[0], *axes[1], *axes[2], *([0.0] * 8), duration)
    return raw


def _fly(link: HostLink, swarm: SimSwarm, seconds: float) -> None:
    """Advance ``seconds`` sending the true position as extpos (a mocap system)."""
    end = link.t + seconds
    while link.t < end:
        link.send(p.ExternalPosition(*(float(v) for v in swarm.position[0])))


@pytest.mark.parametrize(("reverse", "scale"), [(False, 1.0), (True, 1.0), (False, 2.0)])
def test_a_poly4d_trajectory_flies_relative_reversed_and_scaled(
    reverse: bool, scale: float
) -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle, step=0.01)
    # 0.5 m up in 2 s, then 0.5 m along x in 2 s (linear pieces)
    raw = _poly4d([([0.0], [0.0], [0.0, 0.25], 2.0), ([0.0, 0.25], [0.0], [0.5], 2.0)])
    for offset in range(0, len(raw), 24):
        assert _write(link, 1, offset, raw[offset : offset + 24]) == 0  # no decks: id 1
    define = p.HlDefineTrajectory(3, 0, 2).encode()
    assert (
        link.request(packet(p.Port.HIGH_LEVEL, 0, define), port=p.Port.HIGH_LEVEL, channel=0).data[
            3
        ]
        == 0
    )
    takeoff = p.HlTakeoff(height=0.5, duration=1.5, use_current_yaw=True).encode()
    link.request(packet(p.Port.HIGH_LEVEL, 0, takeoff), port=p.Port.HIGH_LEVEL, channel=0)
    _fly(link, swarm, 3.0)
    start = p.HlStartTrajectory(3, scale, relative_position=True, reversed=reverse).encode()
    reply = link.request(packet(p.Port.HIGH_LEVEL, 0, start), port=p.Port.HIGH_LEVEL, channel=0)
    assert reply.data[3] == 0
    _fly(link, swarm, 4.0 * scale + 1.5)
    x, _, z = (float(v) for v in swarm.position[0])
    # relative: it starts at the hover point (0, 0, 0.5); forward it climbs 0.5 m and moves
    # 0.5 m along x; reversed it runs end to start: 0.5 m back along x and down to the floor
    expected = (-0.5, 0.0) if reverse else (0.5, 1.0)
    assert x == pytest.approx(expected[0], abs=0.08)
    assert z == pytest.approx(expected[1], abs=0.1)


def test_a_compressed_trajectory_flies_forwards_at_time_scale_one() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle, step=0.01)
    # start (0, 0, 0), yaw 0; one 2 s piece: x linear to 400 mm; then the end marker
    raw = struct.pack("<4h", 0, 0, 0, 0) + struct.pack("<BHh", 0x01, 2000, 400)
    raw += struct.pack("<BH", 0, 0)
    assert _write(link, 1, 100, raw) == 0
    define = p.HlDefineTrajectory(2, 100, 1, trajectory_type=1).encode()
    link.request(packet(p.Port.HIGH_LEVEL, 0, define), port=p.Port.HIGH_LEVEL, channel=0)
    takeoff = p.HlTakeoff(height=0.5, duration=1.5, use_current_yaw=True).encode()
    link.request(packet(p.Port.HIGH_LEVEL, 0, takeoff), port=p.Port.HIGH_LEVEL, channel=0)
    _fly(link, swarm, 3.0)
    for refused in (
        p.HlStartTrajectory(2, 2.0, relative_position=True),
        p.HlStartTrajectory(2, 1.0, relative_position=True, reversed=True),
        p.HlStartTrajectory(7),
    ):
        answer = link.request(
            packet(p.Port.HIGH_LEVEL, 0, refused.encode()), port=p.Port.HIGH_LEVEL, channel=0
        )
        assert answer.data[3] == p.Errno.ENOEXEC
    start = p.HlStartTrajectory(2, 1.0, relative_position=True).encode()
    reply = link.request(packet(p.Port.HIGH_LEVEL, 0, start), port=p.Port.HIGH_LEVEL, channel=0)
    assert reply.data[3] == 0
    _fly(link, swarm, 3.5)
    assert swarm.position[0] == pytest.approx((0.4, 0.0, 0.5), abs=0.08)


def test_the_deck_memory_lists_one_empty_record_pair_per_deck_without_a_memory() -> None:
    _, vehicle = make_vehicle(build=FirmwareBuild(decks=("bcFlow2", "bcLedRing")))
    link = HostLink(vehicle)
    deck_memory = 5  # two 1-wire memories, LED ring, trajectory, tester, then this one
    assert _details(link, deck_memory).memory_type == 0x19
    info = b"".join(_read(link, deck_memory, a, 24) for a in range(0, 1 + 2 * 64 + 7, 24))
    assert info[0] == 3  # the info-section version cflib supports
    assert info[1:] == bytes(len(info) - 1)  # neither deck has a memory definition
    assert _read(link, deck_memory, 0x1000_0000, 8) == bytes((5,))  # a deck section: EIO
    assert _write(link, deck_memory, 0x1000, b"\x01") == 0  # the command area takes it


def test_cflib_finds_the_deck_memory_and_reads_the_deck_names_from_1_wire() -> None:
    _, vehicle = make_vehicle(build=FirmwareBuild(decks=("bcFlow2",)))
    memory = Memory(CflibOverSim(vehicle))
    refreshed: list[bool] = []
    memory.refresh(lambda: refreshed.append(True))
    assert refreshed == [True]
    (manager,) = memory.get_mems(MemoryElement.TYPE_DECK_MEMORY)
    found: list[object] = []
    manager.query_decks(found.append, found.append)
    assert found == [{}]  # a Flow deck v2 has no deck memory, on hardware too
    (one_wire,) = memory.get_mems(MemoryElement.TYPE_1W)
    elements: list[dict[str, str]] = []
    one_wire.update(lambda element: elements.append(dict(element.elements)))
    assert elements == [{"Board name": "bcFlow2", "Board revision": "B"}]  # "Decks found"
