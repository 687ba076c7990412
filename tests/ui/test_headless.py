"""Headless mode: log lines for changes, alerts and a periodic status, written to a stream."""

from __future__ import annotations

import asyncio
import io
from dataclasses import replace

from swarmctl.model import Alert, SwarmSnapshot
from swarmctl.runtime import run_lockstep
from swarmctl.ui.headless import (
    HeadlessLog,
    format_alert,
    format_status,
    format_vehicle_status,
    run_headless,
)
from swarmctl.ui.views import ViewThresholds
from tests.ui.snapshots import BUSY, CONNECTING, HOVERING, LOST, STARTING, WEAK


def test_format_alert() -> None:
    alert = Alert(40.5, "warning", "battery low 3.05 V", "cf2")
    assert format_alert(alert) == "[   40.500] WARNING cf2: battery low 3.05 V"
    assert format_alert(Alert(1.0, "info", "ready")) == "[    1.000] INFO ready"


def test_format_vehicle_status() -> None:
    thresholds = ViewThresholds()
    assert format_vehicle_status(HOVERING, thresholds) == (
        "cf1 HOVER pos=-0.48,+0.34,+0.75 err=0.000m bat=3.92V ack=100% mocap=6ms"
    )
    assert format_vehicle_status(WEAK, thresholds) == (
        "cf2 HOVER pos=+0.50,+0.50,+0.50 err=0.012m bat=3.05V LOW ack=72% mocap=250ms STALE"
    )
    assert format_vehicle_status(CONNECTING, thresholds) == "cf3 connecting TOC 40/112"
    assert format_vehicle_status(LOST, thresholds) == (
        "cf4-long-name LANDING LINK-LOST pos=+1.00,-1.00,+0.20 err=0.200m bat=3.70V mocap=12ms"
    )


def test_status_is_one_line_with_timing() -> None:
    line = format_status(BUSY)
    assert "\n" not in line
    assert line.startswith("[   42.250] status cf1 HOVER")
    assert line.endswith("| loop=10.0/13.4ms compute=850us late=3")
    assert line.count(" | ") == 4


def test_first_snapshot_logs_links_states_and_a_status() -> None:
    lines = HeadlessLog().update(STARTING)
    assert lines[:2] == ["[    0.800] cf1 link connecting", "[    0.800] cf1 state GROUNDED"]
    assert lines[-1].startswith("[    0.800] status cf1 connecting TOC 40/112 | cf2 connecting")
    assert len(lines) == 7


def test_changes_alerts_and_periodic_status() -> None:
    log = HeadlessLog(status_every_s=5.0)
    first = SwarmSnapshot(t_s=1.0, vehicles=(replace(HOVERING, state="GROUNDED"),))
    log.update(first)
    assert log.update(replace(first, t_s=1.1)) == []
    took_off = replace(
        first,
        t_s=2.0,
        vehicles=(replace(HOVERING, state="TAKEOFF"),),
        alerts=(Alert(1.9, "info", "takeoff", "cf1"),),
        selected="cf1",
    )
    assert log.update(took_off) == [
        "[    2.000] keys act on cf1",
        "[    2.000] cf1 state GROUNDED -> TAKEOFF",
        "[    1.900] INFO cf1: takeoff",
    ]
    lost = replace(
        took_off,
        t_s=6.0,
        vehicles=(replace(HOVERING, state="TAKEOFF", link="lost"),),
        alerts=(*took_off.alerts, Alert(5.9, "error", "link lost", "cf1")),
        follow=True,
        quitting=True,
    )
    lines = log.update(lost)
    assert lines[:4] == [
        "[    6.000] follow on",
        "[    6.000] quitting: landing, then exit",
        "[    6.000] cf1 link ready -> lost",
        "[    5.900] ERROR cf1: link lost",
    ]
    assert lines[4].startswith("[    6.000] status cf1 TAKEOFF LINK-LOST")
    assert len(lines) == 5


def test_readiness_changes_are_logged_and_the_status_says_ready() -> None:
    log = HeadlessLog(status_every_s=5.0)
    grounded = replace(HOVERING, state="GROUNDED", progress="yaw sync")
    log.update(SwarmSnapshot(t_s=1.0, vehicles=(grounded,)))
    ready = SwarmSnapshot(t_s=1.5, vehicles=(replace(grounded, ready=True, progress=""),))
    assert log.update(ready) == ["[    1.500] cf1 ready to take off"]
    assert format_status(ready).startswith("[    1.500] status cf1 ready pos=")
    stale = replace(grounded, progress="mocap body 'cf1' is not fresh")
    assert log.update(SwarmSnapshot(t_s=2.0, vehicles=(stale,))) == [
        "[    2.000] cf1 not ready: mocap body 'cf1' is not fresh"
    ]
    # Taking off ends "ready" by a state change, which is its own line.
    log.update(ready)
    took_off = SwarmSnapshot(t_s=3.0, vehicles=(replace(grounded, state="TAKEOFF"),))
    assert log.update(took_off) == ["[    3.000] cf1 state GROUNDED -> TAKEOFF"]


def test_status_comes_every_second_while_a_vehicle_connects() -> None:
    log = HeadlessLog(status_every_s=5.0)
    times = [0.5 + 0.25 * k for k in range(12)]  # 0.5 … 3.25 s
    statuses = [
        t for t in times if any(" status " in line for line in log.update(replace(STARTING, t_s=t)))
    ]
    assert statuses == [0.5, 1.5, 2.5]
    connected = SwarmSnapshot(t_s=3.5, vehicles=(HOVERING,))
    assert any(" status " in line for line in log.update(connected))
    later = [log.update(replace(connected, t_s=t)) for t in (4.5, 5.5, 8.0)]
    assert not any(" status " in line for lines in later for line in lines)
    assert any(" status " in line for line in log.update(replace(connected, t_s=8.5)))


def test_run_headless_polls_newest_snapshot_and_ends_with_a_final_status() -> None:
    stream = io.StringIO()

    async def main() -> None:
        current: list[SwarmSnapshot | None] = [None]
        done = asyncio.Event()
        task = asyncio.ensure_future(
            run_headless(lambda: current[0], stream, done=done, status_every_s=2.0)
        )
        await asyncio.sleep(0.5)
        assert stream.getvalue() == ""
        for step in range(50):  # 5 s of station time, one snapshot per 0.1 s
            t_s = step * 0.1
            state = "GROUNDED" if t_s < 1.0 else "HOVER"
            current[0] = SwarmSnapshot(t_s=t_s, vehicles=(replace(HOVERING, state=state),))
            await asyncio.sleep(0.1)
        done.set()
        await asyncio.wait_for(task, 1.0)

    run_lockstep(main())
    lines = stream.getvalue().splitlines()
    assert [line for line in lines if " state " in line] == [
        "[    0.000] cf1 state GROUNDED",
        "[    1.000] cf1 state GROUNDED -> HOVER",
    ]
    statuses = [line.split("]")[0] for line in lines if " status " in line]
    assert statuses == ["[    0.000", "[    2.000", "[    4.000"]
    assert lines[-1].startswith("[    4.900] final cf1 HOVER")


def test_run_headless_stops_on_cancel() -> None:
    stream = io.StringIO()

    async def main() -> None:
        task = asyncio.ensure_future(run_headless(lambda: BUSY, stream))
        await asyncio.sleep(1.0)
        task.cancel()
        try:
            await task
        except asyncio.CancelledError:
            return
        raise AssertionError("run_headless did not stop")

    run_lockstep(main())
    assert stream.getvalue().count(" status ") == 1  # the snapshot never changed
