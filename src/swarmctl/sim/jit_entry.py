"""Call a compiled numba kernel without the dispatcher's per-call type resolution.

A numba dispatcher works out the type of every argument on every call to pick its compiled
version: about 2 µs for the physics runner's seven arguments, which is more than one physics
tick of four vehicles costs. The simulator calls that runner for every radio packet (the
firmware timeline advances the swarm to each arrival), always with arguments of the same
types, so it resolves the compiled version once, here, and then calls it directly.

Kept out of ``swarmctl.sim.jit``: the kernels' disk cache is keyed by the code of that
module, and this helper is no part of any kernel.
"""

from __future__ import annotations

from typing import Any, TypeVar, cast

import numba

__all__ = ["entry_point"]

F = TypeVar("F")


def entry_point(kernel: F, *args: Any) -> F:
    """The compiled code of ``kernel`` for exactly the types of ``args``, as a callable.

    ``kernel`` must already have run with arguments of those types (so that the version is
    compiled or loaded); the result may then only be called with arguments of the same types —
    it does not check them. Returns ``kernel`` itself when it is a plain Python function or
    has no version for those types.
    """
    overloads = getattr(kernel, "overloads", None)
    if overloads is None:
        return kernel
    typeof = cast("Any", numba).typeof  # numba ships no types
    compiled = overloads.get(tuple(typeof(arg) for arg in args))
    # ``entry_point`` is the compiled version's own callable; a numba without it (or without
    # this version) keeps the dispatcher, which is slower but always right.
    entry = getattr(compiled, "entry_point", None)
    return kernel if entry is None else cast("F", entry)
