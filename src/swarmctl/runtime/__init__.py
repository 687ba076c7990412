"""Runtime plumbing shared by the station and the simulators: event loops and clocks."""

from swarmctl.runtime.lockstep import VirtualTimeLoop, run_lockstep

__all__ = ["VirtualTimeLoop", "run_lockstep"]
