"""What goes into the swarm core (events) and what comes out of it (outputs), as frozen values.

The station shell turns everything it hears — a key, a script step, a mocap frame, a telemetry
sample, a change of a vehicle's link, a timer — into one of the events below and hands it to
``SwarmCore.handle(event, now)``; it then carries out each output it gets back: a setpoint
goes to a vehicle's link, a record to the flight log, an alert to the log (and, through the
next snapshot, to the operator), a snapshot to the UI, a finish request ends the flight.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeAlias

if TYPE_CHECKING:
    from collections.abc import Mapping

    from swarmctl.commands import Command
    from swarmctl.flight.gestures import HandPose
    from swarmctl.flight.trajectory_memory import TrajectoryUpload
    from swarmctl.mocap.bodies import BodyPose, BodyStatistics
    from swarmctl.model import Alert, DataRate, SwarmSnapshot, Vec3
    from swarmctl.protocol import CrtpPacket
    from swarmctl.recording.records import Record

__all__ = [
    "BroadcastCommand",
    "BroadcastFrame",
    "DongleSaturated",
    "Event",
    "Finish",
    "GestureReading",
    "LinkReading",
    "LinkStatus",
    "Note",
    "OperatorCommand",
    "Output",
    "PoseFrame",
    "PublishSnapshot",
    "RaiseAlert",
    "RecordingStopped",
    "ScriptStep",
    "SendCommands",
    "SendSetpoints",
    "SnapshotDue",
    "Telemetry",
    "TelemetryReading",
    "Tick",
    "TrajectoryUploaded",
    "UploadTrajectory",
    "VehicleProblem",
    "WriteRecord",
]

# --- events --------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class OperatorCommand:
    """A key (or a UI action) as a command; scripts send ``ScriptStep`` instead."""

    command: Command


@dataclass(frozen=True, slots=True)
class ScriptStep:
    """A scripted command; ``follow`` is the follow mode a ``follow: on|off`` step wants.

    The core applies the command as a key, except that a ``follow`` step toggles only when the
    follow mode differs from what it asks for (a follow *gesture* does not set the toggle).
    """

    command: Command
    follow: bool | None = None


@dataclass(frozen=True, slots=True)
class PoseFrame:
    """A mocap frame: the newest pose of each body it updated (newest wins, never a backlog).

    It ticks the control loop when the previous tick is at least ``MIN_TICK_SPACING`` periods
    old (``core.timing.tick_due``).
    """

    poses: Mapping[str, BodyPose]


@dataclass(frozen=True, slots=True)
class Tick:
    """The fallback timer: no frame came by ``SwarmCore.next_deadline()``; tick anyway."""


#: One telemetry sample's battery voltage, roll, pitch and yaw (None where not logged).
Telemetry: TypeAlias = tuple[float | None, float | None, float | None, float | None]


@dataclass(frozen=True, slots=True)
class TelemetryReading:
    """Vehicle ``vehicle``'s newest telemetry sample; ``values`` None: telemetry stopped."""

    vehicle: int
    values: Telemetry | None
    supervisor_info: int | None = None
    """The sample's ``supervisor.info`` bitfield (crtp.md §4.4; None where not logged): a
    firmware that heard an e-stop is locked until power-cycled, and may not take off."""
    estimate: Vec3 | None = None
    """The vehicle's own position estimate (``stateEstimate.x/y/z``; None where not logged)."""
    target: Vec3 | None = None
    """The position its own controller aims at (``ctrltarget.x/y/z``; None where not logged)."""


@dataclass(frozen=True, slots=True)
class LinkStatus:
    """A vehicle's link as the operator sees it changed.

    ``link`` is ``connecting``, ``ready`` or ``lost``; ``waiting`` says what the connection is
    still waiting for (``radio``, a TOC download, ``link lost: …``), empty once it is up.
    """

    vehicle: int
    link: str
    waiting: str


@dataclass(frozen=True, slots=True)
class LinkReading:
    """A vehicle's link counters, read ~10 Hz: what is shown and what the link guard counts."""

    vehicle: int
    ack_rate: float | None
    latency_p95_ms: float | None
    misses: int
    """Packets in a row without an ack (``link_lost_after`` when the link is lost)."""


@dataclass(frozen=True, slots=True)
class GestureReading:
    """A reading of the leader's hand (None: not tracked). Each control tick makes one from
    the leader body's newest pose; a test can feed them directly."""

    hand: HandPose | None


@dataclass(frozen=True, slots=True)
class VehicleProblem:
    """Why a connect attempt of vehicle ``vehicle`` failed, in one line."""

    vehicle: int
    text: str


@dataclass(frozen=True, slots=True)
class DongleSaturated:
    """Dongle ``dongle`` cannot carry its vehicles' traffic; ``text`` says how and why.

    Shown once, then counted while it lasts (``swarmctl.alerts``); the log gets every one.
    """

    dongle: str
    text: str


@dataclass(frozen=True, slots=True)
class RecordingStopped:
    """The flight log could not be written any more (``error``); the flight goes on."""

    error: str


@dataclass(frozen=True, slots=True)
class Note:
    """A line for the flight's timeline (script notes, the safety stop's reports)."""

    text: str


@dataclass(frozen=True, slots=True)
class SnapshotDue:
    """Time for a snapshot; ``bodies`` are the mocap client's per-body statistics now."""

    bodies: tuple[BodyStatistics, ...]
    final: bool = False
    """The flight has ended: repeats of alerts still held back are counted now."""


@dataclass(frozen=True, slots=True)
class TrajectoryUploaded:
    """Onboard mode: vehicle ``vehicle``'s trajectory upload ended; ``error`` says why it
    failed (None: stored and defined, ready to start)."""

    vehicle: int
    error: str | None = None


Event: TypeAlias = (
    OperatorCommand
    | ScriptStep
    | PoseFrame
    | Tick
    | TelemetryReading
    | LinkStatus
    | LinkReading
    | GestureReading
    | VehicleProblem
    | DongleSaturated
    | RecordingStopped
    | Note
    | SnapshotDue
    | TrajectoryUploaded
)

# --- outputs -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SendSetpoints:
    """One control tick's setpoints: ``packets[i]`` goes to vehicle ``i``'s link.

    One output per tick rather than one per vehicle: it is built 100 times a second.
    """

    packets: tuple[CrtpPacket, ...]


@dataclass(frozen=True, slots=True)
class WriteRecord:
    """A record for the flight log (a tick's rows, or one event)."""

    record: Record


@dataclass(frozen=True, slots=True)
class RaiseAlert:
    """An alert for the operator; the flight log gets it as an ``alert`` event."""

    alert: Alert


@dataclass(frozen=True, slots=True)
class PublishSnapshot:
    """What the UI shows now."""

    snapshot: SwarmSnapshot


@dataclass(frozen=True, slots=True)
class Finish:
    """End the flight now (then the station's safety stop runs): a second ``q``, or every
    vehicle is on the floor after a first one."""


@dataclass(frozen=True, slots=True)
class BroadcastFrame:
    """Onboard mode: one mocap frame's poses, packed, for every vehicle on a channel/rate.

    Dongle ``radio`` sends ``packets`` (packed external positions or poses, crtp.md §5) to
    the broadcast address; a newer frame replaces one not sent yet (``stamp``: the frame's
    time).
    """

    radio: int
    channel: int
    datarate: DataRate
    packets: tuple[CrtpPacket, ...]
    stamp: float


@dataclass(frozen=True, slots=True)
class BroadcastCommand:
    """Onboard mode: one command for every vehicle on a channel/rate (a high-level command
    with a group mask, or the emergency stop), sent by dongle ``radio`` without ack."""

    radio: int
    channel: int
    datarate: DataRate
    packet: CrtpPacket
    emergency: bool = False
    """Goes ahead of every other packet of that dongle (the e-stop)."""


@dataclass(frozen=True, slots=True)
class UploadTrajectory:
    """Onboard mode: write ``upload`` to vehicle ``vehicle``'s trajectory memory and define it;
    the station answers with ``TrajectoryUploaded``."""

    vehicle: int
    upload: TrajectoryUpload


@dataclass(frozen=True, slots=True)
class SendCommands:
    """Onboard mode: commands for single vehicles, ``(vehicle index, packet)``, acked."""

    packets: tuple[tuple[int, CrtpPacket], ...]
    emergency: bool = False


Output: TypeAlias = (
    SendSetpoints
    | WriteRecord
    | RaiseAlert
    | PublishSnapshot
    | Finish
    | BroadcastFrame
    | BroadcastCommand
    | SendCommands
    | UploadTrajectory
)
