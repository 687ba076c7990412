"""``swarmctl fly --sim --headless`` as a real process under signals: one rule for every exit.

A first SIGINT/SIGTERM/SIGHUP/SIGQUIT lands every airborne vehicle (at most
``flight.quit_timeout_s``, 5 s) and exits 128 + the signal's number; a second one stops the
motors at once, and the safety stop that follows completes whatever else arrives. The events
file and stderr say only what was confirmed.

Every test waits on the child's own log lines (never a fixed sleep) with bounds generous enough
for a busy 2-core machine (the first child may also compile the flight kernels), and reaps the
child even when it fails.
"""

from __future__ import annotations

import signal
import time
from typing import TYPE_CHECKING

import pytest

from swarmctl.recording.records import EventRecord
from tests.children import CHILD_BOUND_S
from tests.cli.fly_process import REPO, Fly, hover_script
from tests.station.flying import read_csv

if TYPE_CHECKING:
    from pathlib import Path

#: Per test: start-up, hovering and the exit, each bounded by ``CHILD_BOUND_S``.
pytestmark = pytest.mark.timeout(4 * CHILD_BOUND_S)
#: Start-up (imports, maybe a kernel compile, TOC download, take-off) on a loaded machine.
START_S = CHILD_BOUND_S
#: From the signal to the exit: a 1.7 s landing, the stop, closing the simulator; loaded.
EXIT_S = CHILD_BOUND_S


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One TOC cache for every child (the first one downloads the TOCs)."""
    return tmp_path_factory.mktemp("cache")


def notes(logs: Path) -> list[str]:
    """The note texts of the one events file in ``logs``."""
    (events,) = logs.glob("flight-*.events.csv")
    _header, rows = read_csv(events)
    return [EventRecord.from_row(r).text for r in rows if r["kind"] == "note"]


def states(logs: Path, vehicle: str) -> list[str]:
    (events,) = logs.glob("flight-*.events.csv")
    _header, rows = read_csv(events)
    return [
        r["text"].split(" (")[0] for r in rows if r["kind"] == "state" and r["vehicle"] == vehicle
    ]


def start_hovering(tmp_path: Path, cache: Path, config: str | Path, *last: str) -> Fly:
    """Start a headless scripted hover and wait until ``last`` vehicles (or cf1) hover."""
    script = hover_script(tmp_path, str(config), duration_s=150, takeoff_until=120)
    fly = Fly.start(
        ["--sim", "--headless", "--script", str(script), "--log-dir", str(tmp_path / "logs")],
        REPO,
        cache,
    )
    try:
        for name in last or ("cf1",):
            text = f"{name} state TAKEOFF -> HOVER"
            if not any(text in line for line in fly.lines):  # seen while waiting for another
                fly.wait_for(text, START_S)
    except BaseException:
        fly.reap()
        raise
    return fly


def test_three_sigterms_10_ms_apart_stop_every_vehicle_and_the_stop_is_confirmed(
    tmp_path: Path, cache: Path
) -> None:
    """Issue 11's repro: a hover of four, SIGTERM, then two more 10 ms apart.

    The issue's script lasts 30 s and is signalled at 12 s; here the script lasts longer and
    keeps asking for the take-off, so that a slow connect on a loaded machine still ends in a
    hover, and the signals go out once all four hover."""
    fly = start_hovering(tmp_path, cache, "configs/four.yaml", "cf1", "cf2", "cf3", "cf4")
    try:
        sent = time.monotonic()
        for _ in range(3):
            fly.process.send_signal(signal.SIGTERM)
            time.sleep(0.01)
        code, _out, err = fly.finish(EXIT_S)
        took = time.monotonic() - sent
    finally:
        fly.reap()
    print(f"3x SIGTERM: exit {code} {took:.2f} s after the first signal\n{err}")
    assert code == 143, err
    texts = notes(tmp_path / "logs")
    assert "SIGTERM: landing (at most 5 s)" in texts
    acked = "safety stop: stop setpoints acked by cf1, cf2, cf3, cf4 (4 of 4) in "
    assert any(t.startswith(acked) for t in texts), texts
    assert not any("NOT" in t for t in texts if t.startswith("safety stop")), texts
    if "SIGTERM: stopping the motors now" in texts:
        # Stopped in the air (the landing had just begun): the e-stop goes out on both channels.
        assert "SIGTERM again: stopping the motors now" in err
        assert any(t.startswith("safety stop: e-stop broadcast on 80/2M, 90/2M") for t in texts)
    else:  # the kernel merged the signals (a standard signal is not queued): one landing
        assert any(t.startswith("safety stop: no e-stop broadcast") for t in texts), texts
    assert acked in err
    assert "every vehicle was sent" not in err
    assert err.rstrip().endswith("ended by SIGTERM: exit 143")


@pytest.mark.parametrize(
    ("signum", "code"),
    [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129), (signal.SIGQUIT, 131)],
    ids=["SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT"],
)
def test_a_first_signal_lands_then_exits_with_the_signals_code_and_no_estop(
    tmp_path: Path, cache: Path, signum: signal.Signals, code: int
) -> None:
    fly = start_hovering(tmp_path, cache, "configs/one.yaml")
    try:
        sent = time.monotonic()
        fly.process.send_signal(signum)
        exit_code, _out, err = fly.finish(EXIT_S)
        took = time.monotonic() - sent
    finally:
        fly.reap()
    print(f"{signum.name}: exit {exit_code} {took:.2f} s after the signal")
    assert exit_code == code, err
    assert states(tmp_path / "logs", "cf1")[-2:] == ["HOVER -> LANDING", "LANDING -> GROUNDED"]
    texts = notes(tmp_path / "logs")
    assert f"{signum.name}: landing (at most 5 s)" in texts
    assert any(t.startswith("safety stop: stop setpoints acked by cf1 (1 of 1)") for t in texts)
    assert any(t.startswith("safety stop: no e-stop broadcast") for t in texts), texts
    assert "stay locked" not in err
    assert err.rstrip().endswith(f"ended by {signum.name}: exit {code}")


def test_a_second_sigint_stops_the_motors_at_once(tmp_path: Path, cache: Path) -> None:
    # A slow landing (0.5 m at 0.1 m/s: 5 s) leaves a wide window for the second signal.
    config = tmp_path / "slow.yaml"
    text = (REPO / "configs" / "one.yaml").read_text()
    assert "landing_speed_mps: 0.3" in text
    config.write_text(text.replace("landing_speed_mps: 0.3", "landing_speed_mps: 0.1"))
    fly = start_hovering(tmp_path, cache, config)
    try:
        fly.process.send_signal(signal.SIGINT)
        fly.wait_for("quitting", EXIT_S)
        fly.process.send_signal(signal.SIGINT)
        exit_code, _out, err = fly.finish(EXIT_S)
    finally:
        fly.reap()
    assert exit_code == 130, err
    # Landing had begun; the second signal ended it before the floor.
    assert states(tmp_path / "logs", "cf1")[-1] == "HOVER -> LANDING"
    texts = notes(tmp_path / "logs")
    assert "SIGINT: stopping the motors now" in texts
    assert any(t.startswith("safety stop: stop setpoints acked by cf1 (1 of 1)") for t in texts)
    assert any(
        t.startswith("safety stop: e-stop broadcast on 80/2M (cf1 in LANDING)") for t in texts
    ), texts


def test_a_signal_before_take_off_exits_at_once_without_an_estop(
    tmp_path: Path, cache: Path
) -> None:
    fly = Fly.start(
        ["configs/one.yaml", "--sim", "--headless", "--log-dir", str(tmp_path / "logs")],
        REPO,
        cache,
    )
    try:
        fly.wait_for("cf1 link connecting -> ready", START_S)
        fly.process.send_signal(signal.SIGHUP)
        exit_code, _out, err = fly.finish(EXIT_S)
    finally:
        fly.reap()
    assert exit_code == 129, err
    texts = notes(tmp_path / "logs")
    assert "SIGHUP: landing (at most 5 s)" in texts
    assert any(t.startswith("safety stop: no e-stop broadcast") for t in texts), texts
