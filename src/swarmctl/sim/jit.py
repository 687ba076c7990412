"""Numba glue: the one module that knows the simulator kernel may be compiled.

The kernel (``sim.kernels``) is written once as *lane code*: every helper takes an index ``ix``
into the (N,) state arrays and works on whatever ``state[ix]`` is. NumPy runs it with
``ix = slice(None)``, so each line is array code over all vehicles; numba runs it once per
vehicle with an integer ``ix``, so the same lines become scalar code without temporaries. Two
things make that possible and live here: :func:`jitable` (a helper callable from both worlds)
and :func:`select` (``np.where`` for arrays, a plain branch when compiled, because a compiled
``np.where`` on scalars allocates a 0-d array per call and is 40× slower).

One trap of lane code: under NumPy ``s[row, ix]`` is a *view*, so a value read from a row
changes when that row is written. Helpers therefore write a row only after everything that
reads it has been computed; the NumPy-vs-compiled agreement test catches any slip.

Numba's decorators are untyped, so they are wrapped here once with ``TypeVar``-preserving casts
instead of sprinkling ``type: ignore`` over the kernel modules.
"""

from __future__ import annotations

import hashlib
import marshal
from collections.abc import Callable, Iterable
from pathlib import Path
from types import FunctionType, ModuleType
from typing import Any, TypeVar, cast

import numba
import numpy as np
from numba.extending import overload, register_jitable

__all__ = ["Lanes", "any_lane", "compile_kernel", "jitable", "lanes_where", "select"]

F = TypeVar("F", bound=Callable[..., Any])

#: One value per vehicle lane: a float (compiled, one vehicle) or an (N,) array (NumPy path).
Lanes = Any


def jitable(func: F) -> F:
    """Make ``func`` callable from Python (on arrays) and from compiled kernels (on scalars)."""
    return register_jitable(func)


def select(condition: Lanes, if_true: Lanes, if_false: Lanes) -> Lanes:
    """Per lane, ``if_true`` where ``condition`` holds, else ``if_false`` (``np.where``)."""
    return np.where(condition, if_true, if_false)


def _select_compiled(condition: Any, if_true: Any, if_false: Any) -> Callable[..., Any]:
    def impl(condition: Any, if_true: Any, if_false: Any) -> Any:
        return if_true if condition else if_false

    return impl


def any_lane(condition: Lanes) -> bool:
    """Whether ``condition`` holds in at least one lane (lets the kernel skip idle work)."""
    return bool(np.any(condition))


def _any_lane_compiled(condition: Any) -> Callable[..., Any]:
    def impl(condition: Any) -> Any:
        return bool(condition)

    return impl


def lanes_where(ix: Lanes, condition: Lanes) -> Lanes:
    """The lanes of ``ix`` where ``condition`` holds, as an index (NumPy: an index array).

    Lets lane code run a step on some vehicles only (those flying another controller). When
    compiled, ``ix`` is one vehicle and the caller only asks where ``condition`` holds, so it
    is ``ix`` itself.
    """
    lanes = np.arange(condition.shape[0]) if isinstance(ix, slice) else np.asarray(ix)
    return lanes[condition]


def _lanes_where_compiled(ix: Any, condition: Any) -> Callable[..., Any]:
    def impl(ix: Any, condition: Any) -> Any:
        return ix

    return impl


overload(select)(_select_compiled)
overload(any_lane)(_any_lane_compiled)
overload(lanes_where)(_lanes_where_compiled)


def compile_kernel(func: F, modules: Iterable[ModuleType]) -> F:
    """Compile ``func`` with ``numba.njit(cache=True)``, keyed by the code of ``modules``.

    Numba's disk cache only notices edits to the file of ``func`` itself; an edit to a helper
    in another module would silently reuse stale machine code. So the cache lives in a
    directory named after a fingerprint of every function and constant of ``modules``, under
    numba's ``NUMBA_CACHE_DIR`` (the command line sets it: ``cli.numba_cache``).
    """
    config = cast("Any", numba.config)
    previous = config.CACHE_DIR
    base = Path(previous) if previous else Path(__file__).parent / "__pycache__"
    config.CACHE_DIR = str(base / f"swarmctl-kernel-{_fingerprint(modules)}")
    try:
        return cast("F", numba.njit(cache=True)(func))
    finally:
        config.CACHE_DIR = previous


def _fingerprint(modules: Iterable[ModuleType]) -> str:
    digest = hashlib.sha256()
    for module in modules:
        for name, value in sorted(vars(module).items()):
            if isinstance(value, FunctionType) and value.__module__ == module.__name__:
                digest.update(name.encode())
                digest.update(marshal.dumps(value.__code__))
            elif isinstance(value, (int, float, str, tuple)) and not name.startswith("__"):
                digest.update(f"{name}={value!r}".encode())
    return digest.hexdigest()[:16]
