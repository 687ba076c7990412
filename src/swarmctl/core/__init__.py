"""The swarm core: every decision of a flight, pure (no asyncio, no clock, no IO).

``SwarmCore.handle(event, now) -> list[Output]`` and ``SwarmCore.next_deadline()``; the events
and outputs are frozen values (``core.events``). The station (``swarmctl.station``) is the IO
shell that feeds it and carries out what it answers; tests drive it with plain numbers.
"""

from swarmctl.core.events import (
    BroadcastCommand,
    BroadcastFrame,
    DongleSaturated,
    Event,
    Finish,
    GestureReading,
    LinkReading,
    LinkStatus,
    Note,
    OperatorCommand,
    Output,
    PoseFrame,
    PublishSnapshot,
    RaiseAlert,
    RecordingStopped,
    ScriptStep,
    SendCommands,
    SendSetpoints,
    SnapshotDue,
    Telemetry,
    TelemetryReading,
    Tick,
    TrajectoryUploaded,
    UploadTrajectory,
    VehicleProblem,
    WriteRecord,
)
from swarmctl.core.operator import Decision, Operator, QuitMode
from swarmctl.core.swarm import ALERT_HISTORY, SwarmCore
from swarmctl.core.timing import (
    FALLBACK_PERIODS,
    MIN_TICK_SPACING,
    LoopTimer,
    fallback_at,
    tick_due,
)

__all__ = [
    "ALERT_HISTORY",
    "FALLBACK_PERIODS",
    "MIN_TICK_SPACING",
    "BroadcastCommand",
    "BroadcastFrame",
    "Decision",
    "DongleSaturated",
    "Event",
    "Finish",
    "GestureReading",
    "LinkReading",
    "LinkStatus",
    "LoopTimer",
    "Note",
    "Operator",
    "OperatorCommand",
    "Output",
    "PoseFrame",
    "PublishSnapshot",
    "QuitMode",
    "RaiseAlert",
    "RecordingStopped",
    "ScriptStep",
    "SendCommands",
    "SendSetpoints",
    "SnapshotDue",
    "SwarmCore",
    "Telemetry",
    "TelemetryReading",
    "Tick",
    "TrajectoryUploaded",
    "UploadTrajectory",
    "VehicleProblem",
    "WriteRecord",
    "fallback_at",
    "tick_due",
]
