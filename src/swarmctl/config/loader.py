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
from collections.abc import Hashable, Sequence
from types import MappingProxyType
from typing import Any

import yaml

from swarmctl.config._node import Table, Where, describe
from swarmctl.config._sections import read_flight, read_logging, read_mocap, read_radios
from swarmctl.config._sim import read_decks, read_faults, read_sim
from swarmctl.config._vehicles import (
    check_bodies,
    read_control_mode,
    read_profiles,
    read_vehicles,
)
from swarmctl.config.files import read_small_text
from swarmctl.config.schema import StationConfig
from swarmctl.errors import ConfigError

__all__ = ["TOP_LEVEL_KEYS", "key_lines", "load", "loads"]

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


def _parse(text: str, source: str) -> tuple[object, dict[str, int]]:
    """YAML text to plain data and the line of every key path; syntax errors become
    ``<file>:<line>:<col>: …``."""
    try:
        # yaml.safe_load with duplicate-key detection (the loader is a SafeLoader subclass),
        # keeping the node tree for the lines.
        loader = _StrictSafeLoader(text)
        try:
            node = loader.get_single_node()
            data = None if node is None else loader.construct_document(node)
        finally:
            loader.dispose()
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
    return data, {} if node is None else key_lines(node)


def key_lines(node: yaml.Node) -> dict[str, int]:
    """The line of every key path in a composed YAML document (``vehicles[2].uri`` → 12)."""
    lines: dict[str, int] = {}
    _record_lines(node, "", lines)
    return lines


def _record_lines(node: yaml.Node, path: str, lines: dict[str, int]) -> None:
    """Note the line of every key and list item below ``node`` (paths as ``Where`` spells them).

    Keys merged in with ``<<: *anchor`` get the anchor's lines unless written here too.
    """
    if isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            here = f"{path}[{index}]"
            lines[here] = item.start_mark.line + 1
            _record_lines(item, here, lines)
    elif isinstance(node, yaml.MappingNode):
        merged: list[yaml.Node] = []
        for key_node, value_node in node.value:
            if key_node.tag == _MERGE_TAG:
                merged.append(value_node)
                continue
            if not isinstance(key_node, yaml.ScalarNode):
                continue
            here = f"{path}.{key_node.value}" if path else str(key_node.value)
            lines[here] = key_node.start_mark.line + 1
            _record_lines(value_node, here, lines)
        for source in merged:
            inherited: dict[str, int] = {}
            for part in source.value if isinstance(source, yaml.SequenceNode) else [source]:
                _record_lines(part, path, inherited)
            for key, line in inherited.items():
                lines.setdefault(key, line)


def _override(data: object, setting: str, source: str) -> object:
    """``data`` with one ``KEY.PATH=VALUE`` (``vehicles[0].gains.profile=tuned``) written in.

    The value is read as YAML (``3``, ``true``, ``[1, 2]``, ``{base: default}``); mappings on
    the way are made when missing. The result is validated like the file itself.

    Raises:
        ConfigError: for a setting without ``=`` or a path that does not fit the data.
    """
    key, sep, raw = setting.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set {setting!r}: expected KEY.PATH=VALUE, e.g. control.profile=tuned")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError as exc:
        raise ConfigError(f"--set {key}: the value is not valid YAML: {raw!r}") from exc
    parts = [p for part in key.strip().split(".") for p in part.replace("]", "").split("[")]
    root = {} if data is None else data
    node = root
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        if isinstance(node, list) and part.isdigit() and int(part) < len(node):
            index: int | str = int(part)
        elif isinstance(node, dict) and part and not part.isdigit():
            index = part
            if not last and not isinstance(node.get(part), dict | list):
                node[part] = {}
        else:
            where = ".".join(parts[:depth]) or "the top level"
            raise ConfigError(f"{source}: --set {key}: {part!r} does not fit {where}")
        if last:
            node[index] = value  # type: ignore[index]
        else:
            node = node[index]  # type: ignore[index]
    return root


def loads(text: str, source: str = "<string>", overrides: Sequence[str] = ()) -> StationConfig:
    """Parse and validate configuration text; ``source`` names it in error messages.

    ``overrides`` are ``KEY.PATH=VALUE`` settings applied to the text's data before it is
    validated (``swarmctl campaign --set``); an error they cause names the key path as usual.

    Raises:
        ConfigError: one line, ``<source>: <key.path>: <problem>``.
    """
    data, lines = _parse(text, source)
    for setting in overrides:
        data = _override(data, setting, source)
    root = Where(source, lines=MappingProxyType(lines))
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
        control=read_control_mode(top),
    )


def load(path: str | os.PathLike[str], overrides: Sequence[str] = ()) -> StationConfig:
    """Read, parse and validate a configuration file.

    Raises:
        ConfigError: one line naming the file, for a missing or unreadable file, one that is not
            a regular file or is over 1 MB (config/files.py), a YAML syntax error (with
            line:column) or any invalid value (with its key path).
    """
    source = os.fspath(path)
    return loads(read_small_text(source, "configuration file"), source, overrides)
