"""Argument types for the numbers the command line takes (durations, timeouts, bands, ports).

argparse calls ``float`` happily on ``nan``, ``inf`` and ``-1``; a ``--duration -1`` used to fly
a 0.4 s "flight" and exit 0. These types refuse such values while parsing, so the user gets
argparse's one usage line and exit code 2 (``swarmctl fly: error: argument --duration: …``)
before anything starts.
"""

from __future__ import annotations

import argparse
import math

__all__ = ["port_number", "positive_number", "positive_seconds"]


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def positive_seconds(text: str) -> float:
    """A finite number of seconds > 0."""
    value = _finite(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a number of seconds > 0, got {text!r}")
    return value


def positive_number(text: str) -> float:
    """A finite number > 0 (a band in metres, a rate)."""
    value = _finite(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


def port_number(text: str) -> int:
    """A TCP/UDP port, 0-65535 (0: any free port)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number 0-65535, got {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port number 0-65535, got {text!r}")
    return value
