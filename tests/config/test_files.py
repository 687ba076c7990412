"""Reading the file itself: missing, unreadable, not YAML, not a mapping, duplicate keys."""

from __future__ import annotations

import subprocess
import sys
from typing import TYPE_CHECKING

import pytest

import swarmctl.config
from swarmctl.config import load, loads
from swarmctl.errors import ConfigError

if TYPE_CHECKING:
    from pathlib import Path


def _error(text: str) -> str:
    with pytest.raises(ConfigError) as caught:
        loads(text, "t.yaml")
    return str(caught.value)


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nope.yaml"
    with pytest.raises(ConfigError) as caught:
        load(path)
    assert str(caught.value) == f"{path}: no such file"
    assert isinstance(caught.value.__cause__, FileNotFoundError)


def test_directory_instead_of_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as caught:
        load(tmp_path)
    assert str(caught.value) == f"{tmp_path}: is a directory, not a configuration file"


def test_unreadable_path(tmp_path: Path) -> None:
    # A path through a regular file fails with NotADirectoryError, an OSError, even as root.
    blocker = tmp_path / "file.yaml"
    blocker.write_text("radios: []\n", encoding="utf-8")
    with pytest.raises(ConfigError) as caught:
        load(blocker / "inner.yaml")
    assert str(caught.value) == f"{blocker / 'inner.yaml'}: cannot read: Not a directory"


def test_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"radios: []\n# caf\xe9\n")
    with pytest.raises(ConfigError) as caught:
        load(path)
    assert str(caught.value) == f"{path}: not UTF-8 text (byte 16)"


def test_yaml_syntax_error_gives_line_and_column() -> None:
    text = "radios:\n  - index: 0\nmocap: {server: tcp://h\nvehicles: []\n"
    assert _error(text) == "t.yaml:4:9: YAML syntax error: expected ',' or '}', but got ':'"


def test_yaml_syntax_error_in_a_block_mapping() -> None:
    text = "radios:\n  - index: 0\n   arc: 3\n"
    assert _error(text) == (
        "t.yaml:3:4: YAML syntax error: expected <block end>, but found '<block mapping start>'"
    )


def test_yaml_mapping_value_in_a_scalar() -> None:
    assert (
        _error("a: b: c\n") == "t.yaml:1:5: YAML syntax error: mapping values are not allowed here"
    )


def test_control_character_gives_line_and_column() -> None:
    text = "radios:\n  - index: 0\n  # bell \x07\n"
    assert _error(text) == "t.yaml:3:10: YAML syntax error: unacceptable character #x0007"


def test_duplicate_key_is_refused_with_its_line() -> None:
    text = "radios:\n  - index: 0\n    arc: 3\n    arc: 1\n"
    assert _error(text) == (
        "t.yaml:4:5: YAML syntax error: duplicate key 'arc' (first written on line 3)"
    )


def test_merge_keys_may_be_overridden() -> None:
    text = (
        "radios:\n"
        "  - &first {index: 0, arc: 1}\n"
        "  - <<: *first\n"
        "    index: 1\n"
        "mocap: {server: tcp://h}\n"
        "vehicles:\n"
        "  - {name: cf1, uri: radio://1/80/2M/E7E7E7E701, start: [0, 0, 0]}\n"
    )
    config = loads(text, "t.yaml")
    assert [(r.index, r.arc) for r in config.radios] == [(0, 1), (1, 1)]


def test_empty_file() -> None:
    assert _error("# nothing here\n") == (
        "t.yaml: the file is empty; expected a mapping with radios, mocap and vehicles"
    )


def test_top_level_not_a_mapping() -> None:
    assert _error("- radios\n- vehicles\n") == (
        "t.yaml: the top level is a list, expected a mapping"
    )


def test_loads_names_its_source_in_errors() -> None:
    with pytest.raises(ConfigError) as caught:
        loads("[]")
    assert str(caught.value) == "<string>: the top level is a list, expected a mapping"


def test_the_schema_alone_does_not_import_yaml() -> None:
    code = "import sys, swarmctl.config; assert 'yaml' not in sys.modules; swarmctl.config.load"
    code += "; assert 'yaml' in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True, timeout=30)


def test_unknown_attribute_of_the_package() -> None:
    with pytest.raises(AttributeError, match="has no attribute 'lode'"):
        _ = swarmctl.config.lode  # type: ignore[attr-defined]


def test_a_semantic_error_names_the_line_of_its_key() -> None:
    text = (
        "radios:\n"
        "  - index: 0\n"
        "mocap:\n"
        "  server: tcp://127.0.0.1:3883\n"
        "vehicles:\n"
        "  - name: cf1\n"
        "    uri: radio://0/80/2M/E7E7E7E701\n"
        "    start: [0, 0, 0]\n"
        "  - name: cf2\n"
        "    start: [1, 0, 0]\n"
        "    uri: radio://0/130/2M/E7E7E7E702\n"
    )
    assert _error(text) == "t.yaml:11: vehicles[1].uri: channel 130 is out of range 0-125"


def test_a_missing_key_names_the_line_of_the_mapping_that_lacks_it() -> None:
    text = "radios: [{index: 0}]\nmocap: {server: tcp://127.0.0.1:3883}\nvehicles:\n  - name: cf1\n"
    assert _error(text) == "t.yaml:4: vehicles[0].uri: missing required key"  # the item's line


def test_a_merged_key_names_the_line_it_was_written_on() -> None:
    text = (
        "radios:\n"
        "  - &dongle {index: 0, arc: 99}\n"
        "  - {<<: *dongle, index: 1}\n"
        "mocap: {server: tcp://127.0.0.1:3883}\n"
        "vehicles: [{name: cf1, uri: radio://0/80/2M/E7E7E7E701, start: [0, 0, 0]}]\n"
    )
    assert _error(text) == "t.yaml:2: radios[0].arc: 99 is out of range 0-15"
