"""The ``sim exec`` shim: unmodified programs drive the simulated dongles instead of USB.

``swarmctl sim exec CONFIG -- COMMAND`` starts COMMAND with this directory first on its
``PYTHONPATH`` and the configuration's path in ``SWARMCTL_SIM_CONFIG``. Python imports the
``sitecustomize`` module found here at start-up, before the program's own code; it connects to
the world ``sim exec`` runs (``SWARMCTL_SIM_SOCKET``: simulated Crazyradios, Crazyflies and the
VRPN server, on the wall clock, in the ``sim exec`` process) and makes the pyusb backend lookups
that cflib uses —
``libusb_package.get_libusb1_backend()`` and ``usb.backend.libusb1.get_backend()`` — return the
simulated backend. That substitution is the one place swarmctl replaces a function of another
library, because a program we do not control offers no other way in (design.md lesson 6 keeps
it out of swarmctl itself, which takes backends as arguments). If the simulation cannot be built
the child stops at once with exit code 70, so a failure never falls through to real hardware.
"""

from __future__ import annotations

from pathlib import Path

from swarmctl.sim.shim.install import InstalledSimulation, install

__all__ = [
    "CONFIG_VARIABLE",
    "SHIM_DIRECTORY",
    "SOCKET_VARIABLE",
    "VRPN_VARIABLE",
    "InstalledSimulation",
    "install",
]

#: The directory to put first on the child's ``PYTHONPATH`` (it holds ``sitecustomize.py``).
SHIM_DIRECTORY = Path(__file__).resolve().parent
#: Environment variable naming the configuration file (an absolute path).
CONFIG_VARIABLE = "SWARMCTL_SIM_CONFIG"
#: Environment variable: ``0`` leaves the simulated VRPN server out.
VRPN_VARIABLE = "SWARMCTL_SIM_VRPN"
#: Environment variable naming the world's backend socket (``sim exec`` serves one).
SOCKET_VARIABLE = "SWARMCTL_SIM_SOCKET"
