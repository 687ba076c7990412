"""An uploaded trajectory lands in the simulated trajectory memory as the sim firmware reads it."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from swarmctl import protocol as p
from swarmctl.flight.trajectory import Trajectory
from swarmctl.flight.trajectory_memory import PIECE_BYTES, plan_upload
from swarmctl.sim.firmware.memory import TYPE_TRAJECTORY, MemoryService
from swarmctl.sim.firmware.trajectory import parse_poly4d
from tests.flight.test_trajectory_memory import FLOAT32_TRAJECTORIES


def _reply(memory: MemoryService, channel: int, data: bytes) -> bytes:
    (packet,) = memory.handle(channel, data).replies
    return bytes(packet.data)


def _trajectory_memory_id(memory: MemoryService) -> int:
    count = p.MemoryCountReply.decode(_reply(memory, 0, p.MemoryCountRequest().encode())).count
    for ident in range(count):
        details = p.MemoryDetailsReply.decode(
            _reply(memory, 0, p.MemoryDetailsRequest(ident).encode())
        )
        if details.memory_type == TYPE_TRAJECTORY:
            return ident
    raise AssertionError("no trajectory memory listed")


@settings(max_examples=30, deadline=None)
@given(FLOAT32_TRAJECTORIES, st.integers(0, 9), st.integers(0, 3).map(lambda k: 132 * k))
def test_the_writes_store_the_trajectory_the_sim_decodes(
    trajectory: Trajectory, ident: int, offset: int
) -> None:
    trajectory = Trajectory(trajectory.pieces[: (4096 - offset) // PIECE_BYTES])
    upload = plan_upload(trajectory, ident, offset=offset)
    memory = MemoryService(("bcFlow2",), chip_id=7)  # a deck memory first: the id is not 0
    memory_id = _trajectory_memory_id(memory)
    assert memory_id == 2
    for write in upload.writes:
        assert write.reply_ok(memory_id, _reply(memory, 2, write.encode(memory_id)))
    stored = parse_poly4d(memory.trajectory, offset, upload.define.n_pieces)
    assert stored == trajectory == upload.flown
