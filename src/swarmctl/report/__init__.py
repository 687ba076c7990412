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

__all__ = [
    "AXES",
    "TRACKING_STATES",
    "FlightLog",
    "SetpointStep",
    "StepReport",
    "StepResponse",
    "Summary",
    "VehicleReport",
    "analyze_vehicle",
    "event_path_for",
    "find_steps",
    "is_event_path",
    "load_flight_log",
    "percentile",
    "position_of",
    "rms",
    "setpoint_of",
    "step_response",
    "summarize",
    "tracking_errors",
]
