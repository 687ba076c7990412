"""``swarmctl sim exec CONFIG -- COMMAND ...``: run a program against the simulated hardware.

This process builds CONFIG's simulated world once — dongles and Crazyflies on the wall clock,
and the simulated VRPN server on the configured mocap port (``--no-vrpn`` leaves it out) — and
serves the dongles' pyusb backend on a Unix socket in a private directory
(``swarmctl.sim.remote``). COMMAND — a cflib script, cfclient, a shell script running several
programs, anything that finds its Crazyradio through pyusb — runs unmodified in a child process
whose ``PYTHONPATH`` starts with the shim directory (``swarmctl.sim.shim``): every Python process
it starts gets the simulated dongles wherever it asks pyusb for a backend, all of them the same
world, which keeps its state from one step of the command to the next. "Test your cflib scripts
before you fly" (docs/sim.md). The exit code is COMMAND's.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from swarmctl.cli import EXIT_USAGE, add_common_options

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

__all__ = ["child_environment", "register_exec", "run_exec"]

#: Exit code when COMMAND cannot be started (as shells use).
EXIT_NOT_FOUND = 127


def child_environment(
    parent: Mapping[str, str], config_path: str, *, vrpn: bool, socket: Path | None = None
) -> dict[str, str]:
    """The child's environment: shim and swarmctl first on ``PYTHONPATH``, the config named,
    and the world's backend socket (without one, each child builds a world of its own)."""
    import swarmctl
    from swarmctl.sim.shim import CONFIG_VARIABLE, SHIM_DIRECTORY, SOCKET_VARIABLE, VRPN_VARIABLE

    source_root = str(Path(swarmctl.__file__).resolve().parent.parent)
    entries = [str(SHIM_DIRECTORY), source_root]
    existing = parent.get("PYTHONPATH")
    if existing:
        entries.append(existing)
    env = dict(parent)
    env["PYTHONPATH"] = os.pathsep.join(entries)
    env[CONFIG_VARIABLE] = str(Path(config_path).resolve())
    env[VRPN_VARIABLE] = "1" if vrpn else "0"
    if socket is None:
        env.pop(SOCKET_VARIABLE, None)
    else:
        env[SOCKET_VARIABLE] = str(socket)
    return env


def _split(words: Sequence[str]) -> tuple[list[str], list[str]]:
    """(our options, COMMAND) from the words after CONFIG: options come before ``--``."""
    words = list(words)
    if "--" not in words:
        return [], words
    cut = words.index("--")
    return words[:cut], words[cut + 1 :]


def run_exec(args: argparse.Namespace) -> int:
    """Validate CONFIG, run COMMAND in the simulated environment, return its exit code.

    Raises:
        ConfigError: the configuration is missing or invalid.
        MocapError: the VRPN port is taken.
        SwarmctlError: the simulated world did not start.
    """
    from swarmctl.config import load

    config = load(args.config)  # fail here, with the usual one-line error, not in a child
    options, command = _split(args.command)
    unknown = [word for word in options if word != "--no-vrpn"]
    if unknown or not command:
        problem = f"unknown option {unknown[0]}" if unknown else "give a COMMAND after --"
        print(f"swarmctl sim exec: error: {problem}", file=sys.stderr)
        return EXIT_USAGE
    vrpn = not (args.no_vrpn or "--no-vrpn" in options)
    from swarmctl.sim.remote import serve_backend
    from swarmctl.sim.remote.host import host_world
    from swarmctl.sim.shim.install import announcement

    world = host_world(config, vrpn=vrpn)
    with tempfile.TemporaryDirectory(prefix="swarmctl-sim-") as private:  # mode 0700
        socket = Path(private) / "usb"
        with serve_backend(world.backend, socket):
            sys.stderr.write(announcement(world.config, world.vrpn_address))
            sys.stderr.flush()
            env = child_environment(os.environ, args.config, vrpn=vrpn, socket=socket)
            try:
                completed = subprocess.run(command, env=env, check=False)
            except FileNotFoundError:
                print(f"swarmctl sim exec: error: {command[0]}: command not found", file=sys.stderr)
                return EXIT_NOT_FOUND
    code = completed.returncode
    return 128 - code if code < 0 else code  # killed by signal N: 128 + N, as shells report


def register_exec(actions: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``sim exec``."""
    parser = actions.add_parser(
        "exec",
        help="run a program (e.g. a cflib script) against the simulated dongles and vehicles",
        description=(
            "Run COMMAND with CONFIG's simulated Crazyradios and Crazyflies in place of USB, on "
            "the wall clock, and the simulated VRPN server on the configured mocap port. "
            "Programs find the dongles through pyusb as usual (cflib does). Exit code: "
            "COMMAND's."
        ),
        usage="swarmctl sim exec [--no-vrpn] CONFIG -- COMMAND [ARG ...]",
    )
    add_common_options(parser)
    parser.add_argument("config", metavar="CONFIG", help="a station configuration")
    parser.add_argument(
        "--no-vrpn", action="store_true", help="do not start the simulated VRPN server"
    )
    # Everything after CONFIG; ``_split`` takes our own options off the front, up to "--".
    parser.add_argument(
        "command", nargs=argparse.REMAINDER, metavar="COMMAND", help="the program to run"
    )
    parser.set_defaults(run=run_exec)
