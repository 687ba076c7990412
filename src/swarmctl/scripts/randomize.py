"""A script's ``randomize:`` section: faults whose target, time and size are drawn per run.

A fault campaign (``swarmctl campaign``, docs/campaigns.md) flies one script many times; each
run draws its own faults from these generators with ``random.Random(run seed)``, so a run is
fully given by its seed and can be flown again alone. Every generator is written like the
fault step it makes (docs/scripts.md), with three differences:

- a number may be a range ``[low, high]``, drawn uniformly;
- a target (vehicle, body, radio) may be a list, one of which is drawn, or ``all``: one fault
  per vehicle (body, radio) of the configuration, each with its own draws;
- ``chance: p`` makes the fault happen in that share of the runs only (default 1).

Every generator makes the same number of draws whatever the outcome, so adding ``chance`` to
one generator does not shift what the others draw. Pure: the parsed YAML data goes in, frozen
values come out; the caller supplies the ``where`` that formats errors with file and line.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Protocol

from swarmctl.config.schema import FaultConfig
from swarmctl.scripts._keys import one_of, unknown
from swarmctl.scripts.schema import FaultStep, MocapFaultStep, Step

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from swarmctl.errors import ScriptError

__all__ = [
    "ALL",
    "RANDOM_FAULTS",
    "DrawnFault",
    "FaultGenerator",
    "Range",
    "check_targets",
    "draw_faults",
    "parse_randomize",
]

#: The generator kinds, each with the options it takes (as the matching step does).
RANDOM_FAULTS: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {
        "mocap_dropout": ("at", "duration_s"),
        "server_stop": ("at",),
        "radio_loss": ("percent",),
        "unplug": ("at",),
        "wind": ("at", "vehicle", "duration_s"),
    }
)
_COMMON = ("chance",)
ALL = "all"


class Where(Protocol):
    """Where in the script a value is, for error messages (scripts.loader's ``_Where``)."""

    def at(self, part: str) -> Where: ...

    def error(self, message: str) -> ScriptError: ...


@dataclass(frozen=True, slots=True)
class Range:
    """A number drawn uniformly from ``[low, high]`` (``low == high``: that number)."""

    low: float
    high: float

    def draw(self, rng: random.Random) -> float:
        """One value; always consumes exactly one draw of ``rng``."""
        return self.low + (self.high - self.low) * rng.random()


@dataclass(frozen=True, slots=True)
class FaultGenerator:
    """One entry of ``randomize:``."""

    kind: str
    targets: tuple[str | int, ...] = ()
    """The candidates, one of which is drawn; empty with ``every``: all of the configuration's;
    empty without it: the fault has no target (``server_stop``, ``wind`` on every vehicle)."""
    every: bool = False
    """``all``: one fault per target, each drawn on its own."""
    numbers: Mapping[str, Range] = field(default_factory=lambda: MappingProxyType({}))
    """``at``, ``duration_s``, ``percent`` (``server_stop``'s own value is its duration)."""
    force_n: tuple[Range, Range, Range] | None = None
    chance: float = 1.0
    index: int = 0
    """Position in the script's ``randomize`` list (for messages)."""


@dataclass(frozen=True, slots=True)
class DrawnFault:
    """One fault of one run: what, on what, when and how much, and the step that makes it."""

    text: str
    """One short phrase, e.g. ``mocap_dropout cf2 at 7.31 s for 1.20 s``."""
    step: Step


def _range(raw: object, where: Where, *, positive: bool = False, top: float | None = None) -> Range:
    values: list[Any] = raw if isinstance(raw, list) else [raw, raw]
    if len(values) != 2:
        raise where.error(f"expected a number or a range [low, high], got {raw!r}")
    for value in values:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise where.error(f"expected a number or a range [low, high], got {raw!r}")
        if not math.isfinite(value) or value < 0 or (positive and value <= 0):
            limit = "> 0" if positive else ">= 0"
            raise where.error(f"expected numbers {limit}, got {raw!r}")
        if top is not None and value > top:
            raise where.error(f"{value:g} is more than {top:g}")
    low, high = float(values[0]), float(values[1])
    if high < low:
        raise where.error(f"range [{low:g}, {high:g}] ends below its start")
    return Range(low, high)


def _signed_range(raw: object, where: Where) -> Range:
    values: list[Any] = raw if isinstance(raw, list) else [raw, raw]
    ok = len(values) == 2 and all(
        not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v) for v in values
    )
    if not ok or float(values[1]) < float(values[0]):
        raise where.error(f"expected a number or a range [low, high], got {raw!r}")
    return Range(float(values[0]), float(values[1]))


def _targets(raw: object, where: Where, *, radio: bool) -> tuple[tuple[str | int, ...], bool]:
    if raw == ALL or raw is True:
        return (), True
    items: list[Any] = raw if isinstance(raw, list) else [raw]
    if not items:
        raise where.error("expected a name, a list to draw from, or 'all'")
    for item in items:
        bad = isinstance(item, bool) or not isinstance(item, int if radio else str)
        if bad or (radio and item < 0):
            what = "a radio index" if radio else "a name"
            raise where.error(f"expected {what}, a list to draw from, or 'all'; got {item!r}")
    return tuple(items), False


def _parse_one(raw: object, index: int, where: Where) -> FaultGenerator:
    if not isinstance(raw, dict):
        raise where.error(f"expected a mapping with one fault ({', '.join(RANDOM_FAULTS)})")
    options = tuple(dict.fromkeys(o for opts in RANDOM_FAULTS.values() for o in opts))
    try:
        kind = one_of(raw, tuple(RANDOM_FAULTS), (*options, *_COMMON))
    except ValueError as exc:
        raise where.error(str(exc)) from None
    allowed = (kind, *RANDOM_FAULTS[kind], *_COMMON)
    for key in raw:
        if key not in allowed:
            raise where.error(unknown(key, allowed))
    value, here = raw[kind], where.at(kind)
    numbers = {"at": _range(raw.get("at", 0.0), where.at("at"))}
    targets: tuple[str | int, ...] = ()
    every, force = False, None
    if kind == "server_stop":
        numbers["duration_s"] = _range(value, here, positive=True)
    elif kind == "wind":
        if not isinstance(value, list) or len(value) != 3:
            raise here.error(f"expected [fx, fy, fz], each a number or a range, got {value!r}")
        force = (
            _signed_range(value[0], here.at("[0]")),
            _signed_range(value[1], here.at("[1]")),
            _signed_range(value[2], here.at("[2]")),
        )
        if "vehicle" in raw:
            targets, every = _targets(raw["vehicle"], where.at("vehicle"), radio=False)
        if "duration_s" in raw:
            numbers["duration_s"] = _range(raw["duration_s"], where.at("duration_s"), positive=True)
    else:
        targets, every = _targets(value, here, radio=kind == "unplug")
        if kind == "mocap_dropout":
            if "duration_s" not in raw:
                raise where.error("mocap_dropout needs duration_s")
            numbers["duration_s"] = _range(raw["duration_s"], where.at("duration_s"), positive=True)
        elif kind == "radio_loss":
            if "percent" not in raw:
                raise where.error("radio_loss needs percent")
            numbers["percent"] = _range(raw["percent"], where.at("percent"), top=100.0)
    chance = _range(raw.get("chance", 1.0), where.at("chance"), top=1.0)
    if chance.low != chance.high:
        raise where.at("chance").error("expected one probability 0..1, not a range")
    return FaultGenerator(kind, targets, every, MappingProxyType(numbers), force, chance.low, index)


def parse_randomize(raw: object, where: Where) -> tuple[FaultGenerator, ...]:
    """The ``randomize`` list of a script (``where``: the list's place, for messages).

    Raises:
        ScriptError: naming the entry and the key that is wrong.
    """
    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise where.error("expected a list of faults to draw")
    return tuple(_parse_one(entry, i, where.at(f"[{i}]")) for i, entry in enumerate(raw))


def check_targets(
    generators: Sequence[FaultGenerator],
    *,
    vehicles: Sequence[str],
    bodies: Sequence[str],
    radios: Sequence[int],
    where: Where,
) -> None:
    """Refuse a target the configuration does not have, before any run flies.

    Raises:
        ScriptError: naming the generator and the unknown target.
    """
    for generator in generators:
        known = _candidates(generator, vehicles, bodies, radios)
        for target in generator.targets:
            if target not in known:
                listed = ", ".join(str(k) for k in known)
                raise where.at(f"[{generator.index}]").error(
                    f"unknown {_target_word(generator)} {target!r}; the configuration has {listed}"
                )


def _target_word(generator: FaultGenerator) -> str:
    return {"mocap_dropout": "body", "unplug": "radio"}.get(generator.kind, "vehicle")


def _candidates(
    generator: FaultGenerator,
    vehicles: Sequence[str],
    bodies: Sequence[str],
    radios: Sequence[int],
) -> tuple[str | int, ...]:
    if generator.kind == "mocap_dropout":
        return tuple(bodies)
    if generator.kind == "unplug":
        return tuple(radios)
    return tuple(vehicles)


def draw_faults(
    generators: Sequence[FaultGenerator],
    seed: int,
    *,
    vehicles: Sequence[str],
    bodies: Sequence[str],
    radios: Sequence[int],
) -> tuple[DrawnFault, ...]:
    """The faults of the run with ``seed``: the same seed always gives the same faults.

    ``vehicles``, ``bodies`` (the vehicles' mocap bodies) and ``radios`` are what ``all``
    stands for.
    """
    rng = random.Random(seed)
    drawn: list[DrawnFault] = []
    for generator in generators:
        pool = _candidates(generator, vehicles, bodies, radios)
        if generator.every:
            picks: list[str | int | None] = list(pool)
        elif generator.targets:
            picks = [generator.targets[int(rng.random() * len(generator.targets))]]
        else:
            picks = [None]
        for target in picks:
            happens = rng.random() < generator.chance
            values = {name: r.draw(rng) for name, r in generator.numbers.items()}
            force = (
                None if generator.force_n is None else tuple(r.draw(rng) for r in generator.force_n)
            )
            if happens:
                drawn.append(_make(generator, target, values, force))
    return tuple(drawn)


def _make(
    generator: FaultGenerator,
    target: str | int | None,
    values: Mapping[str, float],
    force: tuple[float, ...] | None,
) -> DrawnFault:
    """The step of one drawn fault, with times and sizes rounded as the text shows them."""
    kind, index = generator.kind, generator.index
    at = round(values["at"], 2)
    duration = round(values.get("duration_s", 0.0), 2)
    if kind == "mocap_dropout":
        step: Step = MocapFaultStep(at, max(duration, 0.01), str(target), index)
        return DrawnFault(f"mocap_dropout {target} at {at:.2f} s for {duration:.2f} s", step)
    if kind == "server_stop":
        step = MocapFaultStep(at, max(duration, 0.01), None, index)
        return DrawnFault(f"server_stop at {at:.2f} s for {duration:.2f} s", step)
    if kind == "radio_loss":
        percent = round(values["percent"], 1)
        params: dict[str, Any] = {"percent": percent}
        fault = FaultConfig("uplink_loss", vehicle=str(target), params=MappingProxyType(params))
        return DrawnFault(f"radio_loss {target} {percent:.1f} %", FaultStep(at, fault, index))
    if kind == "unplug":
        fault = FaultConfig("unplug", radio=int(str(target)))
        return DrawnFault(f"unplug radio {target} at {at:.2f} s", FaultStep(at, fault, index))
    assert force is not None
    vector = tuple(round(f, 3) + 0.0 for f in force)  # + 0.0: no "-0" in the text
    params = {"force_n": vector}
    if duration > 0:
        params["duration_s"] = duration
    vehicle = None if target is None else str(target)
    fault = FaultConfig(
        "gust" if duration > 0 else "wind", vehicle=vehicle, params=MappingProxyType(params)
    )
    who = vehicle or "all"
    shown = "[" + ", ".join(f"{f:g}" for f in vector) + "] N"
    lasting = f" for {duration:.2f} s" if duration > 0 else ""
    return DrawnFault(f"wind {who} {shown} at {at:.2f} s{lasting}", FaultStep(at, fault, index))
