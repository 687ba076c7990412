"""Live-view cost: ms per frame at 4, 16 and 49 vehicles, and late control ticks with it on.

Two measurements (run ``.venv/bin/python tools/bench/bench_ui.py [--quick] [--repeat N]
[frame] [flight]``):

(a) ``frame``: one redraw of the live view on an off-screen terminal (the view rendered, handed
    to prompt_toolkit, the screen drawn into a ``StringIO``: the work the UI does on the event
    loop for every new snapshot) for a swarm of 4, 16 and 49 hovering vehicles on 3 dongles,
    at 80×24 and 120×40. Every frame is a new snapshot with new numbers, as in flight, so no
    frame is served from the cache. Reported in ms per frame, as a ratio against the 4-vehicle
    case, and against the naive redraw of the same snapshots in the same run: the whole
    ``swarm_view`` (every row, all alerts) rendered to ANSI text and parsed back by
    prompt_toolkit, as the UI did before it was paged.
(b) ``flight``: a real-time simulated hover of ``configs/sixteen.yaml`` and of a 49-vehicle
    swarm (``configs/swarm49.yaml`` when it exists, else one built here as a temporary file:
    17 + 17 + 15 vehicles on three Crazyradio 2.0 dongles). The swarm core is ticked on this
    event loop at the mocap rate with simulated poses and links, as ``bench_station.py`` (a)
    does, with a snapshot every 10th tick as the station publishes them; beside it runs either
    the full-screen UI (prompt_toolkit on a 120×40 off-screen terminal, the pipe input as its
    keyboard) or the headless log (into a ``StringIO``), ``--repeat`` times each, in turn.
    Reported: the core's late control ticks (``core.timing``), the tick period p99, and the
    frames the UI drew. The simulated radios and Crazyflies of ``fly --sim`` are left out:
    on a loaded machine they make most ticks late by themselves, with or without the UI.

Process CPU time is used for (a): a frame is pure computation on the event loop's thread, and
CPU time is what other load on the shared machine disturbs least; the best of three passes is
kept.
"""

from __future__ import annotations

import argparse
import asyncio
import io
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from prompt_toolkit.application import Application
from prompt_toolkit.application.current import set_app
from prompt_toolkit.data_structures import Size
from prompt_toolkit.formatted_text import ANSI
from prompt_toolkit.input import DummyInput, create_pipe_input
from prompt_toolkit.layout import Layout, Window
from prompt_toolkit.layout.controls import FormattedTextControl
from prompt_toolkit.output.vt100 import Vt100_Output
from rich.console import Console

from swarmctl.config import load
from swarmctl.model import Alert, LoopTiming, SwarmSnapshot, VehicleSnapshot
from swarmctl.ui.live_screen import LiveView
from swarmctl.ui.swarm_summary import DongleGroup, SwarmLayout
from swarmctl.ui.views import swarm_view

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.config.schema import StationConfig

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).parent))
SIZES = (4, 16, 49)
TERMINALS = ((80, 24), (120, 40))
DONGLES = 3

# -- (a) ms per frame ---------------------------------------------------------------------------


def _vehicle(i: int, frame: int) -> VehicleSnapshot:
    """Vehicle ``i`` hovering at frame ``frame``: numbers move from frame to frame."""
    wobble = ((frame * 7 + i * 13) % 17 - 8) * 1e-3
    x, y = 0.4 * (i % 7) - 1.2, 0.4 * (i // 7) - 1.2
    return VehicleSnapshot(
        f"cf{i + 1}",
        "HOVER",
        "ready",
        position=(x + wobble, y - wobble, 0.5 + wobble),
        yaw_deg=wobble,
        setpoint=(x, y, 0.5),
        sp_yaw_deg=0.0,
        error_m=abs(wobble) * 1.7,
        thrust_cmd=38000 + int(wobble * 1e5),
        vbat_v=3.9 - i * 0.01,
        ack_rate=0.99 if i % 10 else 0.75,
        latency_p95_ms=1.2 + (i % 5) * 0.1,
        mocap_age_ms=5.0 + (frame + i) % 6,
        mocap_rate_hz=100.0,
    )


def swarm_snapshot(n: int, frame: int) -> SwarmSnapshot:
    """A hovering swarm of ``n`` at frame ``frame`` (10 frames a second), with five alerts.

    The alerts are the same in every frame, as they are for most frames of a flight.
    """
    alerts = tuple(Alert(float(k), "warning", f"battery low 3.0{k} V", "cf1") for k in range(5))
    timing = LoopTiming(
        ticks=frame * 10, period_mean_ms=10.0, period_p99_ms=11.5, compute_mean_us=300
    )
    vehicles = tuple(_vehicle(i, frame) for i in range(n))
    return SwarmSnapshot(t_s=frame * 0.1, vehicles=vehicles, alerts=alerts, timing=timing)


def swarm_layout(n: int) -> SwarmLayout:
    """The vehicles shared out over ``DONGLES`` dongles in configuration order (17/17/15)."""
    per = -(-n // DONGLES)
    names = [f"cf{i + 1}" for i in range(n)]
    return SwarmLayout(
        tuple(
            DongleGroup(f"radio {d}", tuple(names[d * per : (d + 1) * per]), None)
            for d in range(DONGLES)
        )
    )


@dataclass(frozen=True, slots=True)
class FrameCost:
    """One swarm size at one terminal size: ms per frame, live view and naive full render."""

    vehicles: int
    width: int
    height: int
    live_ms: float
    naive_ms: float
    lines: int
    """Lines of the live view's last frame (it must fit ``height``)."""
    columns: int
    """Widest line of the live view's last frame, escape codes left out."""


def _visible_width(line: str) -> int:
    out, escape = 0, False
    for char in line:
        if char == "\x1b":
            escape = True
        elif escape:
            escape = char != "m"
        else:
            out += 1
    return out


class _Screen:
    """A full-screen prompt_toolkit app on an off-screen 'terminal': one ``draw`` is one redraw.

    The same layout as ``ui.app.run_ui`` (one window of formatted text), drawn by
    prompt_toolkit's own renderer into a ``StringIO``, escape codes and all.
    """

    def __init__(self, width: int, height: int, text: Any) -> None:
        output = Vt100_Output(io.StringIO(), lambda: Size(rows=height, columns=width), term="xterm")
        window = Window(FormattedTextControl(text, show_cursor=False), wrap_lines=False)
        self.app: Application[None] = Application(
            layout=Layout(window), output=output, input=DummyInput(), full_screen=True
        )

    def draw(self) -> None:
        with set_app(self.app):
            self.app.renderer.render(self.app, self.app.layout)


def frame_cost(n: int, width: int, height: int, frames: int, passes: int = 3) -> FrameCost:
    """Best-of-``passes`` ms per frame of ``frames`` new snapshots of ``n`` vehicles.

    ``live``: what the UI does per new snapshot now (``LiveView.fragments``, then the screen
    drawn). ``naive``: what it did before paging, on the same snapshots: the whole
    ``swarm_view`` rendered to ANSI text, parsed back by prompt_toolkit's ``ANSI``, drawn.
    """
    snapshots = [swarm_snapshot(n, frame) for frame in range(frames)]
    current: list[SwarmSnapshot] = [snapshots[0]]
    view = LiveView(lambda: current[0], layout=swarm_layout(n))
    console = Console(
        file=io.StringIO(), width=width, color_system="standard", force_terminal=True,
        legacy_windows=False, highlight=False,
    )  # fmt: skip

    def naive_text() -> ANSI:
        with console.capture() as capture:
            console.print(swarm_view(current[0]))
        return ANSI(capture.get().rstrip("\n"))

    screens = {
        "live": _Screen(width, height, lambda: view.fragments(width, height)),
        "naive": _Screen(width, height, naive_text),
    }
    best = dict.fromkeys(screens, float("inf"))
    for _ in range(passes):
        for name, screen in screens.items():
            start = time.process_time()
            for snapshot in snapshots:
                current[0] = snapshot
                screen.draw()
            best[name] = min(best[name], (time.process_time() - start) / frames * 1e3)
    lines = view.text(width, height).split("\n")
    columns = max(_visible_width(line) for line in lines)
    return FrameCost(n, width, height, best["live"], best["naive"], len(lines), columns)


def frame_costs(
    sizes: Sequence[int] = SIZES,
    terminals: Sequence[tuple[int, int]] = TERMINALS,
    frames: int = 200,
) -> list[FrameCost]:
    """Every swarm size at every terminal size (the core of part (a))."""
    return [frame_cost(n, w, h, frames) for w, h in terminals for n in sizes]


def report_frames(frames: int) -> None:
    print(f"(a) live view, ms per frame ({frames} new snapshots, best of 3)")
    print(f"{'terminal':>9} {'N':>3} {'live ms':>8} {'vs N=4':>7} {'naive ms':>9}"
          f" {'live/naive':>10} {'lines':>6}")  # fmt: skip
    costs = frame_costs(frames=frames)
    base = {(c.width, c.height): c.live_ms for c in costs if c.vehicles == SIZES[0]}
    for c in costs:
        ratio = c.live_ms / base[(c.width, c.height)]
        print(f"{c.width:>5}×{c.height:<3} {c.vehicles:>3} {c.live_ms:>8.2f} {ratio:>6.2f}x"
              f" {c.naive_ms:>9.2f} {c.live_ms / c.naive_ms:>9.2f}x {c.lines:>6}")  # fmt: skip


# -- (b) late ticks with the UI on ---------------------------------------------------------------


def swarm49_yaml() -> str:
    """A 49-vehicle configuration: ``configs/sixteen.yaml``'s settings, 17/17/15 on 3 dongles."""
    lines = [
        "radios:",
        *(f"  - {{index: {d}, arc: 3}}" for d in range(DONGLES)),
        "mocap: {server: tcp://127.0.0.1:3883, up_axis: z, rate_hz: 100, stale_after_s: 0.1}",
        "control: {profile: default}",
        "vehicles:",
    ]
    for i in range(49):
        dongle = i // 17
        x, y = 0.4 * (i % 7) - 1.2, 0.4 * (i // 7) - 1.2
        uri = f"radio://{dongle}/{20 * (dongle + 1)}/2M/E7E7E7E7{i + 1:02X}"
        lines.append(f"  - {{name: cf{i + 1}, uri: {uri}, start: [{x:.1f}, {y:.1f}, 0.0]}}")
    lines += [
        "flight:",
        "  takeoff_height_m: 0.5",
        "  geofence: {min: [-2.0, -2.0, -0.1], max: [2.0, 2.0, 2.0]}",
        "sim: {seed: 1, dongle_model: CR2}",
    ]
    return "\n".join(lines) + "\n"


def swarm49_config(directory: Path) -> StationConfig:
    """``configs/swarm49.yaml``, or the one of ``swarm49_yaml`` written to ``directory``."""
    shipped = ROOT / "configs" / "swarm49.yaml"
    if shipped.exists():
        return load(shipped)
    path = directory / "swarm49.yaml"
    path.write_text(swarm49_yaml(), encoding="utf-8")
    return load(path)


@dataclass(frozen=True, slots=True)
class FlightTiming:
    """One hover: how many control ticks ran late, with or without the live view."""

    vehicles: int
    ui: str
    ticks: int
    late_ticks: int
    period_p99_ms: float
    frames: int
    """Snapshots the live view fetched new, so rendered (0 headless)."""


def _hover_core(config: StationConfig, started: float) -> tuple[Any, list[Any], Any]:
    """A ``SwarmCore`` with every vehicle connected and hovering, as ``bench_station`` sets it."""
    from bench_station import FakeLink, FakeTelemetry

    from swarmctl.core import LinkStatus, PoseFrame, SwarmCore
    from swarmctl.flight import TakeoffDone, TakeoffRequested
    from swarmctl.station.vehicles import VehicleRuntime

    links = [FakeLink() for _ in config.vehicles]
    vehicles = [VehicleRuntime(i, v, links[i]) for i, v in enumerate(config.vehicles)]  # type: ignore[arg-type]
    for vehicle in vehicles:
        vehicle.telemetry = FakeTelemetry(0.0)  # type: ignore[assignment]
    core = SwarmCore(config, started, time.perf_counter)
    for i in range(len(vehicles)):
        core.handle(LinkStatus(i, "ready", ""), started)
    for vehicle in vehicles:
        reading = vehicle.new_telemetry()
        if reading is not None:
            core.handle(reading, started)
    ground = {
        v.body: _pose(v.body, (v.start[0], v.start[1], 0.02), started, 1) for v in config.vehicles
    }
    core.handle(PoseFrame(ground), started)
    core.pilot.broadcast(TakeoffRequested(), started)
    core.pilot.broadcast(TakeoffDone(), started)
    return core, vehicles, PoseFrame


def _pose(name: str, position: tuple[float, float, float], now: float, seq: int) -> Any:
    from swarmctl.mocap.bodies import BodyPose

    return BodyPose(name, position, (0.0, 0.0, 0.0, 1.0), 0.0, now, now, seq)


def _body_stats(poses: dict[str, Any], now: float) -> tuple[Any, ...]:
    from swarmctl.mocap.bodies import BodyStatistics

    return tuple(
        BodyStatistics(
            name, pose.sequence, 100.0, 100.0, (now - pose.received_at) * 1e3, 0, False, 10.0, pose
        )
        for name, pose in poses.items()
    )


async def _hover(config: StationConfig, *, live: bool, seconds: float) -> FlightTiming:
    """Tick the core at the mocap rate on this loop for ``seconds``, a snapshot every 10th tick."""
    from swarmctl.core import PublishSnapshot, SnapshotDue
    from swarmctl.ui import run_headless, run_ui

    loop = asyncio.get_running_loop()
    started = loop.time()
    core, vehicles, pose_frame = _hover_core(config, started)
    period = core.period_s
    newest: list[SwarmSnapshot | None] = [None]
    seen: set[int] = set()
    done = asyncio.Event()

    def snapshots() -> SwarmSnapshot | None:
        seen.add(id(newest[0]))
        return newest[0]

    async def ticks() -> None:
        hover = [(v.start[0], v.start[1], 0.5) for v in config.vehicles]
        bodies = [v.body for v in config.vehicles]
        for k in range(1, int(seconds / period) + 1):
            await asyncio.sleep(max(0.0, started + k * period - loop.time()))
            now = loop.time()
            wobble = ((k * 7) % 11 - 5) * 1e-4
            poses = {
                body: _pose(body, (x + wobble, y - wobble, z + wobble), now, k + 1)
                for body, (x, y, z) in zip(bodies, hover, strict=True)
            }
            for vehicle in vehicles:
                reading = vehicle.new_telemetry()
                if reading is not None:
                    core.handle(reading, now)
            core.handle(pose_frame(poses), now)
            if k % 10 == 0:  # the station publishes about 10 snapshots a second
                for output in core.handle(SnapshotDue(_body_stats(poses, now)), now):
                    if isinstance(output, PublishSnapshot):
                        newest[0] = output.snapshot
        done.set()

    commands: asyncio.Queue[Any] = asyncio.Queue()
    async with asyncio.TaskGroup() as group:
        group.create_task(ticks())
        if live:
            output = Vt100_Output(io.StringIO(), lambda: Size(rows=40, columns=120), term="xterm")
            with create_pipe_input() as keys:
                layout = SwarmLayout.from_config(config)
                await run_ui(snapshots, commands, done=done, terminal_input=keys,
                             terminal_output=output, layout=layout)  # fmt: skip
        else:
            await run_headless(snapshots, io.StringIO(), done=done)
    timing = core.timing()
    frames = len(seen) - 1 if live else 0  # None, before the first snapshot, is no frame
    ui = "live" if live else "headless"
    n = len(config.vehicles)
    return FlightTiming(n, ui, timing.ticks, timing.late_ticks, timing.period_p99_ms, frames)


def hover(config: StationConfig, *, live: bool, seconds: float) -> FlightTiming:
    """One real-time hover of ``config``'s swarm, with the live view on (``live``) or headless."""
    return asyncio.run(_hover(config, live=live, seconds=seconds))


def report_flights(seconds: float, repeat: int) -> None:
    print(f"(b) late control ticks, {seconds:.0f} s real-time hover, headless and live in turn"
          f" ({repeat} of each)")  # fmt: skip
    print(f"{'N':>3} {'ui':>9} {'ticks':>6} {'late':>5} {'late %':>7} {'p99 ms':>7} {'frames':>7}")
    with tempfile.TemporaryDirectory(prefix="swarmctl-bench-ui-") as directory:
        configs = [load(ROOT / "configs" / "sixteen.yaml"), swarm49_config(Path(directory))]
        for live in (False, True):  # imports, compiled kernels, first calls: not reported
            hover(configs[0], live=live, seconds=0.5)
        for config in configs:
            for live in (False, True) * repeat:
                run = hover(config, live=live, seconds=seconds)
                share = run.late_ticks / run.ticks * 100 if run.ticks else 0.0
                print(f"{run.vehicles:>3} {run.ui:>9} {run.ticks:>6} {run.late_ticks:>5}"
                      f" {share:>6.2f}% {run.period_p99_ms:>7.2f} {run.frames:>7}")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    """Run the measurements (or the ones named) and print them."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("parts", nargs="*", choices=["frame", "flight", []],
                        help="which measurements (default: both)")  # fmt: skip
    parser.add_argument("--quick", action="store_true", help="fewer frames, shorter flights")
    parser.add_argument("--repeat", type=int, default=2, help="hovers of each kind (in turn)")
    args = parser.parse_args(argv)
    parts = args.parts or ["frame", "flight"]
    if "frame" in parts:
        report_frames(40 if args.quick else 200)
    if "flight" in parts:
        report_flights(3.0 if args.quick else 10.0, 1 if args.quick else max(1, args.repeat))
    return 0


if __name__ == "__main__":
    sys.exit(main())
