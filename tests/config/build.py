"""A small valid configuration as plain data, and helpers to break it one key at a time."""

from __future__ import annotations

import copy
import re
from pathlib import Path
from typing import Any

import pytest
import yaml

from swarmctl.config import StationConfig, loads
from swarmctl.errors import ConfigError

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
SOURCE = "t.yaml"
DELETE = object()

BASE: dict[str, Any] = {
    "radios": [{"index": 0}, {"index": 1}],
    "mocap": {"server": "tcp://127.0.0.1:3883"},
    "vehicles": [
        {"name": "cf1", "uri": "radio://0/80/2M/E7E7E7E701", "start": [0.0, 0.0, 0.0]},
        {"name": "cf2", "uri": "radio://0/80/2M/E7E7E7E702", "start": [1.0, 0.0, 0.0]},
        {"name": "cf3", "uri": "radio://1/90/2M/E7E7E7E703", "start": [0.0, 1.0, 0.0]},
    ],
}

_STEP = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def _steps(path: str) -> list[str | int]:
    return [name if name else int(index) for name, index in _STEP.findall(path)]


def edit(data: dict[str, Any], path: str, value: object) -> None:
    """Set (or with ``DELETE`` remove) the value at a key path like ``vehicles[2].uri``."""
    *parents, last = _steps(path)
    node: Any = data
    for step in parents:
        if isinstance(step, str) and step not in node:
            node[step] = {}
        node = node[step]
    if value is DELETE:
        del node[last]
    else:
        node[last] = value


def build(changes: dict[str, object] | None = None) -> dict[str, Any]:
    """``BASE`` with the given key paths changed, in order."""
    data = copy.deepcopy(BASE)
    for path, value in (changes or {}).items():
        edit(data, path, value)
    return data


def load_data(data: object) -> StationConfig:
    """Validate plain data as if it had been read from ``t.yaml``."""
    return loads(yaml.safe_dump(data, sort_keys=False), SOURCE)


_LINE = re.compile(r"t\.yaml:(\d+): ([^:]+): ")


def error_of(changes: dict[str, object]) -> str:
    """The one-line ``ConfigError`` message for ``BASE`` with ``changes`` applied.

    A message with a key path also carries the line of that key (``t.yaml:12: radios[0].arc:
    …``): checked here against the YAML text (the line holds a key of the path, or a list item),
    then taken out, so the rule tables read as ``t.yaml: <key.path>: <problem>``.
    """
    text = yaml.safe_dump(build(changes), sort_keys=False)
    with pytest.raises(ConfigError) as caught:
        loads(text, SOURCE)
    message = str(caught.value)
    assert "\n" not in message
    found = _LINE.match(message)
    if found is None:
        assert message.startswith("t.yaml: "), message
        return message
    line = text.splitlines()[int(found[1]) - 1].strip()
    names = [step for step in _steps(found[2]) if isinstance(step, str)]
    assert line.startswith("-") or any(line.startswith(f"{n}:") for n in names), (message, line)
    return f"t.yaml: {message[found.end(1) + 2 :]}"
