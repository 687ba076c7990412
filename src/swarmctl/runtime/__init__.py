"""Runtime plumbing shared by the station and the simulators: event loops whose time starts at 0.

``run_realtime`` runs on the wall clock; ``run_lockstep`` on a virtual clock that jumps to the
next timer whenever the loop would sleep.
"""

from swarmctl.runtime.lockstep import VirtualTimeLoop, run_lockstep
from swarmctl.runtime.realtime import RealTimeLoop, run_realtime

__all__ = ["RealTimeLoop", "VirtualTimeLoop", "run_lockstep", "run_realtime"]
