"""Typed readers over the plain data ``yaml.safe_load`` returns, each knowing its key path.

Every check in the loader reports through ``Where.error``, so every message has the one form
``<file>:<line>: <key.path>: <problem>`` (design.md lesson 12): the line is where the key (or
the closest enclosing one) is written, as YAML syntax errors give theirs. YAML is generous with
types (``yes`` is a bool, ``1e-3`` is a string, ``1234`` is an int), so the readers are strict
and say what they got: a bool is never a number here, a float is never an integer, and a number
is never a string.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING

from swarmctl.errors import ConfigError

if TYPE_CHECKING:
    from collections.abc import Collection, Iterator, Mapping

    from swarmctl.model import Vec3

__all__ = [
    "Table",
    "Where",
    "as_int",
    "as_list",
    "as_mapping",
    "as_number",
    "as_str",
    "as_vec3",
    "describe",
    "line_of",
    "suggest",
]


def _no_lines() -> Mapping[str, int]:
    return MappingProxyType({})


@dataclass(frozen=True, slots=True)
class Where:
    """A position in the configuration: the file it came from and the key path inside it."""

    source: str
    path: str = ""
    lines: Mapping[str, int] = field(default_factory=_no_lines, compare=False, repr=False)
    """Key path → the line it is written on (from the loader; empty for text without lines)."""

    def key(self, name: str) -> Where:
        """The position of key ``name`` below this one (``flight`` → ``flight.geofence``)."""
        return Where(self.source, f"{self.path}.{name}" if self.path else name, self.lines)

    def item(self, index: int) -> Where:
        """The position of list item ``index`` below this one (``vehicles`` → ``vehicles[2]``)."""
        return Where(self.source, f"{self.path}[{index}]", self.lines)

    def line(self) -> int | None:
        """The line of this key (see :func:`line_of`)."""
        return line_of(self.lines, self.path)

    def error(self, problem: str) -> ConfigError:
        """The one-line ``ConfigError`` for a problem found here."""
        if not self.path:
            return ConfigError(f"{self.source}: {problem}")
        line = self.line()
        source = self.source if line is None else f"{self.source}:{line}"
        return ConfigError(f"{source}: {self.path}: {problem}")


def line_of(lines: Mapping[str, int], path: str) -> int | None:
    """The line of key path ``path``, or of the closest enclosing key written in the file (a
    missing key is reported on the line of the mapping that lacks it); None without lines."""
    while path:
        if path in lines:
            return lines[path]
        cut = max(path.rfind("."), path.rfind("["))
        path = path[: max(cut, 0)]
    return None


def describe(value: object) -> str:
    """Say what a YAML value is, in YAML spelling, for "expected X, got Y" messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, int):
        return f"{value} (an integer)"
    if isinstance(value, float):
        return f"{value} (a number)"
    if isinstance(value, str):
        return f"{value!r} (a string)"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return f"{value} (a {type(value).__name__})"


def suggest(word: str, choices: Collection[str]) -> str:
    """A " (did you mean 'x'?)" hint when ``word`` is close to one of ``choices``, else ""."""
    close = difflib.get_close_matches(word, sorted(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _numeric_string_hint(value: str) -> str:
    """Explain why a string that looks like a number was read as text.

    PyYAML follows YAML 1.1, where ``1e-3`` (no dot) is a string and only ``1.0e-3`` is a float.
    """
    try:
        float(value)
    except ValueError:
        return ""
    if "e" in value.lower() and "." not in value:
        return "; YAML reads an exponent only with a dot, e.g. 1.0e-3"
    return "; remove the quotes"


def as_number(value: object, where: Where) -> float:
    """A finite int or float (never a bool) as a float."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        hint = _numeric_string_hint(value) if isinstance(value, str) else ""
        raise where.error(f"expected a number, got {describe(value)}{hint}")
    if not math.isfinite(value):
        raise where.error(f"expected a finite number, got {value}")
    return float(value)


def as_int(value: object, where: Where) -> int:
    """An int (never a bool, never a float, even 3.0)."""
    if isinstance(value, bool) or not isinstance(value, int):
        hint = _numeric_string_hint(value) if isinstance(value, str) else ""
        raise where.error(f"expected an integer, got {describe(value)}{hint}")
    return value


def as_str(value: object, where: Where) -> str:
    """A non-empty string; a bare number or bool is refused with a hint to quote it."""
    if not isinstance(value, str):
        hint = "; put it in quotes" if isinstance(value, int | float) else ""
        raise where.error(f"expected a string, got {describe(value)}{hint}")
    if not value.strip():
        raise where.error("must not be empty")
    return value


def as_list(value: object, where: Where) -> list[object]:
    """A YAML sequence."""
    if not isinstance(value, list):
        raise where.error(f"expected a list, got {describe(value)}")
    return value


def as_mapping(value: object, where: Where) -> dict[str, object]:
    """A YAML mapping whose keys are free-form names (profile names, parameter names)."""
    if not isinstance(value, dict):
        raise where.error(f"expected a mapping, got {describe(value)}")
    for key in value:
        if not isinstance(key, str):
            raise where.error(f"key {describe(key)} is not a string")
    return value


def as_vec3(value: object, where: Where) -> Vec3:
    """A list of exactly three numbers, e.g. ``[0.5, -0.5, 0.0]`` (metres)."""
    items = as_list(value, where)
    if len(items) != 3:
        raise where.error(f"expected a list of 3 numbers [x, y, z], got {len(items)} items")
    x, y, z = (as_number(item, where.item(i)) for i, item in enumerate(items))
    return (x, y, z)


class Table:
    """A YAML mapping with a fixed set of allowed keys, read key by key with typed getters.

    Construction already rejects a non-mapping value, non-string keys and unknown keys (with a
    close-match suggestion), so a typo never silently falls back to a default.
    """

    def __init__(self, value: object, where: Where, allowed: Collection[str]) -> None:
        if not isinstance(value, dict):
            raise where.error(f"expected a mapping, got {describe(value)}")
        for key in value:
            if not isinstance(key, str):
                raise where.error(f"key {describe(key)} is not a string")
            if key not in allowed:
                hint = suggest(key, allowed) or f"; expected one of: {', '.join(allowed)}"
                raise where.key(key).error(f"unknown key{hint}")
        self._data: dict[str, object] = value
        self.where = where

    def __contains__(self, key: str) -> bool:
        return key in self._data

    def __iter__(self) -> Iterator[str]:
        """The keys present, in file order."""
        return iter(self._data)

    def at(self, key: str) -> Where:
        """The position of ``key`` in this table."""
        return self.where.key(key)

    def required(self, key: str) -> object:
        """The raw value of a key that must be present (null counts as missing)."""
        value = self._data.get(key)
        if value is None:
            raise self.at(key).error("missing required key")
        return value

    def optional(self, key: str) -> object:
        """The raw value of a key, or None when it is absent or null."""
        return self._data.get(key)

    def number(self, key: str, default: float | None = None) -> float:
        """A number; required when ``default`` is None."""
        value = self.required(key) if default is None else self._data.get(key, default)
        return as_number(value, self.at(key))

    def positive(self, key: str, default: float | None = None) -> float:
        """A number > 0 (rates, durations, speeds)."""
        number = self.number(key, default)
        if number <= 0:
            raise self.at(key).error(f"must be positive, got {number:g}")
        return number

    def non_negative(self, key: str, default: float | None = None) -> float:
        """A number ≥ 0 (noise levels, latencies, limits where 0 means "off")."""
        number = self.number(key, default)
        if number < 0:
            raise self.at(key).error(f"must not be negative, got {number:g}")
        return number

    def integer(self, key: str, default: int | None, low: int, high: int) -> int:
        """An int in ``low..high`` inclusive; required when ``default`` is None."""
        value = self.required(key) if default is None else self._data.get(key, default)
        number = as_int(value, self.at(key))
        if not low <= number <= high:
            raise self.at(key).error(f"{number} is out of range {low}-{high}")
        return number

    def boolean(self, key: str, default: bool) -> bool:
        """``true`` or ``false`` (never a number or a string that looks like one)."""
        value = self._data.get(key, default)
        if not isinstance(value, bool):
            raise self.at(key).error(f"expected true or false, got {describe(value)}")
        return value

    def string(self, key: str, default: str | None = None) -> str:
        """A non-empty string; required when ``default`` is None."""
        value = self.required(key) if default is None else self._data.get(key, default)
        return as_str(value, self.at(key))

    def choice(self, key: str, choices: Collection[str], default: str) -> str:
        """One of a fixed set of spellings (``PA``/``CR2``, ``trackers``/``sensors`` …)."""
        text = self.string(key, default)
        if text not in choices:
            options = ", ".join(choices)
            raise self.at(key).error(f"{text!r} is not one of {options}{suggest(text, choices)}")
        return text

    def vec3(self, key: str, default: Vec3 | None = None) -> Vec3:
        """Three numbers ``[x, y, z]``; required when ``default`` is None."""
        value = self.required(key) if default is None else self._data.get(key, list(default))
        return as_vec3(value, self.at(key))

    def table(self, key: str, allowed: Collection[str]) -> Table:
        """A nested mapping; an absent or null key reads as an empty one."""
        value = self._data.get(key)
        return Table({} if value is None else value, self.at(key), allowed)

    def items(self, key: str, *, required: bool) -> list[tuple[Where, object]]:
        """The items of a list-valued key, each with its position (``vehicles[2]``)."""
        value = self.required(key) if required else self._data.get(key)
        if value is None:
            return []
        where = self.at(key)
        entries = as_list(value, where)
        if required and not entries:
            raise where.error("must list at least one entry")
        return [(where.item(i), entry) for i, entry in enumerate(entries)]
