"""Architecture rules checked mechanically with ``ast`` (design.md lessons 1, 2, 4, 8, 12).

Pure packages may not import IO, time or concurrency modules, except in their named IO shells;
each piece of the outside world has exactly one importer. The rules name modules by dotted
prefix; modules that do not exist yet are simply not checked. Which package may import which
is the import-linter ``layers`` contract in pyproject.toml (``lint-imports``), not this file.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

#: Sans-IO packages: bytes, values and ``now`` only, in every module but the IO shells below.
PURE_PACKAGES = (
    "swarmctl.protocol",
    "swarmctl.control",
    "swarmctl.core",  # the swarm's decisions: events and ``now`` in, outputs out
    "swarmctl.flight",
    "swarmctl.mocap",
    "swarmctl.sim",
    "swarmctl.scripts",
    "swarmctl.report",
    "swarmctl.recording",
    "swarmctl.config",
    "swarmctl.lab",
    "swarmctl.model",
    "swarmctl.errors",
    "swarmctl.commands",
    "swarmctl.lazy",
    "swarmctl.alerts",  # the repeat rule for alerts and log lines
    "swarmctl.radio.budget",
    "swarmctl.radio.broadcast_budget",  # what onboard mode's mocap broadcasts cost a dongle
    "swarmctl.radio.frames",  # which mocap frame goes next, its drops and its age
    "swarmctl.radio.saturation",  # which dongle falls short, and whose fault
    "swarmctl.radio.timing",  # the dongles' timing model, shared with the simulator
    "swarmctl.doctor",  # go / no-go rules over measurements; the probe is its IO shell
)
#: The modules of a pure package that do its IO; everything else there is pure.
IO_SHELLS = (
    "swarmctl.mocap.client",  # the asyncio VRPN client and its sockets
    "swarmctl.mocap.feed",
    "swarmctl.mocap.transports",
    "swarmctl.mocap.recording_file",  # VRPN recordings: the tap's writer and the reader
    "swarmctl.sim.clock",  # the wall clock the simulated dongles run on (a lock, a thread)
    "swarmctl.sim.radios",  # the real driver over simulated dongles
    "swarmctl.sim.remote",  # one simulated world served to other processes over a Unix socket
    "swarmctl.sim.shim",  # sim exec: other programs' pyusb pointed at simulated dongles
    "swarmctl.sim.usb.backend",  # the pyusb backend
    "swarmctl.sim.vrpn_server",  # the asyncio VRPN server
    "swarmctl.sim.vrpn_connections",  # its asyncio protocol objects, one per connection
    "swarmctl.sim.vrpn_replay",  # the same server replaying a recording on the loop's clock
    "swarmctl.sim.world",  # opens the two above
    "swarmctl.scripts.loader",  # YAML files
    "swarmctl.scripts.runner",  # drives a running station
    "swarmctl.report.log",  # CSV files
    "swarmctl.report.plots",  # matplotlib
    "swarmctl.recording.csv_sink",  # the asyncio CSV writer
    "swarmctl.recording.line_file",  # the flight's files
    "swarmctl.recording.preflight",  # the log directory: writable, room for the flight
    "swarmctl.config.loader",  # YAML files
    "swarmctl.config.files",
    "swarmctl.doctor.probe",  # USB, the mocap and the vehicles, measured for the doctor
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
    # sim.shim (sim exec) points other programs' pyusb backend lookups at the simulated dongles;
    # sim.remote serves the one world's backend to them over a Unix socket
    "usb": (
        "swarmctl.radio.crazyradio",
        "swarmctl.sim.usb.backend",
        "swarmctl.sim.shim",
        "swarmctl.sim.remote",
    ),
    "libusb_package": ("swarmctl.radio.crazyradio", "swarmctl.sim.shim"),
    "socket": ("swarmctl.mocap.client", "swarmctl.sim.vrpn_server", "swarmctl.sim.remote"),
    "yaml": ("swarmctl.config.loader", "swarmctl.scripts.loader"),
    "rich": ("swarmctl.ui",),
    "prompt_toolkit": ("swarmctl.ui",),
    "csv": ("swarmctl.recording", "swarmctl.report"),
    "threading": (
        "swarmctl.radio.crazyradio",
        "swarmctl.sim.usb.backend",
        "swarmctl.sim.clock",
        "swarmctl.sim.remote",  # the world on a daemon thread, a thread per client connection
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


def test_the_swarm_core_imports_no_asyncio() -> None:
    # A fresh interpreter: what importing the core pulls in, directly or through its imports.
    code = "import swarmctl.core, sys; assert 'asyncio' not in sys.modules, 'asyncio imported'"
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr


def test_there_are_modules_to_check() -> None:
    assert len(MODULES) >= 5


@pytest.mark.parametrize("shell", IO_SHELLS)
def test_each_io_shell_is_a_module_of_a_pure_package(shell: str) -> None:
    assert any(_matches(module, shell) for module, _ in MODULES), f"{shell} does not exist"
    assert any(_matches(shell, p) for p in PURE_PACKAGES), f"{shell} is in no pure package"


@pytest.mark.parametrize(("module", "tree"), MODULES, ids=[m for m, _ in MODULES])
def test_pure_packages_do_no_io(module: str, tree: ast.Module) -> None:
    if not any(_matches(module, p) for p in PURE_PACKAGES):
        return
    if any(_matches(module, shell) for shell in IO_SHELLS):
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
