"""Read a station configuration file into a frozen, validated ``StationConfig``.

This is the only importer of ``yaml`` (design.md lessons 2 and 12). The file is parsed once with
a safe loader that also refuses duplicate keys (plain ``yaml.safe_load`` silently keeps the last
one, which would drop, say, a whole second ``vehicles:`` list). Every problem, from a missing
file to a channel out of range, becomes one ``ConfigError`` line of the form
``<file>: <key.path>: <problem>`` (or ``<file>:<line>:<column>: …`` for YAML syntax).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Hashable
from typing import Any

import yaml

from swarmctl.config._node import Table, Where, describe
from swarmctl.config._sections import read_flight, read_logging, read_mocap, read_radios
from swarmctl.config._sim import read_decks, read_faults, read_sim
from swarmctl.config._vehicles import check_bodies, read_profiles, read_vehicles
from swarmctl.config.schema import StationConfig
from swarmctl.errors import ConfigError

__all__ = ["TOP_LEVEL_KEYS", "load", "loads"]

#: The sections a configuration file may have, in the order the documentation describes them.
TOP_LEVEL_KEYS = ("radios", "mocap", "control", "vehicles", "flight", "logging", "sim")

_MERGE_TAG = "tag:yaml.org,2002:merge"


class _StrictSafeLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that rejects a key written twice in one mapping.

    Keys merged in with ``<<: *anchor`` may still be overridden, as YAML intends.
    """

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Hashable, Any]:
        seen: dict[object, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == _MERGE_TAG:
                continue
            key = self.construct_object(key_node, deep=True)
            if not isinstance(key, Hashable):
                continue  # the base class reports unhashable keys with their position
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"duplicate key {key!r} (first written on line {seen[key]})",
                    key_node.start_mark,
                )
            seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep)


def _parse(text: str, source: str) -> object:
    """YAML text to plain data; syntax errors become ``<file>:<line>:<col>: …``."""
    try:
        # yaml.safe_load with duplicate-key detection: the loader is a SafeLoader subclass.
        return yaml.load(text, Loader=_StrictSafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
        raise ConfigError(f"{where}: YAML syntax error: {problem}") from exc
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - text.rfind("\n", 0, exc.position)
        character = f"#x{exc.character:04x}" if isinstance(exc.character, int) else "byte"
        raise ConfigError(
            f"{source}:{line}:{column}: YAML syntax error: unacceptable character {character}"
        ) from exc
    except yaml.YAMLError as exc:
        detail = " ".join(str(exc).split())
        raise ConfigError(f"{source}: YAML error: {detail}") from exc


def loads(text: str, source: str = "<string>") -> StationConfig:
    """Parse and validate configuration text; ``source`` names it in error messages.

    Raises:
        ConfigError: one line, ``<source>: <key.path>: <problem>``.
    """
    data = _parse(text, source)
    root = Where(source)
    if data is None:
        raise root.error("the file is empty; expected a mapping with radios, mocap and vehicles")
    if not isinstance(data, dict):
        raise root.error(f"the top level is {describe(data)}, expected a mapping")
    top = Table(data, root, TOP_LEVEL_KEYS)
    radios = read_radios(top)
    mocap = read_mocap(top)
    flight = read_flight(top)
    logging = read_logging(top)
    profiles = read_profiles(top, mocap)
    sim, sim_table = read_sim(top, radios)
    vehicles = read_vehicles(top, radios, profiles, mocap, flight, sim)
    mocap = check_bodies(root, vehicles, sim, flight, mocap)
    bodies = [vehicle.body for vehicle in vehicles] + [body.name for body in sim.bodies]
    faults = read_faults(sim_table, vehicles, radios, bodies)
    decks = read_decks(sim_table, vehicles)
    return StationConfig(
        source=source,
        radios=tuple(radio.config for radio in radios),
        vehicles=vehicles,
        mocap=mocap,
        profiles=profiles.by_name,
        flight=flight,
        logging=logging,
        sim=dataclasses.replace(sim, faults=faults, decks=decks),
    )


def load(path: str | os.PathLike[str]) -> StationConfig:
    """Read, parse and validate a configuration file.

    Raises:
        ConfigError: one line naming the file, for a missing or unreadable file, a YAML syntax
            error (with line:column) or any invalid value (with its key path).
    """
    source = os.fspath(path)
    try:
        with open(source, encoding="utf-8") as stream:
            text = stream.read()
    except FileNotFoundError as exc:
        raise ConfigError(f"{source}: no such file") from exc
    except IsADirectoryError as exc:
        raise ConfigError(f"{source}: is a directory, not a configuration file") from exc
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{source}: not UTF-8 text (byte {exc.start})") from exc
    except OSError as exc:
        raise ConfigError(f"{source}: cannot read: {exc.strerror or exc}") from exc
    return loads(text, source)
