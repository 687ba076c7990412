"""Python start-up hook of ``swarmctl sim exec`` children (see ``swarmctl.sim.shim``).

Python imports the first ``sitecustomize`` on ``sys.path`` while it starts; ``sim exec`` puts
this directory first. With ``SWARMCTL_SIM_CONFIG`` set, the simulated hardware is installed
before the program runs; any failure ends the process (exit 70) instead of letting it reach real
USB. Afterwards the next ``sitecustomize`` on the path, if any, still runs, so the shim hides
nothing the environment already customised.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys

_EXIT_SOFTWARE = 70


def _install() -> None:
    config = os.environ.get("SWARMCTL_SIM_CONFIG")
    if not config:
        return
    try:
        from swarmctl.sim.shim.install import install

        socket_path = os.environ.get("SWARMCTL_SIM_SOCKET") or None
        install(
            config,
            vrpn=os.environ.get("SWARMCTL_SIM_VRPN", "1") != "0",
            announce=socket_path is None,  # ``sim exec`` announces its world once itself
            socket_path=socket_path,
        )
    except Exception as exc:  # noqa: BLE001 - any failure must stop the child before USB
        sys.stderr.write(f"swarmctl sim exec: cannot start the simulation: {exc}\n")
        sys.stderr.flush()
        os._exit(_EXIT_SOFTWARE)


def _chain() -> None:
    """Run the ``sitecustomize`` this one shadows, if there is one."""
    here = os.path.dirname(os.path.abspath(__file__))
    others = [p for p in sys.path if os.path.abspath(p or os.curdir) != here]
    spec = importlib.machinery.PathFinder.find_spec("sitecustomize", others)
    if spec is None or spec.loader is None or spec.origin == os.path.abspath(__file__):
        return
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)


_install()
_chain()
