"""What serving the simulated dongles over ``sim exec``'s Unix socket costs per transfer.

The same ping loop (our Crazyradio driver: one bulk OUT + one bulk IN per transaction, one
simulated vehicle) runs against the simulated backend twice: in this process, and in a server
process reached through ``RemoteUsbBackend`` — the path every ``sim exec`` program now takes.
Two clocks:

* ``manual``: transfers take no real time, so the figure is the pure cost per transaction
  (simulator + driver, plus the socket round trips when remote);
* ``wall``: transfers take their modelled time (a PA ping ≈ 2 ms), what a program feels.

Reported: µs per transaction and the remote / in-process ratio for each clock.

Run: ``.venv/bin/python tools/bench/bench_remote_usb.py [--transactions 3000]``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from swarmctl.config import loads
from swarmctl.model import DataRate
from swarmctl.radio.crazyradio import Crazyradio
from swarmctl.sim.clock import ManualClock, WallClock
from swarmctl.sim.radios import simulated_radios

CONFIG = """
radios: [{index: 0}]
mocap: {server: tcp://127.0.0.1:3883}
vehicles: [{name: cf1, uri: radio://0/80/2M/E7E7E7E7E7, start: [0, 0, 0]}]
"""


def _backend(clock_kind: str) -> object:
    clock = ManualClock() if clock_kind == "manual" else WallClock()
    return simulated_radios(loads(CONFIG, "bench.yaml"), lockstep=False, clock=clock).backend


def _pings(backend: object, count: int) -> float:
    """Seconds per transaction over ``count`` pings (after 200 to warm up)."""
    radio = Crazyradio.open(backend=backend)
    try:
        radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
        for _ in range(200):
            radio.send(b"\xff")
        start = time.perf_counter()
        for _ in range(count):
            radio.send(b"\xff")
        return (time.perf_counter() - start) / count
    finally:
        radio.close()


def _serve(socket_path: str, clock_kind: str) -> None:
    from swarmctl.sim.remote import serve_backend

    with serve_backend(_backend(clock_kind), Path(socket_path)):  # type: ignore[arg-type]
        print("ready", flush=True)
        sys.stdin.read()  # until the parent closes our stdin


def _remote(clock_kind: str, count: int) -> float:
    from swarmctl.sim.remote import RemoteUsbBackend

    with tempfile.TemporaryDirectory(prefix="swarmctl-bench-") as private:
        path = Path(private) / "usb"
        server = subprocess.Popen(
            [sys.executable, __file__, "--serve", str(path), "--clock", clock_kind],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        )  # fmt: skip
        try:
            assert server.stdout is not None
            if server.stdout.readline().strip() != "ready":
                raise SystemExit("the backend server did not start")
            return _pings(RemoteUsbBackend(path), count)
        finally:
            assert server.stdin is not None
            server.stdin.close()
            server.wait(timeout=30)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--transactions", type=int, default=3000)
    parser.add_argument("--serve", metavar="SOCKET", help=argparse.SUPPRESS)
    parser.add_argument("--clock", choices=("manual", "wall"), default="manual")
    args = parser.parse_args()
    if args.serve:
        _serve(args.serve, args.clock)
        return
    report = {}
    for clock_kind in ("manual", "wall"):
        count = args.transactions if clock_kind == "manual" else args.transactions // 3
        local = _pings(_backend(clock_kind), count)
        remote = _remote(clock_kind, count)
        report[clock_kind] = {
            "in_process_us": round(local * 1e6, 1),
            "remote_us": round(remote * 1e6, 1),
            "added_us": round((remote - local) * 1e6, 1),
            "ratio": round(remote / local, 2),
        }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
