"""The simulated vehicle's TOC against the firmware's own (shared/reference/firmware-toc.md).

Every parameter and log variable of the core groups the reference lists must be answered with
the firmware's type, RO/RW, persistent and core flags and default value, except the names
``toc_params.DIFFERENT`` and ``toc_logs.LEFT_OUT`` give a reason for (docs/sim.md lists them
too). The reference lives beside the repository (``$REPO/../shared``); without it the test is
skipped and says where it looked.
"""

from __future__ import annotations

import re
import struct
from pathlib import Path

import pytest

from swarmctl import protocol as p
from swarmctl.sim.firmware.param_table import FirmwareBuild
from swarmctl.sim.firmware.toc_logs import LEFT_OUT
from swarmctl.sim.firmware.toc_params import DIFFERENT
from tests.sim._firmware_host import make_vehicle

REPO = Path(__file__).resolve().parents[2]
CANDIDATES = [
    base / "shared" / "reference" / "firmware-toc.md" for base in (REPO.parent, REPO.parents[1])
]
CORE_GROUPS = frozenset(
    [
        "stabilizer",
        "stateEstimate",
        "stateEstimateZ",
        "kalman",
        "ctrltarget",
        "controller",
        "ctrlMel",
        "posCtl",
        "posCtlPid",
        "velCtlPid",
        "pid_rate",
        "pid_attitude",
        "motor",
        "pm",
        "radio",
        "sys",
        "supervisor",
        "health",
        "extrx",
        "locSrv",
        "commander",
        "flightmode",
        "hlCommander",
        "ring",
        "led",
        "deck",
        "memTst",
        "system",
        "firmware",
        "cpu",
    ]
)
_TYPES = {
    "uint8_t": "U8",
    "int8_t": "I8",
    "uint16_t": "U16",
    "int16_t": "I16",
    "uint32_t": "U32",
    "int32_t": "I32",
    "float": "FLOAT",
}
_LOG_TYPES = {
    "U8": "UINT8",
    "I8": "INT8",
    "U16": "UINT16",
    "I16": "INT16",
    "U32": "UINT32",
    "I32": "INT32",
    "FLOAT": "FLOAT",
}


def _reference() -> str:
    for path in CANDIDATES:
        if path.exists():
            return path.read_text(encoding="utf-8")
    pytest.skip(f"the firmware TOC reference is not here: {', '.join(map(str, CANDIDATES))}")


def _observed_params(text: str) -> dict[str, tuple[str, bool, bool, bool, str | None]]:
    rows = re.findall(
        r"^\| `([\w.]+)`\*? \| (\w+) \| (R[OW]) \| (P?) *\| (C?) *\| (\S+) \|$", text, re.M
    )
    return {
        name: (_TYPES[kind], access == "RO", persistent == "P", core == "C", default)
        for name, kind, access, persistent, core, default in rows
        if name.split(".")[0] in CORE_GROUPS
    }


def _platform(text: str, heading: str) -> list[tuple[str, str, str]]:
    """(name, type, flags) from a "Names the native build does not answer" list."""
    section = text.split("## Names the native build does not answer", 1)[1]
    section = section.split("## Mainline", 1)[0].split(heading, 1)[1]
    section = re.split(r"\n[A-Z][a-z ]+:\n", section, maxsplit=1)[0]
    found = []
    for group, body in re.findall(r"^- \*\*(\w+)\*\*: (.*)$", section, re.M):
        if group not in CORE_GROUPS:
            continue
        for name, kind, flags in re.findall(r"`(\w+)`\*? \((\w+)(?:, ([^)]*))?\)", body):
            found.append((f"{group}.{name}", _TYPES[kind], flags))
    return found


def _stock() -> tuple[dict[str, p.ParamTypeByte], dict[str, object], dict[str, p.LogType]]:
    _, vehicle = make_vehicle(build=FirmwareBuild())
    store = vehicle.params
    kinds = {i.complete_name: p.ParamTypeByte.from_byte(i.type_byte) for i in store.toc_items}
    values = {name: store.get(name) for name in kinds}
    logs = {i.complete_name: p.LogType(i.type_byte) for i in vehicle.log.toc_items}
    return kinds, values, logs


def _same_value(expected: str, got: object) -> bool:
    if isinstance(got, float):
        as_float32 = struct.unpack("<f", struct.pack("<f", float(expected)))[0]
        return got == pytest.approx(as_float32, rel=1e-6, abs=1e-12)
    return got == int(expected)


def test_every_core_parameter_has_the_firmware_type_flags_and_default() -> None:
    text = _reference()
    kinds, values, _ = _stock()
    wrong = []
    for name, (kind, read_only, persistent, core, default) in _observed_params(text).items():
        got = kinds.get(name)
        if got is None:
            wrong.append(f"{name}: not answered")
            continue
        flags = (got.param_type.name, got.read_only, got.extended, got.core)
        if flags != (kind, read_only, persistent, core):
            wrong.append(f"{name}: {flags} != {(kind, read_only, persistent, core)}")
        if name not in DIFFERENT and default is not None and not _same_value(default, values[name]):
            wrong.append(f"{name}: default {values[name]} != {default}")
    for name, kind, flags in _platform(text, "Parameters:"):
        got = kinds.get(name)
        expected = (kind, "RO" in flags, "P" in flags.split(), "C" in flags.split())
        if got is None or (
            (got.param_type.name, got.read_only, got.extended, got.core) != expected
        ):
            wrong.append(f"{name}: {got} != {expected}")
    assert not wrong, "\n".join(wrong)


def test_every_core_log_variable_is_answered_with_the_firmware_type() -> None:
    text = _reference()
    _, _, logs = _stock()
    observed = re.findall(r"^\| `([\w.\[\]]+)`\*? \| (\w+) \|$", text, re.M)
    expected = [(n, _TYPES[t]) for n, t in observed if n.split(".")[0] in CORE_GROUPS]
    expected += [(n, t) for n, t, _ in _platform(text, "Log variables:")]
    wrong = []
    for name, kind in expected:
        if name in LEFT_OUT:
            assert name not in logs, f"{name} is listed as left out but answered"
            continue
        got = logs.get(name)
        if got is None or got.name != _LOG_TYPES[kind]:
            wrong.append(f"{name}: {got} != {kind}")
    assert not wrong, "\n".join(wrong)


def test_the_deliberate_exceptions_are_documented() -> None:
    docs = (REPO / "docs" / "sim.md").read_text(encoding="utf-8")
    undocumented = [name for name in (*DIFFERENT, *LEFT_OUT) if f"`{name}`" not in docs]
    assert not undocumented


def test_the_stock_vehicle_has_no_sim_group_and_the_option_adds_it() -> None:
    kinds, _, _ = _stock()
    assert not [name for name in kinds if name.startswith("sim.")]
    _, vehicle = make_vehicle(build=FirmwareBuild(every_type_group=True))
    assert vehicle.parameter("sim.i64") == -(2**40)
