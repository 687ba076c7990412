"""Architecture rules checked mechanically with ``ast`` (design.md lessons 1, 2, 4, 8, 12).

Pure packages may not import IO, time or concurrency modules; each piece of the outside world
has exactly one importer. The rules name modules by dotted prefix; modules that do not exist yet
are simply not checked.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

#: Sans-IO code: bytes, values and ``now`` only.
PURE_PREFIXES = (
    "swarmctl.protocol",
    "swarmctl.control",
    "swarmctl.flight",
    "swarmctl.mocap.codec",  # the package and its private modules
    "swarmctl.mocap.frames",
    "swarmctl.mocap.bodies",
    "swarmctl.mocap.session",  # one client connection's logic, sans-IO
    "swarmctl.sim.vrpn_reports",  # what the simulated VRPN server says each tick
    "swarmctl.radio.budget",  # the radio budget estimate is arithmetic over a config
    "swarmctl.config.profiles",
    # the simulated dongle's firmware, radio, timing and fault models take ``now`` arguments;
    # only sim/usb/backend.py (the pyusb backend) touches pyusb, a lock and the clock
    "swarmctl.sim.usb.descriptors",
    "swarmctl.sim.usb.dongle",
    "swarmctl.sim.usb.faults",
    "swarmctl.sim.usb.radio",
    "swarmctl.sim.usb.timing",
    "swarmctl.sim.dynamics",
    "swarmctl.sim.onboard",
    # the rest of the simulated vehicle (physics, firmware control, supervisor, numba glue):
    # time is the ``now``/``t`` argument everywhere
    "swarmctl.sim.boot",
    "swarmctl.sim.estimator",
    "swarmctl.sim.jit",
    "swarmctl.sim.kernel_params",
    "swarmctl.sim.kernels",
    "swarmctl.sim.params",
    "swarmctl.sim.pid",
    "swarmctl.sim.state",
    "swarmctl.sim.supervisor",
    "swarmctl.sim.swarm",
    "swarmctl.sim.telemetry",
    "swarmctl.sim.firmware",  # the simulated firmware's services: ``now`` only
    "swarmctl.sim.fleet",
    "swarmctl.model",
    "swarmctl.errors",
    "swarmctl.lazy",
    "swarmctl.alerts",  # the repeat rule for alerts and log lines
    "swarmctl.radio.saturation",  # which dongle falls short, and whose fault
    # scripted flights and flight reports: arithmetic over records and times
    "swarmctl.scripts.schema",
    "swarmctl.scripts.hand",
    "swarmctl.scripts.expectations",
    "swarmctl.report.metrics",
    "swarmctl.report.analysis",
    # classroom exercises: numpy maths, randomness from an injected Generator
    "swarmctl.lab",
)
BANNED_IN_PURE = (
    "asyncio",
    "time",
    "socket",
    "threading",
    "usb",
    "yaml",
    "rich",
    "prompt_toolkit",
    "concurrent",
    "selectors",
)

#: External module → the only module prefixes allowed to import it.
SOLE_IMPORTERS: dict[str, tuple[str, ...]] = {
    # sim.shim (sim exec) points other programs' pyusb backend lookups at the simulated dongles
    "usb": ("swarmctl.radio.crazyradio", "swarmctl.sim.usb.backend", "swarmctl.sim.shim"),
    "libusb_package": ("swarmctl.radio.crazyradio", "swarmctl.sim.shim"),
    "socket": ("swarmctl.mocap.client", "swarmctl.sim.vrpn_server"),
    "yaml": ("swarmctl.config.loader", "swarmctl.scripts.loader"),
    "rich": ("swarmctl.ui",),
    "prompt_toolkit": ("swarmctl.ui",),
    "csv": ("swarmctl.recording", "swarmctl.report"),
    "threading": (
        "swarmctl.radio.crazyradio",
        "swarmctl.sim.usb.backend",
        "swarmctl.sim.clock",
        "swarmctl.sim.shim",  # the sim exec child runs the simulated world on a daemon thread
    ),
    "matplotlib": ("swarmctl.report.plots",),
}


def _modules() -> list[tuple[str, ast.Module]]:
    found = []
    for path in sorted((SRC / "swarmctl").rglob("*.py")):
        rel = path.relative_to(SRC).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts.pop()
        found.append((".".join(parts), ast.parse(path.read_text(encoding="utf-8"))))
    return found


def _imports(tree: ast.Module) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def _matches(module: str, prefix: str) -> bool:
    return module == prefix or module.startswith(prefix + ".")


MODULES = _modules()


def test_there_are_modules_to_check() -> None:
    assert len(MODULES) >= 5


@pytest.mark.parametrize(("module", "tree"), MODULES, ids=[m for m, _ in MODULES])
def test_pure_packages_do_no_io(module: str, tree: ast.Module) -> None:
    if not any(_matches(module, p) for p in PURE_PREFIXES):
        return
    bad = sorted(
        name for name in _imports(tree) if any(_matches(name, banned) for banned in BANNED_IN_PURE)
    )
    assert not bad, f"{module} is pure but imports {bad}"


@pytest.mark.parametrize(("module", "tree"), MODULES, ids=[m for m, _ in MODULES])
def test_each_outside_world_has_one_importer(module: str, tree: ast.Module) -> None:
    for name in _imports(tree):
        for external, allowed in SOLE_IMPORTERS.items():
            if _matches(name, external):
                assert any(_matches(module, a) for a in allowed), (
                    f"{module} imports {name}; only {allowed} may"
                )


@pytest.mark.parametrize(("module", "tree"), MODULES, ids=[m for m, _ in MODULES])
def test_only_the_cli_reads_argv_and_environment(module: str, tree: ast.Module) -> None:
    if _matches(module, "swarmctl.cli") or _matches(module, "swarmctl.sim.shim"):
        return
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            pair = (node.value.id, node.attr)
            assert pair not in {("os", "environ"), ("sys", "argv"), ("os", "getenv")}, (
                f"{module} reads {pair[0]}.{pair[1]}"
            )


@pytest.mark.parametrize(("module", "tree"), MODULES, ids=[m for m, _ in MODULES])
def test_no_vanilla_exceptions(module: str, tree: ast.Module) -> None:
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call):
            func = node.exc.func
            assert not (isinstance(func, ast.Name) and func.id == "Exception"), (
                f"{module} raises a bare Exception"
            )
