"""Classroom exercises re-created from the seed thesis; pure maths the tools under tools/ drive.

``trilateration`` is the RSSI trilateration lab of seed.md "§6.3 / App. B"; the runnable
handout is ``tools/trilateration.py`` and docs/trilateration.md.
"""

from swarmctl.lab.trilateration import (
    SEED_RADIOS,
    SEED_TRUE_POSITION,
    LabConfig,
    LabResult,
    NoiseModel,
    PathLossModel,
    RandomWalk,
    TrilaterationEstimate,
    ranges_from_losses,
    run_lab,
    simulate_losses,
    trilaterate,
)

__all__ = [
    "SEED_RADIOS",
    "SEED_TRUE_POSITION",
    "LabConfig",
    "LabResult",
    "NoiseModel",
    "PathLossModel",
    "RandomWalk",
    "TrilaterationEstimate",
    "ranges_from_losses",
    "run_lab",
    "simulate_losses",
    "trilaterate",
]
