"""Runtime plumbing shared by the station, its services and the simulators: loops and start-up.

``run_realtime`` runs on the wall clock; ``run_lockstep`` on a virtual clock that jumps to the
next timer whenever the loop would sleep. ``run_service`` starts a background service and waits
until it says it is ready (the shape of trio's ``nursery.start()``).
"""

from swarmctl.runtime.lockstep import VirtualTimeLoop, run_lockstep
from swarmctl.runtime.realtime import RealTimeLoop, run_realtime
from swarmctl.runtime.service import STATUS_IGNORED, ServiceStatus, run_service

__all__ = [
    "STATUS_IGNORED",
    "RealTimeLoop",
    "ServiceStatus",
    "VirtualTimeLoop",
    "run_lockstep",
    "run_realtime",
    "run_service",
]
