"""``swarmctl mocap`` and ``swarmctl sim vrpn`` as a user runs them: subprocesses, real time.

Waits are bounded by the commands' own ``--duration`` and by reading their output, never by
fixed sleeps, and each by ``tests.children.CHILD_BOUND_S``. Rates in real time depend on the
machine's load, so they are checked here only for sense (never above the configured 100 Hz);
``tests/mocap/test_client.py`` pins them in virtual time."""

from __future__ import annotations

import signal
import socket
import threading

import pytest

from swarmctl.cli.mocap_cmd import mocap_config_for_server
from swarmctl.errors import ConfigError
from tests.children import CHILD_BOUND_S
from tests.cli.commands import FOUR, STARTS, json_bodies, sim_vrpn, swarmctl


def test_mocap_sim_json_reports_every_body() -> None:
    result = swarmctl("mocap", FOUR, "--sim", "--duration", "2", "--json")
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    bodies = json_bodies(result.stdout)
    assert list(bodies) == list(STARTS)
    for name, start in STARTS.items():
        body = bodies[name]
        assert 0.0 < float(body["rate_hz"]) <= 105.0  # type: ignore[arg-type]
        assert int(body["frames"]) > 0  # type: ignore[call-overload]
        assert body["position"] == pytest.approx(start, abs=0.005)  # 0.2 mm noise in four.yaml
        assert body["quaternion"] == pytest.approx([0.0, 0.0, 0.0, 1.0])
        assert body["stale"] is False
        assert float(body["max_gap_ms"]) > 0.0  # type: ignore[arg-type]


def test_mocap_sim_without_a_terminal_prints_the_final_table_once() -> None:
    result = swarmctl("mocap", FOUR, "--sim", "--duration", "0.5")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith("tcp://127.0.0.1:")
    header = "body x m y m z m yaw° Hz age ms skip frames state"
    assert lines[1].split() == header.split()
    rows = [line.split() for line in lines[3:8]]
    assert [row[0] for row in rows] == list(STARTS)
    assert all(row[-1] == "ok" for row in rows)
    assert lines[-1].startswith("connected; connections 1; ping ")


@pytest.mark.parametrize(
    ("address", "timeout", "message"),
    [
        ("127.0.0.1:1", None, "mocap server 127.0.0.1:1: UDP port unreachable"),
        ("tcp://127.0.0.1:1", "0.5", "mocap server tcp://127.0.0.1:1: connection refused"),
    ],
    ids=["lob", "tcp"],
)
def test_an_unreachable_server_is_one_clear_line(
    address: str, timeout: str | None, message: str
) -> None:
    extra = [] if timeout is None else ["--connect-timeout", timeout]
    result = swarmctl("mocap", "--server", address, *extra)
    assert result.returncode == 1
    assert result.stdout == ""
    assert result.stderr.startswith(f"swarmctl: error: {message}")
    assert result.stderr.count("\n") == 1
    assert "Traceback" not in result.stderr


def test_a_server_that_drops_every_connection_gets_a_few_not_thousands() -> None:
    """The repro: a listener that closes every connection, watched for 6 s (vrpn.md §11)."""
    accepted: list[socket.socket] = []
    listener = socket.create_server(("127.0.0.1", 0))
    listener.settimeout(0.2)
    stop = threading.Event()

    def accept_and_drop() -> None:
        while not stop.is_set():
            try:
                connection, _ = listener.accept()
            except TimeoutError:
                continue
            accepted.append(connection)
            connection.close()

    counter = threading.Thread(target=accept_and_drop)
    counter.start()
    try:
        port = listener.getsockname()[1]
        result = swarmctl("mocap", "--server", f"tcp://127.0.0.1:{port}", "--duration", "6")
    finally:
        stop.set()
        counter.join()
        listener.close()
    assert result.returncode == 0, result.stderr
    # Backoff 0.1 s doubling to 2 s, jitter up to half: 7 connections at full pauses, 10 at
    # the shortest; a slow machine only makes fewer. Before backoff it was thousands.
    assert 3 <= len(accepted) <= 10, len(accepted)
    assert f"connections {len(accepted)};" in result.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--server", "tcp://127.0.0.1:abc"], "--server: mocap.server: port 'abc' is not a number"),
        (["--server", "http://host"], "scheme http:// is not supported"),
        ([], "give a CONFIG file or --server ADDRESS"),
        (["--sim"], "--sim needs a CONFIG"),
    ],
    ids=["port", "scheme", "nothing", "sim-alone"],
)
def test_bad_arguments_are_one_clear_line(args: list[str], message: str) -> None:
    result = swarmctl("mocap", *args)
    assert result.returncode == 1
    assert message in result.stderr
    assert result.stderr.count("\n") == 1


def test_sim_vrpn_serves_other_programs_until_ctrl_c() -> None:
    with sim_vrpn(str(FOUR)) as (process, address):
        watched = swarmctl(
            "mocap", "--server", f"tcp://{address}", "--body", "cf2", "--body", "hand",
            "--duration", "1", "--json",
        )  # fmt: skip
        classic = swarmctl("mocap", "--server", address, "--duration", "1", "--json")
        process.send_signal(signal.SIGINT)  # the way a user stops it
        out, err = process.communicate(timeout=CHILD_BOUND_S)
    assert watched.returncode == 0, watched.stderr
    bodies = json_bodies(watched.stdout)
    assert list(bodies) == ["cf2", "hand"]  # only what --body asked for
    assert bodies["hand"]["position"] == pytest.approx(STARTS["hand"], abs=0.005)
    assert classic.returncode == 0, classic.stderr
    assert sorted(json_bodies(classic.stdout)) == sorted(STARTS)  # all it announces
    assert process.returncode == 0
    assert err == ""
    assert out.startswith("served 2 connections, ")


def test_sim_vrpn_ends_after_its_duration() -> None:
    with sim_vrpn(str(FOUR), "--duration", "0.3") as (process, _):
        out, err = process.communicate(timeout=CHILD_BOUND_S)
    assert process.returncode == 0
    assert err == ""
    assert out.startswith("served 0 connections, 0 reports in ")


def test_sim_without_an_action_prints_its_help() -> None:
    result = swarmctl("sim")
    assert result.returncode == 2
    assert result.stdout.startswith("usage: swarmctl sim")
    assert "vrpn" in result.stdout


def test_server_addresses_parse_like_the_config() -> None:
    tcp = mocap_config_for_server("tcp://10.0.0.5:3884")
    assert (tcp.host, tcp.port, tcp.tcp_only, tcp.body_mode) == ("10.0.0.5", 3884, True, "trackers")
    classic = mocap_config_for_server("mocap-pc")
    assert (classic.host, classic.port, classic.tcp_only) == ("mocap-pc", 3883, False)
    sensors = mocap_config_for_server("Tracker0@tcp://10.0.0.5")
    assert (sensors.tracker, sensors.body_mode, sensors.tcp_only) == ("Tracker0", "sensors", True)
    y_up = mocap_config_for_server("tcp://h:1", mocap_config_for_server("h", None))
    assert y_up.axes == ("x", "y", "z")
    with pytest.raises(ConfigError, match="IPv6"):
        mocap_config_for_server("[::1]:3883")
