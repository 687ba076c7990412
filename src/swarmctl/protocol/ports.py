"""CRTP ports, channels, command ids and size limits, spelled as the firmware spells them.

Every number here is a wire constant; the comment on each group names the crtp.md section it
comes from, so a reader can check a value against the reference without reading any codec.
"""

from __future__ import annotations

import enum

__all__ = [
    "CRTP_PROTOCOL_VERSION",
    "LOG_MAX_BLOCKS",
    "LOG_MAX_OPS",
    "LOG_MAX_VALUES",
    "MAX_DATA",
    "PACKED_POSE_MAX_ITEMS",
    "PACKED_POSITION_MAX_ITEMS",
    "SETPOINT_MAX_PAYLOAD",
    "SOURCE_REPLY_SIZE",
    "CommanderChannel",
    "Errno",
    "GenericSetpointChannel",
    "HighLevelChannel",
    "HighLevelCommand",
    "LinkChannel",
    "LocalizationChannel",
    "LocalizationType",
    "LogChannel",
    "LogControlCommand",
    "MemoryChannel",
    "MemoryInfoCommand",
    "MetaCommand",
    "ParamChannel",
    "ParamMiscCommand",
    "PlatformChannel",
    "PlatformCommand",
    "Port",
    "SetpointType",
    "SupervisorChannel",
    "SupervisorCommand",
    "SupervisorQuery",
    "TocCommand",
    "VersionCommand",
]

# -- Limits (crtp.md §2.2, §5, §7) ---------------------------------------------------------------

#: Largest CRTP payload after the header byte (FW ``CRTP_MAX_DATA_SIZE``), crtp.md §2.2.
MAX_DATA = 30
#: Largest log-block value area: 30 minus block id and 24-bit timestamp, crtp.md §7.
LOG_MAX_VALUES = 26
#: Largest generic-setpoint payload after its type byte, crtp.md §2.2.
SETPOINT_MAX_PAYLOAD = 29
#: Log blocks and log variables ("ops") the firmware can hold, crtp.md §7.
LOG_MAX_BLOCKS = 16
LOG_MAX_OPS = 128
#: Items per packed external position / packed external pose packet, crtp.md §5.
PACKED_POSITION_MAX_ITEMS = 4
PACKED_POSE_MAX_ITEMS = 2
#: Size of the link-source reply ("Bitcraze Crazyflie" zero-filled), crtp.md §9.
SOURCE_REPLY_SIZE = 30
#: Protocol version current firmware reports on port 13 ch 1 (FW crtp.h), crtp.md §9.
CRTP_PROTOCOL_VERSION = 12


class Port(enum.IntEnum):
    """CRTP port numbers, the high nibble of the header byte (crtp.md §3)."""

    CONSOLE = 0
    PARAM = 2
    COMMANDER = 3
    MEMORY = 4
    LOG = 5
    LOCALIZATION = 6
    GENERIC_SETPOINT = 7
    HIGH_LEVEL = 8
    SUPERVISOR = 9
    PLATFORM = 13
    DEBUG = 14
    LINK = 15


# -- Channels per port (crtp.md §3) --------------------------------------------------------------


class LinkChannel(enum.IntEnum):
    """Port 15 link service channels (crtp.md §9)."""

    ECHO = 0
    SOURCE = 1
    SINK = 2
    NULL = 3


class ParamChannel(enum.IntEnum):
    """Port 2 param channels (crtp.md §8)."""

    TOC = 0
    READ = 1
    WRITE = 2
    MISC = 3


class CommanderChannel(enum.IntEnum):
    """Port 3 legacy commander channel (crtp.md §4.1)."""

    SETPOINT = 0


class MemoryChannel(enum.IntEnum):
    """Port 4 memory channels (crtp.md §3)."""

    INFO = 0
    READ = 1
    WRITE = 2


class LogChannel(enum.IntEnum):
    """Port 5 log channels (crtp.md §7)."""

    TOC = 0
    CONTROL = 1
    DATA = 2


class LocalizationChannel(enum.IntEnum):
    """Port 6 localization channels (crtp.md §5)."""

    EXTERNAL_POSITION = 0
    GENERIC = 1
    PACKED_EXTERNAL_POSITION = 2


class GenericSetpointChannel(enum.IntEnum):
    """Port 7 generic commander channels (crtp.md §4.2)."""

    SETPOINT = 0
    META = 1


class HighLevelChannel(enum.IntEnum):
    """Port 8 high-level commander channel (crtp.md §6)."""

    COMMAND = 0


class SupervisorChannel(enum.IntEnum):
    """Port 9 supervisor channels (crtp.md §4.4)."""

    INFO = 0
    COMMAND = 1


class PlatformChannel(enum.IntEnum):
    """Port 13 platform channels (crtp.md §9)."""

    COMMAND = 0
    VERSION = 1
    APP = 2


# -- Command ids -------------------------------------------------------------------------------


class TocCommand(enum.IntEnum):
    """TOC channel commands shared by log and param, V2 only (crtp.md §7, §8)."""

    GET_ITEM_V2 = 0x02
    GET_INFO_V2 = 0x03


class LogControlCommand(enum.IntEnum):
    """Log control channel commands (crtp.md §7)."""

    DELETE_BLOCK = 0x02
    START_BLOCK = 0x03
    STOP_BLOCK = 0x04
    RESET = 0x05
    CREATE_BLOCK_V2 = 0x06
    APPEND_BLOCK_V2 = 0x07
    START_BLOCK_V2 = 0x08


class ParamMiscCommand(enum.IntEnum):
    """Param misc channel commands (crtp.md §8)."""

    SET_BY_NAME = 0x00
    VALUE_UPDATED = 0x01
    PERSISTENT_STORE = 0x03
    PERSISTENT_GET_STATE = 0x04
    PERSISTENT_CLEAR = 0x05
    GET_EXTENDED_TYPE_V2 = 0x07
    GET_DEFAULT_VALUE_V2 = 0x08


class SetpointType(enum.IntEnum):
    """Generic setpoint type byte, port 7 ch 0 (crtp.md §4.2)."""

    STOP = 0
    VELOCITY_WORLD_LEGACY = 1
    Z_DISTANCE_LEGACY = 2
    CPPM_EMULATION = 3
    ALT_HOLD = 4
    HOVER_LEGACY = 5
    FULL_STATE = 6
    POSITION = 7
    VELOCITY_WORLD = 8
    Z_DISTANCE = 9
    HOVER = 10
    MANUAL = 11


class MetaCommand(enum.IntEnum):
    """Generic commander meta-commands, port 7 ch 1 (crtp.md §4.2)."""

    NOTIFY_SETPOINT_STOP = 0


class LocalizationType(enum.IntEnum):
    """Type byte of the localization generic channel, port 6 ch 1 (crtp.md §5)."""

    RANGE_STREAM_REPORT = 0
    RANGE_STREAM_REPORT_FP16 = 1
    LPP_SHORT_PACKET = 2
    EMERGENCY_STOP = 3
    EMERGENCY_STOP_WATCHDOG = 4
    EXT_POSE = 8
    EXT_POSE_PACKED = 9
    LH_ANGLE_STREAM = 10
    LH_PERSIST_DATA = 11
    LH_MATCHED_ANGLE_STREAM = 12


class HighLevelCommand(enum.IntEnum):
    """High-level commander command byte, port 8 ch 0, the "_2" generation (crtp.md §6)."""

    SET_GROUP_MASK = 0x00
    STOP = 0x03
    GO_TO = 0x04
    START_TRAJECTORY = 0x05
    DEFINE_TRAJECTORY = 0x06
    TAKEOFF_2 = 0x07
    LAND_2 = 0x08
    TAKEOFF_WITH_VELOCITY = 0x09
    LAND_WITH_VELOCITY = 0x0A
    SPIRAL = 0x0B
    GO_TO_2 = 0x0C
    START_TRAJECTORY_2 = 0x0D


class SupervisorCommand(enum.IntEnum):
    """Supervisor command channel, port 9 ch 1; replies set bit 7 (crtp.md §4.4)."""

    ARM_SYSTEM = 0x01
    RECOVER_SYSTEM = 0x02
    EMERGENCY_STOP = 0x03
    EMERGENCY_STOP_WATCHDOG = 0x04


class SupervisorQuery(enum.IntEnum):
    """Supervisor info queries, port 9 ch 0; replies set bit 7 (crtp.md §4.4)."""

    CAN_BE_ARMED = 0x01
    IS_ARMED = 0x02
    IS_AUTO_ARMED = 0x03
    CAN_FLY = 0x04
    IS_FLYING = 0x05
    IS_TUMBLED = 0x06
    IS_LOCKED = 0x07
    IS_CRASHED = 0x08
    HL_CONTROL_ACTIVE = 0x09
    HL_TRAJ_FINISHED = 0x0A
    HL_CONTROL_DISABLED = 0x0B
    GET_STATE_BITFIELD = 0x0C


class PlatformCommand(enum.IntEnum):
    """Platform command channel, port 13 ch 0; each command is echoed (crtp.md §9)."""

    SET_CONT_WAVE = 0x00
    REQUEST_ARMING = 0x01
    REQUEST_CRASH_RECOVERY = 0x02
    USER_NOTIFICATION = 0x03


class VersionCommand(enum.IntEnum):
    """Platform version channel, port 13 ch 1 (crtp.md §9)."""

    GET_PROTOCOL_VERSION = 0x00
    GET_FIRMWARE_VERSION = 0x01
    GET_DEVICE_TYPE = 0x02


class MemoryInfoCommand(enum.IntEnum):
    """Memory info channel commands, port 4 ch 0 (crtp.md §8 connect order)."""

    GET_NUMBER_OF_MEMORIES = 0x01
    GET_DETAILS = 0x02


class Errno(enum.IntEnum):
    """Firmware errno values carried in log, param, supervisor and HL replies (crtp.md §6-§8)."""

    OK = 0
    ENOENT = 2
    E2BIG = 7
    ENOEXEC = 8
    ENOMEM = 12
    EACCES = 13
    EBUSY = 16
    EEXIST = 17
    EINVAL = 22
