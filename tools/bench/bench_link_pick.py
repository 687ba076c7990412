"""Benchmark the scheduler's pick: what one dongle spends choosing each transaction's link.

Before every transaction ``RadioScheduler`` asks its ``ServiceOrder`` which link goes next, and
that asks every link's engine ``level()`` and ``keepalive_due()``. With ``--links`` READY links
each holding a pending setpoint (the saturated 100 Hz case), this times ``ServiceOrder.choose``
and one ``LinkEngine.level`` call, best of ``--repeat`` runs, in ns per call. At ~1400
transactions/s on a Crazyradio 2.0 the pick runs that often per dongle.

Run: ``.venv/bin/python tools/bench/bench_link_pick.py [--links 10] [--calls 100000]``.
"""

from __future__ import annotations

import argparse
import asyncio
import timeit

from swarmctl.model import DataRate
from swarmctl.radio import LinkConfig, LinkState, RadioTarget, VehicleLink
from swarmctl.radio.service_order import ServiceOrder

_SETPOINT = b"\x30" + bytes(14)


def _links(count: int) -> list[VehicleLink]:
    links = []
    for index in range(count):
        target = RadioTarget(80, DataRate.RATE_2M, 0xE7E7E7E700 + index)
        link = VehicleLink(
            f"cf{index}", target, config=LinkConfig(), clock=lambda: 0.0, wake=lambda: None
        )
        link.engine.state = LinkState.READY
        link.engine.submit_setpoint(_SETPOINT, 0.0)
        links.append(link)
    return links


async def measure(links: int, calls: int, repeat: int) -> tuple[float, float]:
    """(ns per ``choose``, ns per ``level``) for ``links`` saturated links."""
    order = ServiceOrder(_links(links), burst=4)
    engine = order._links[0].engine
    choose = min(timeit.repeat(lambda: order.choose(0.0, None), number=calls, repeat=repeat))
    level = min(timeit.repeat(lambda: engine.level(0.0), number=calls, repeat=repeat))
    return choose / calls * 1e9, level / calls * 1e9


def main() -> int:
    """Print the two figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--links", type=int, default=10, help="vehicles on the dongle")
    parser.add_argument("--calls", type=int, default=100_000, help="calls per run")
    parser.add_argument("--repeat", type=int, default=7, help="runs (the best is kept)")
    args = parser.parse_args()
    choose_ns, level_ns = asyncio.run(measure(args.links, args.calls, args.repeat))
    print(f"ServiceOrder.choose, {args.links} links: {choose_ns:8.0f} ns/call")
    print(f"LinkEngine.level:            {level_ns:8.0f} ns/call")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
