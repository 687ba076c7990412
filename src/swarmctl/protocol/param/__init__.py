"""The param subsystem, port 2 (crtp.md §8): typed read/write by id (ch 1-2) and misc (ch 3).

``_values`` holds the param types and the read/write records, which keep values as raw bytes
(``ParamType.pack``/``unpack`` give them meaning, so no record needs the TOC); ``_misc`` the
set-by-name, value-updated and persistence records of the misc channel. The param TOC lives in
:mod:`swarmctl.protocol.toc`, shared with the log subsystem.
"""

from __future__ import annotations

from swarmctl.protocol.param._misc import (
    ID_COMMANDS,
    ParamMiscReply,
    ParamMiscRequest,
    SetByNameReply,
    SetByNameRequest,
    ValueUpdated,
    decode_param_misc_reply,
    decode_param_misc_request,
)
from swarmctl.protocol.param._values import (
    ParamReadReply,
    ParamReadRequest,
    ParamType,
    ParamTypeByte,
    ParamValue,
    ParamWrite,
)

__all__ = [
    "ID_COMMANDS",
    "ParamMiscReply",
    "ParamMiscRequest",
    "ParamReadReply",
    "ParamReadRequest",
    "ParamType",
    "ParamTypeByte",
    "ParamValue",
    "ParamWrite",
    "SetByNameReply",
    "SetByNameRequest",
    "ValueUpdated",
    "decode_param_misc_reply",
    "decode_param_misc_request",
]
