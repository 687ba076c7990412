"""Flight-log analysis: step-response metrics, per-vehicle reports, PNG plots.

``swarmctl report LOG.csv`` uses all of it. ``plots`` (the only matplotlib importer) is not
imported here, so reading a log does not pay for matplotlib.
"""

from swarmctl.report.analysis import (
    TRACKING_STATES,
    StepReport,
    VehicleReport,
    analyze_vehicle,
    position_of,
    setpoint_of,
    tracking_errors,
)
from swarmctl.report.log import FlightLog, event_path_for, is_event_path, load_flight_log
from swarmctl.report.metrics import (
    AXES,
    SetpointStep,
    StepResponse,
    Summary,
    find_steps,
    percentile,
    rms,
    step_response,
    summarize,
)
from swarmctl.report.tracking import (
    TRAJECTORY_FINISHED,
    TRAJECTORY_STARTED,
    TRAJECTORY_STATE,
    FormationTracking,
    TrackingFigures,
    formation_tracking,
    trajectory_windows,
)

__all__ = [
    "AXES",
    "TRACKING_STATES",
    "TRAJECTORY_FINISHED",
    "TRAJECTORY_STARTED",
    "TRAJECTORY_STATE",
    "FlightLog",
    "FormationTracking",
    "SetpointStep",
    "StepReport",
    "StepResponse",
    "Summary",
    "TrackingFigures",
    "VehicleReport",
    "analyze_vehicle",
    "event_path_for",
    "find_steps",
    "formation_tracking",
    "is_event_path",
    "load_flight_log",
    "percentile",
    "position_of",
    "rms",
    "setpoint_of",
    "step_response",
    "summarize",
    "tracking_errors",
    "trajectory_windows",
]
