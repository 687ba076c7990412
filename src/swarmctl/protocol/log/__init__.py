"""The log subsystem, port 5 (crtp.md §7): block data (ch 2) and block control (ch 1).

``_data`` holds what a block carries — the fetch types, ``LogBlockLayout`` with the firmware's
26-byte limit, ``LogData`` — and ``_control`` the create/append/start/stop/delete/reset records
and their ``[cmd, block id, errno]`` reply. The log TOC lives in :mod:`swarmctl.protocol.toc`,
shared with the param subsystem.
"""

from __future__ import annotations

from swarmctl.protocol.log._control import (
    ENTRIES_PER_PACKET,
    AppendBlock,
    CreateBlock,
    DeleteBlock,
    LogControlReply,
    LogControlRequest,
    ResetLog,
    StartBlock,
    StartBlockV2,
    StopBlock,
    block_packets,
    decode_log_control_request,
)
from swarmctl.protocol.log._data import (
    LOG_TIMESTAMP_MODULO,
    LogBlockEntry,
    LogBlockLayout,
    LogData,
    LogType,
    LogValue,
    layout_errno,
)

__all__ = [
    "ENTRIES_PER_PACKET",
    "LOG_TIMESTAMP_MODULO",
    "AppendBlock",
    "CreateBlock",
    "DeleteBlock",
    "LogBlockEntry",
    "LogBlockLayout",
    "LogControlReply",
    "LogControlRequest",
    "LogData",
    "LogType",
    "LogValue",
    "ResetLog",
    "StartBlock",
    "StartBlockV2",
    "StopBlock",
    "block_packets",
    "decode_log_control_request",
    "layout_errno",
]
