"""One simulated world shared by several processes: the USB backend over a Unix socket.

``sim exec`` builds the world (dongles, Crazyflies, VRPN server) once, in its own process, and
serves its simulated pyusb backend on a Unix socket (``serve_backend``); each program it starts
gets a ``RemoteUsbBackend`` that forwards every pyusb backend call there. The transfers still
take their modelled time — the server's wall clock sleeps inside the call, as in process — and
every program sees the same vehicles, also across the steps of a shell script.
"""

from __future__ import annotations

from swarmctl.sim.remote.client import RemoteUsbBackend
from swarmctl.sim.remote.server import BackendServer, serve_backend

__all__ = ["BackendServer", "RemoteUsbBackend", "serve_backend"]
