"""Put a trajectory into a vehicle's trajectory memory and define it (onboard mode).

The plan — which bytes go where, and the ``define_trajectory`` command — is pure
(``flight.trajectory_memory.plan_upload``); this is the IO: find the trajectory memory's id
among the vehicle's memories (port 4 channel 0, crtp.md §3), write each chunk and check the
vehicle's status for it (port 4 channel 2), then send ``define_trajectory`` and check its
errno (port 8, crtp.md §6). Every step is a request with a reply, so a finished upload is one
the vehicle confirmed byte for byte.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError, ProtocolError, SwarmctlError
from swarmctl.flight.trajectory_memory import TRAJECTORY_MEMORY_TYPE
from swarmctl.protocol import (
    CrtpPacket,
    Errno,
    HighLevelReply,
    MemoryChannel,
    MemoryCountReply,
    MemoryCountRequest,
    MemoryDetailsReply,
    MemoryDetailsRequest,
    Port,
    to_packet,
)
from swarmctl.radio.streams import reply_to

if TYPE_CHECKING:
    from swarmctl.flight.trajectory_memory import TrajectoryUpload
    from swarmctl.vehicle.connect import Vehicle

__all__ = [
    "REQUEST_RETRIES",
    "REQUEST_TIMEOUT_S",
    "WRITE_WINDOW",
    "trajectory_memory_id",
    "upload_trajectory",
]

#: Each request waits this long for its reply before it is sent again: in onboard mode the
#: mocap broadcasts take most of a dongle's air time, and a reply comes only with a poll.
REQUEST_TIMEOUT_S = 0.5
REQUEST_RETRIES = 8
#: Memory writes in flight at once per vehicle.
WRITE_WINDOW = 4


async def trajectory_memory_id(vehicle: Vehicle) -> int:
    """The id of the vehicle's trajectory memory (memory type 0x12).

    Raises:
        ProtocolError: when it lists none, or answers something else.
        RadioTimeout, LinkLost: from the link.
    """
    link = vehicle.link
    count_request = MemoryCountRequest().encode()
    try:
        reply = await link.request(
            to_packet(MemoryCountRequest()),
            reply_to(Port.MEMORY, MemoryChannel.INFO, count_request),
            timeout=REQUEST_TIMEOUT_S,
            retries=REQUEST_RETRIES,
        )
        count = MemoryCountReply.decode(reply.data).count
        for ident in range(count):
            request = MemoryDetailsRequest(ident)
            reply = await link.request(
                to_packet(request),
                reply_to(Port.MEMORY, MemoryChannel.INFO, request.encode()),
                timeout=REQUEST_TIMEOUT_S,
                retries=REQUEST_RETRIES,
            )
            if MemoryDetailsReply.decode(reply.data).memory_type == TRAJECTORY_MEMORY_TYPE:
                return ident
    except DecodeError as exc:
        raise ProtocolError(f"{vehicle.name}: memory list: {exc}") from exc
    raise ProtocolError(f"{vehicle.name}: no trajectory memory among its {count} memories")


async def upload_trajectory(vehicle: Vehicle, upload: TrajectoryUpload) -> None:
    """Write ``upload`` into the trajectory memory, then define it; each step confirmed.

    Raises:
        ProtocolError: when the vehicle refuses a write or the definition.
        RadioTimeout, LinkLost: from the link.
    """
    link = vehicle.link
    memory_id = await trajectory_memory_id(vehicle)
    pending = iter(upload.writes)

    async def writer() -> None:
        # Several writes in flight: each one's ack can bring back the reply of the one before
        # (downlink rides on acks, crtp.md §2.4), instead of waiting for a poll each.
        for write in pending:
            payload = write.encode(memory_id)
            reply = await link.request(
                CrtpPacket(Port.MEMORY, MemoryChannel.WRITE, payload),
                reply_to(Port.MEMORY, MemoryChannel.WRITE, payload[:5]),
                timeout=REQUEST_TIMEOUT_S,
                retries=REQUEST_RETRIES,
            )
            if not write.reply_ok(memory_id, reply.data):
                raise ProtocolError(
                    f"{vehicle.name}: trajectory memory write at {write.address} refused "
                    f"({reply.data.hex()})"
                )

    try:
        async with asyncio.TaskGroup() as group:
            for _ in range(min(WRITE_WINDOW, len(upload.writes))):
                group.create_task(writer())
    except* SwarmctlError as failed:
        raise failed.exceptions[0] from None
    define = upload.define.encode()
    reply = await link.request(to_packet(upload.define), reply_to(Port.HIGH_LEVEL, 0, define[:3]))
    try:
        errno = HighLevelReply.decode(reply.data).errno
    except DecodeError as exc:
        raise ProtocolError(f"{vehicle.name}: define trajectory: {exc}") from exc
    if errno != Errno.OK:
        raise ProtocolError(f"{vehicle.name}: define trajectory refused: errno {errno}")
