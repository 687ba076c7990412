"""Echo latency as cflib's swarm-rig response-time test measures it; run under ``sim exec``.

The procedure of cflib's ``sys_test/swarm_test_rig/test_response_time.py``: power-cycle the
vehicles over the radio (``PowerSwitch``), wait for them to boot, open one raw radio link per
vehicle, send every link one link-control echo (port 15, channel 0) carrying a sequence number,
then poll each link's receive queue (1 ms sleeps) until every echo is back. The time from the
first send to each reply is one response time. ``steady`` repeats the echo on the same links,
after emptying their receive queues, to show the latency once the boot console text is read.

Prints one JSON object. Usage (a running ``sim exec`` provides the dongle):

    swarmctl sim exec configs/rig10.yaml --no-vrpn -- python tools/bench/cflib_echo.py 10
"""

from __future__ import annotations

import argparse
import json
import queue
import time
from typing import Any

import cflib.crtp
from cflib.crtp.crtpstack import CRTPPacket, CRTPPort
from cflib.utils.power_switch import PowerSwitch

RIG = [f"radio://0/42/2M/E7E7E742{i:02X}" for i in range(1, 11)]
ECHO = 0


def _echo_round(links: list[Any], seq: int, timeout_s: float = 3.0) -> list[float]:
    start = time.time()
    for link in links:
        packet = CRTPPacket()
        packet.set_header(CRTPPort.LINKCTRL, ECHO)
        packet.data = (seq,)
        link.send_packet(packet)
    answered: dict[str, float] = {}
    while time.time() < start + timeout_s and len(answered) < len(links):
        for link in links:
            if link.uri in answered:
                continue
            reply = link.receive_packet(0)
            while reply is not None:
                if (reply.port, reply.channel) == (CRTPPort.LINKCTRL, ECHO) and reply.datat[:1] == (
                    seq,
                ):
                    answered[link.uri] = time.time() - start
                    break
                reply = link.receive_packet(0)
        time.sleep(0.001)
    if len(answered) < len(links):
        raise SystemExit(f"only {len(answered)} of {len(links)} echoes came back")
    return [answered[link.uri] * 1000.0 for link in links]


def _drain(links: list[Any]) -> None:
    for link in links:
        try:
            while link.in_queue.get_nowait() is not None:
                pass
        except queue.Empty:
            pass


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("vehicles", type=int, choices=range(1, 11))
    parser.add_argument("--boot-wait", type=float, default=2.0, help="seconds after power-up")
    parser.add_argument("--no-restart", action="store_true", help="skip the power cycle")
    parser.add_argument("--steady", type=int, default=10, help="further echo rounds")
    args = parser.parse_args()
    cflib.crtp.init_drivers()
    uris = RIG[: args.vehicles]
    if not args.no_restart:
        for uri in uris:
            PowerSwitch(uri).stm_power_down()
        time.sleep(1.0)
        for uri in uris:
            PowerSwitch(uri).stm_power_up()
        time.sleep(args.boot_wait)
    links = [cflib.crtp.get_link_driver(uri, lambda _q: None, print) for uri in uris]
    try:
        first = _echo_round(links, 47)
        steady: list[float] = []
        for round_number in range(args.steady):
            time.sleep(0.05)
            _drain(links)
            steady.extend(_echo_round(links, 48 + round_number))
    finally:
        for link in links:
            link.close()
    report = {
        "vehicles": args.vehicles,
        "first_max_ms": round(max(first), 2),
        "first_mean_ms": round(sum(first) / len(first), 2),
        "steady_max_ms": round(max(steady), 2) if steady else None,
        "steady_mean_ms": round(sum(steady) / len(steady), 2) if steady else None,
    }
    print(json.dumps(report))


if __name__ == "__main__":
    main()
