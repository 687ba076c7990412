"""``python -m swarmctl.sim.remote CONFIG SOCKET [--vrpn-port N]``: a world in its own process.

Builds CONFIG's world with its VRPN server (``host_world``), serves the dongles on SOCKET,
prints ``ready HOST:PORT`` (the VRPN server's address) on stdout and runs until its stdin
closes — the parent exited or let it go — so it never outlives the program it serves. A
failure to start is one ``error: …`` line and exit code 1.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from swarmctl.errors import SwarmctlError


def main() -> int:
    """Serve until stdin closes; the exit code says whether the world started."""
    parser = argparse.ArgumentParser(prog="python -m swarmctl.sim.remote")
    parser.add_argument("config")
    parser.add_argument("socket")
    parser.add_argument("--vrpn-port", type=int, default=None)
    args = parser.parse_args()
    from swarmctl.config import load
    from swarmctl.sim.remote.host import host_world
    from swarmctl.sim.remote.server import serve_backend

    try:
        world = host_world(load(args.config), vrpn=True, vrpn_port=args.vrpn_port)
        with serve_backend(world.backend, Path(args.socket)):
            sys.stdout.write(f"ready {world.vrpn_address}\n")
            sys.stdout.flush()
            sys.stdin.read()
    except SwarmctlError as exc:
        sys.stdout.write(f"error: {exc}\n")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
