"""``swarmctl fly`` and its log directory: refused before take-off when it cannot hold the
flight, flying on when the disk fails mid-flight, and no empty files after a failed start.

The mid-flight failure is real: once the child is up, ``prlimit`` caps its file size
(``RLIMIT_FSIZE``; Python ignores ``SIGXFSZ``, so ``write`` fails with ``EFBIG``), exactly as a
disk that fills up during the flight.
"""

from __future__ import annotations

import resource
import signal
import socket
import subprocess
from typing import TYPE_CHECKING

import pytest

from swarmctl.cli import main
from swarmctl.report import load_flight_log
from tests.cli.fly_process import REPO, SWARMCTL, Fly, child_env

if TYPE_CHECKING:
    from pathlib import Path

#: Bytes the tick file may still grow by once the limit is set: about a second of one vehicle.
ROOM_BYTES = 20_000


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("cache")


def test_an_unwritable_log_directory_is_refused_before_take_off(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "logs"
    blocker.write_text("a file where the directory should be\n")
    config = str(REPO / "configs" / "one.yaml")
    assert main(["fly", config, "--sim", "--log-dir", str(blocker / "today")]) == 1
    err = capsys.readouterr().err
    assert err == (
        f"swarmctl: error: log directory {blocker / 'today'} is not writable: Not a directory\n"
    )


@pytest.mark.parametrize("value", ["-1", "0", "nan", "inf", "soon"])
def test_a_duration_that_is_not_a_positive_number_is_refused(
    value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    config = str(REPO / "configs" / "one.yaml")
    with pytest.raises(SystemExit) as exit_info:
        main(["fly", config, "--sim", "--duration", value])
    assert exit_info.value.code == 2
    assert "swarmctl fly: error: argument --duration: expected a" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [
        ["mocap", "--sim", "--duration", "-1"],
        ["mocap", "--connect-timeout", "nan"],
        ["sim", "vrpn", "configs/one.yaml", "--duration", "0"],
        ["sim", "vrpn", "configs/one.yaml", "--port", "70000"],
    ],
)
def test_other_commands_refuse_bad_numbers_too(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    assert ": error: argument --" in capsys.readouterr().err


def test_a_failed_start_leaves_no_header_only_log_pair(tmp_path: Path, cache: Path) -> None:
    with socket.socket() as probe:  # a port nothing listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    text = (REPO / "configs" / "one.yaml").read_text(encoding="utf-8")
    config = tmp_path / "closed.yaml"
    config.write_text(text.replace("tcp://127.0.0.1:3883", f"tcp://127.0.0.1:{port}"))
    assert f"127.0.0.1:{port}" in config.read_text()
    logs = tmp_path / "logs"
    fly = Fly.start([str(config), "--headless", "--log-dir", str(logs)], REPO, cache)
    code, _out, err = fly.finish(60)
    assert code == 1, err
    assert "swarmctl: error: mocap server" in err
    assert list(logs.iterdir()) == []
    assert "flight log: no tick rows recorded, removed " in err


def test_ctrl_c_while_connecting_leaves_no_log_files(tmp_path: Path, cache: Path) -> None:
    with socket.socket() as silent:  # accepts the connection, never answers the handshake
        silent.bind(("127.0.0.1", 0))
        silent.listen()
        port = silent.getsockname()[1]
        text = (REPO / "configs" / "one.yaml").read_text(encoding="utf-8")
        config = tmp_path / "silent.yaml"
        config.write_text(text.replace("tcp://127.0.0.1:3883", f"tcp://127.0.0.1:{port}"))
        logs = tmp_path / "logs"
        process = subprocess.Popen(
            [*SWARMCTL, "fly", str(config), "--headless", "--log-dir", str(logs)],
            cwd=REPO,
            env=child_env(cache),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            assert process.stderr is not None
            first = process.stderr.readline()  # printed once the files exist
            assert first.startswith("flight log: "), first
            process.send_signal(signal.SIGINT)
            err = first + process.communicate(timeout=60)[1]
        finally:
            if process.poll() is None:
                process.kill()
            process.wait()
    assert process.returncode == 130, err
    assert "flight log: no tick rows recorded, removed " in err
    assert list(logs.iterdir()) == []


def test_a_disk_that_fills_mid_flight_keeps_flying_and_prints_the_events(
    tmp_path: Path, cache: Path
) -> None:
    logs = tmp_path / "logs"
    fly = Fly.start(
        ["configs/one.yaml", "--sim", "--headless", "--duration", "6", "--log-dir", str(logs)],
        REPO,
        cache,
    )
    try:
        fly.wait_for("cf1 state GROUNDED", timeout_s=90)
        (tick_path,) = (p for p in logs.iterdir() if not p.name.endswith(".events.csv"))
        limit = tick_path.stat().st_size + ROOM_BYTES
        resource.prlimit(fly.process.pid, resource.RLIMIT_FSIZE, (limit, limit))
        alert = fly.wait_for("flight log write failed", timeout_s=60)
        code, _out, err = fly.finish(60)
    finally:
        if fly.process.poll() is None:
            fly.process.kill()
            fly.process.wait()
    assert "ERROR flight log write failed: File too large" in alert
    assert code == 0, err
    assert "flight ended after" in err
    assert f"flight log write failed: File too large ({tick_path}); " in err
    dumped = err.split("events that are not in the file follow:\n", 1)[1]
    assert dumped.startswith("t_s,vehicle,kind,text\r\n")
    assert "safety stop: stop setpoints + e-stop to all" in dumped
    assert "stopped cf1 in " in dumped
    assert tick_path.stat().st_size <= limit
    assert tick_path.read_bytes().endswith(b"\r\n"), "a failed write never leaves half a row"
    log = load_flight_log(tick_path)
    assert log.warnings == ()
    assert log.ticks
