"""Radio link layer benchmark: vehicles per dongle at 100 Hz, and link throughput against cflib.

Part 1 — **how many vehicles one dongle serves at a 100 Hz setpoint rate**, on the virtual-time
loop against the calibrated dongle model (docs/radio.md "Timing model") and the
simulated Crazyflie firmware. A tick counts as *served* when every vehicle's setpoint of that
tick was acked before the next tick began and no reply was rejected as stale or misdelivered
(safelink ``rejected_replies``). Reported per vehicle count: ticks served, the achieved setpoint
rate per vehicle (min/mean — the explicit degradation), superseded setpoints, rejected replies.
Targets: Crazyradio PA ≥ 3 vehicles at ≥ 99 %, Crazyradio 2.0 (inline mode) ≥ 10.

Part 2 — **link throughput and CPU per packet against cflib** driving the same simulated dongle
and firmware on the wall clock: the connect-time TOC download of one vehicle (log + param TOCs,
152 request/reply exchanges, no cache). Ours runs the scheduler and ``VehicleConnection`` in this
process; cflib 0.1.34 runs unmodified in a child with the ``sim exec`` shim (its ``connected``
callback fires after exactly these TOCs). Each side connects twice and the second connect is
measured (imports, JIT and first-use costs excluded). Both processes carry the same simulator,
so their CPU times include it alike. Reported: exchanges/s, radio transactions/s and per
exchange, CPU µs per transaction and per exchange. Target: ≥ 2× cflib's exchanges/s at ≤ ½ its
CPU per exchange.

Run: ``.venv/bin/python tools/bench/bench_radio.py [--seconds 5] [--skip-cflib]``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from swarmctl.cli.sim_exec import child_environment
from swarmctl.config import loads
from swarmctl.protocol import Rpyt, to_packet
from swarmctl.radio.setup import open_schedulers
from swarmctl.runtime import run_lockstep, run_realtime
from swarmctl.sim.radios import simulated_radios
from swarmctl.vehicle import VehicleConnection

TICK_S = 0.01


def station_yaml(vehicles: int, model: str, channel: int = 80) -> str:
    """One dongle, ``vehicles`` Crazyflies on one channel with consecutive addresses."""
    lines = ["radios:", "  - index: 0", "mocap:", "  server: tcp://127.0.0.1:3883", "vehicles:"]
    lines += [
        f"  - {{name: cf{i + 1}, uri: radio://0/{channel}/2M/E7E7E7E7{i + 1:02X}, "
        f"start: [{(i % 5) * 0.5 - 1.0}, {(i // 5) * 0.5 - 1.0}, 0.0]}}"
        for i in range(vehicles)
    ]
    lines += ["sim:", "  seed: 7", f"  dongle_model: {model}"]
    return "\n".join(lines) + "\n"


@dataclass(frozen=True, slots=True)
class TickResult:
    """One vehicle count on one dongle model."""

    model: str
    vehicles: int
    served: float
    rate_min_hz: float
    rate_mean_hz: float
    superseded: int
    rejected: int
    busy: float


async def _tick_run(vehicles: int, model: str, seconds: float) -> TickResult:
    config = loads(station_yaml(vehicles, model))
    sim = simulated_radios(config, lockstep=True)
    loop = asyncio.get_running_loop()
    async with open_schedulers(config, backend=sim.backend, executor=sim.executor) as radios:
        sched = radios[0]
        links = sched.links
        for link in links:
            await link.wait_ready()
        ticks = round(seconds / TICK_S)
        served = 0
        start = loop.time()
        previous = [(link.statistics().setpoints_sent, 0) for link in links]
        for tick in range(ticks + 1):
            if tick:
                snapshots = [link.statistics() for link in links]
                now = [(s.setpoints_sent, s.rejected_replies) for s in snapshots]
                ok = all(
                    sent == prev_sent + 1 and rejected == prev_rejected
                    for (sent, rejected), (prev_sent, prev_rejected) in zip(
                        now, previous, strict=True
                    )
                )
                served += ok
                previous = now
            if tick == ticks:
                break
            for link in links:
                link.set_setpoint(to_packet(Rpyt(0.0, 0.0, 0.0, 0)))
            await asyncio.sleep(start + (tick + 1) * TICK_S - loop.time())
        stats = [link.statistics() for link in links]
        busy = sched.statistics().busy_fraction
    rates = [s.setpoint_rate_hz for s in stats]
    return TickResult(
        model, vehicles, served / ticks, min(rates), sum(rates) / len(rates),
        sum(s.setpoints_superseded for s in stats), sum(s.rejected_replies for s in stats), busy,
    )  # fmt: skip


def part_one(seconds: float) -> list[TickResult]:
    """Vehicles per dongle at 100 Hz, PA (legacy) and CR2 (inline)."""
    plan = (("PA", (1, 2, 3, 4, 6)), ("CR2", (4, 8, 10, 12, 13, 14)))
    return [
        run_lockstep(_tick_run(count, model, seconds)) for model, counts in plan for count in counts
    ]


@dataclass(frozen=True, slots=True)
class ThroughputResult:
    """One TOC download."""

    who: str
    model: str
    exchanges: int
    wall_s: float
    cpu_s: float
    transactions: int

    @property
    def exchanges_per_s(self) -> float:
        return self.exchanges / self.wall_s

    @property
    def transactions_per_s(self) -> float:
        return self.transactions / self.wall_s


async def _ours(model: str) -> ThroughputResult:
    config = loads(station_yaml(1, model))
    sim = simulated_radios(config, lockstep=False)
    dongle = sim.backend.dongles[0]
    async with open_schedulers(config, backend=sim.backend, executor=sim.executor) as radios:
        link = radios[0].links[0]
        await VehicleConnection(link).connect()  # warm-up: imports, JIT, caches
        wall, cpu, out = time.perf_counter(), time.process_time(), dongle.bulk_out_count
        vehicle = await VehicleConnection(link).connect()
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        transactions = dongle.bulk_out_count - out
    exchanges = len(vehicle.log_toc) + len(vehicle.param_toc)
    return ThroughputResult("swarmctl", model, exchanges, wall, cpu, transactions)


_CFLIB_CHILD = """
import json, threading, time
import libusb_package
import cflib.crtp
from cflib.crazyflie import Crazyflie
cflib.crtp.init_drivers()
dongle = libusb_package.get_libusb1_backend().dongles[0]
def connect():
    cf = Crazyflie(rw_cache=None)
    done = threading.Event()
    cf.connected.add_callback(lambda uri: done.set())
    wall, cpu, out = time.perf_counter(), time.process_time(), dongle.bulk_out_count
    cf.open_link("radio://0/80/2M/E7E7E7E701")
    done.wait(60)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    transactions = dongle.bulk_out_count - out
    exchanges = sum(len(g) for g in cf.log.toc.toc.values()) + sum(
        len(g) for g in cf.param.toc.toc.values())
    cf.close_link()
    return [exchanges, wall, cpu, transactions]
connect()  # warm-up, as on our side
print("RESULT", json.dumps(connect()))
"""


def _cflib(model: str) -> ThroughputResult:
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory, "bench.yaml")
        path.write_text(station_yaml(1, model), encoding="utf-8")
        # The sim exec shim without a world socket: the child builds the simulator itself, so
        # cflib's process carries the same simulator as ours (``sim exec`` would serve it
        # from its own process instead).
        env = child_environment(os.environ, str(path), vrpn=False)
        result = subprocess.run(
            [sys.executable, "-c", _CFLIB_CHILD],
            capture_output=True, text=True, timeout=120, env=env, check=True,
        )  # fmt: skip
    line = next(x for x in result.stdout.splitlines() if x.startswith("RESULT "))
    exchanges, wall, cpu, transactions = json.loads(line.removeprefix("RESULT "))
    return ThroughputResult("cflib", model, exchanges, wall, cpu, transactions)


def part_two(skip_cflib: bool) -> list[tuple[ThroughputResult, ThroughputResult | None]]:
    """TOC download, ours against cflib, on a PA and a CR2."""
    pairs = []
    for model in ("PA", "CR2"):
        ours = run_realtime(_ours(model))
        theirs = None if skip_cflib else _cflib(model)
        pairs.append((ours, theirs))
    return pairs


def _row(result: ThroughputResult) -> str:
    per_tx = result.cpu_s / result.transactions * 1e6
    per_ex = result.cpu_s / result.exchanges * 1e6
    return (
        f"  {result.who:8} {result.model:3}  {result.exchanges:3} exchanges in "
        f"{result.wall_s:5.2f} s = {result.exchanges_per_s:6.1f}/s; "
        f"{result.transactions:4} transactions ({result.transactions_per_s:5.0f}/s, "
        f"{result.transactions / result.exchanges:4.2f}/exchange); CPU {per_tx:5.0f} µs/tx, "
        f"{per_ex:6.0f} µs/exchange"
    )


def main() -> None:
    """Run both parts and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per run")
    parser.add_argument("--skip-cflib", action="store_true", help="no cflib comparison")
    args = parser.parse_args()
    print("Part 1: vehicles per dongle, 100 Hz setpoints (virtual time)")
    for r in part_one(args.seconds):
        print(
            f"  {r.model:3} {r.vehicles:2} vehicles: {r.served:6.1%} ticks served; "
            f"{r.rate_min_hz:5.1f}-{r.rate_mean_hz:5.1f} Hz per vehicle (min-mean); "
            f"superseded {r.superseded:4}; rejected {r.rejected}; dongle busy {r.busy:4.0%}"
        )
    print("Part 2: TOC download of one vehicle (wall clock, same simulator)")
    for ours, theirs in part_two(args.skip_cflib):
        print(_row(ours))
        if theirs is not None:
            print(_row(theirs))
            speed = ours.exchanges_per_s / theirs.exchanges_per_s
            cpu = (ours.cpu_s / ours.exchanges) / (theirs.cpu_s / theirs.exchanges)
            print(f"  → {speed:.2f}× cflib's exchanges/s at {cpu:.2f}× its CPU per exchange")


if __name__ == "__main__":
    main()
