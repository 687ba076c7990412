"""Scripted regression flights: YAML scripts, the runner task and the expectation checks.

See docs/scripts.md for the format; ``swarmctl fly CONFIG --sim --script FILE`` plays one.
"""

from swarmctl.scripts.expectations import ExpectationResult, check_expectation, check_expectations
from swarmctl.scripts.hand import HandTrajectory, tilt_quaternion
from swarmctl.scripts.loader import bind_script, load_script, loads_script
from swarmctl.scripts.runner import play_script
from swarmctl.scripts.schema import (
    EXPECTATION_KINDS,
    CommandStep,
    Expectation,
    FaultStep,
    HandWaypoint,
    MocapFaultStep,
    Script,
    Step,
)

__all__ = [
    "EXPECTATION_KINDS",
    "CommandStep",
    "Expectation",
    "ExpectationResult",
    "FaultStep",
    "HandTrajectory",
    "HandWaypoint",
    "MocapFaultStep",
    "Script",
    "Step",
    "bind_script",
    "check_expectation",
    "check_expectations",
    "load_script",
    "loads_script",
    "play_script",
    "tilt_quaternion",
]
