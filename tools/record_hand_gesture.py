"""Record the hand of the gesture demo: the recording ``configs/flights/gesture-replay.yaml``
replays (``configs/recordings/hand-gesture.vrpn``).

The hand is served by our simulated VRPN server and recorded through the real client with
``swarmctl mocap --record``'s writer, on a virtual clock (so the file is the same on every
run but for its wall-clock epoch): it rests at 1.0 m, rises above 1.6 m at 4.5-5.0 s (take
off), rests at 1.2 m from 8 s, drops below 0.4 m at 11.0-11.5 s (land) and stays low until
14 s. 50 Hz keeps the file small (about 80 kB).

Usage: ``python tools/record_hand_gesture.py [OUT.vrpn]`` (refuses to overwrite OUT).
"""

from __future__ import annotations

import asyncio
import itertools
import sys
from pathlib import Path

from swarmctl.config.schema import MocapConfig
from swarmctl.mocap.client import open_vrpn
from swarmctl.mocap.frames import IDENTITY_QUAT
from swarmctl.mocap.recording_file import RecordingWriter
from swarmctl.runtime import run_lockstep
from swarmctl.sim.vrpn_server import open_sim_vrpn_server

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "configs" / "recordings" / "hand-gesture.vrpn"
#: (time s, height m) corners of the hand's path; linear in between, at x=0, y=-1.5.
HEIGHTS = ((0.0, 1.0), (4.5, 1.0), (5.0, 1.8), (7.5, 1.8), (8.0, 1.2), (11.0, 1.2), (11.5, 0.2))
LENGTH_S = 14.0
RATE_HZ = 50.0


def height_at(t: float) -> float:
    """The hand's height at ``t`` seconds."""
    for (t0, z0), (t1, z1) in itertools.pairwise(HEIGHTS):
        if t0 <= t < t1:
            return z0 + (z1 - z0) * (t - t0) / (t1 - t0)
    return HEIGHTS[-1][1] if t >= HEIGHTS[-1][0] else HEIGHTS[0][1]


async def record(out: Path) -> RecordingWriter:
    """Serve the hand, record it for LENGTH_S seconds, return the closed writer."""
    loop = asyncio.get_running_loop()
    start = loop.time()

    def hand(now: float) -> list[tuple[str, tuple[float, float, float], tuple[float, ...]]]:
        return [("hand", (0.0, -1.5, height_at(now - start)), IDENTITY_QUAT)]

    async with open_sim_vrpn_server(hand, rate_hz=RATE_HZ) as server:  # type: ignore[arg-type]
        config = MocapConfig(f"tcp://{server.address}", server.host, server.port, tcp_only=True)
        writer = RecordingWriter(out)
        try:
            async with open_vrpn(config, bodies=["hand"], tap=writer):
                await asyncio.sleep(LENGTH_S - (loop.time() - start))
        finally:
            writer.close()
    return writer


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_OUT
    writer = run_lockstep(record(out))
    print(f"recorded {writer.messages} messages in {writer.reads} reads to {out}")


if __name__ == "__main__":
    main()
