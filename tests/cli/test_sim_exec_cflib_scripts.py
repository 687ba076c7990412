"""cflib programs written the way its examples are, run unmodified under ``swarmctl sim exec``.

Each test runs one script in a child process on the wall clock (a few seconds of simulated
flight each) and checks what the script printed, and for flights the ground truth it read from
the simulated mocap system.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("cflib")

REPO = Path(__file__).resolve().parents[2]
SCRIPTS = Path(__file__).resolve().parent / "cflib_scripts"
URI = "radio://0/80/2M/E7E7E7E7E7"


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port: int = probe.getsockname()[1]
        return port


def _config(tmp_path: Path, source: str, port: int) -> Path:
    """``configs/<source>`` with its mocap server on ``port`` (the simulated VRPN server)."""
    text = (REPO / "configs" / source).read_text(encoding="utf-8")
    path = tmp_path / source
    path.write_text(text.replace("tcp://127.0.0.1:3883", f"tcp://127.0.0.1:{port}"), "utf-8")
    return path


def _exec(config: Path, script: str, *args: str, vrpn: bool, timeout: float = 120.0) -> dict:
    command = [sys.executable, "-m", "swarmctl", "sim", "exec", str(config)]
    command += [] if vrpn else ["--no-vrpn"]
    command += ["--", sys.executable, str(SCRIPTS / script), *args]
    result = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, result.stderr[-3000:]
    lines = [line for line in result.stdout.splitlines() if line.startswith("{")]
    assert lines, result.stdout + result.stderr[-2000:]
    parsed: dict = json.loads(lines[-1])
    return parsed


@pytest.mark.timeout(180)  # a child process on the wall clock
def test_params_persistent_logs_and_console(tmp_path: Path) -> None:
    seen = _exec(
        _config(tmp_path, "one.yaml", _free_port()), "params_logs_console.py", URI, vrpn=False
    )
    assert seen["roll_kp"] == 250.0
    assert seen["roll_kp_after"] == 200.0
    assert seen["estimator"] == 1  # complementary: no positioning deck
    assert seen["persistent"]["ok"] is True
    assert seen["persistent"]["is_stored"] is True
    assert seen["persistent"]["stored"] == pytest.approx(200.0)
    assert seen["persistent"]["default"] == pytest.approx(250.0)
    assert seen["async_samples"] >= 10
    assert all(value != 0.0 for value in seen["gyro_x"])  # sensor noise on a grounded vehicle
    assert seen["sync_samples"] == 5
    assert all(z != 0.0 for z in seen["z"])  # the barometer's altitude estimate
    assert seen["console"].startswith("SYS: ")
    assert "Task dump" in seen["console"]


@pytest.mark.timeout(180)  # a child process on the wall clock
def test_motion_commander_flies_the_flow_deck(tmp_path: Path) -> None:
    port = _free_port()
    config = _config(tmp_path, "one-flow.yaml", port)
    seen = _exec(config, "motion_commander_flow.py", URI, f"127.0.0.1:{port}", vrpn=True)
    assert seen["flow_deck"] == 1
    x0, y0, _ = seen["start"]
    assert seen["flying"][2] == pytest.approx(0.4, abs=0.12)
    dx, dy = seen["moved"][0] - x0, seen["moved"][1] - y0
    # MotionCommander asks 0.2 m/s for 2.5 s of wall time: 0.5 m less what the firmware's
    # velocity loop leaves against drag (lockstep: 0.46 m, tests/sim/test_flow_motion.py;
    # under sim exec on a loaded 2-core machine 0.44-0.45 m), with room for the wall clock.
    assert 0.38 < dx < 0.6
    assert abs(dy) < 0.1
    assert seen["landed"][2] < 0.1


@pytest.mark.timeout(180)  # a child process on the wall clock
def test_autonomous_sequence_with_reset_estimator_and_a_trajectory(tmp_path: Path) -> None:
    port = _free_port()
    config = _config(tmp_path, "one.yaml", port)
    seen = _exec(config, "autonomous_trajectory.py", URI, f"127.0.0.1:{port}", vrpn=True)
    assert seen["reset_s"] < 10.0  # reset_estimator saw the variances settle
    assert seen["estimator"] == 2
    x0, y0, _ = seen["start"]
    assert seen["hover"] == pytest.approx([x0, y0, 0.5], abs=0.1)
    # relative: the trajectory runs 0.4 m along x, then 0.4 m along y, from the hover point
    assert seen["end"] == pytest.approx([x0 + 0.4, y0 + 0.4, 0.5], abs=0.12)
    assert seen["landed"][2] < 0.1


@pytest.mark.timeout(180)  # a child process on the wall clock
def test_a_four_vehicle_swarm_sequence(tmp_path: Path) -> None:
    port = _free_port()
    config = _config(tmp_path, "four.yaml", port)
    uris = [f"radio://0/80/2M/E7E7E7E70{n}" for n in (1, 2)]
    uris += [f"radio://1/90/2M/E7E7E7E70{n}" for n in (3, 4)]
    cache = tmp_path / "cache"
    cache.mkdir()
    args = (f"127.0.0.1:{port}", str(cache), *uris)
    seen = _exec(config, "swarm_sequence.py", *args, vrpn=True, timeout=240.0)
    assert set(seen["bitmask"].values()) == {255}
    for name, (x0, y0, _) in seen["start"].items():
        assert seen["up"][name][2] == pytest.approx(0.5, abs=0.1), name
        assert seen["moved"][name] == pytest.approx([x0 + 0.3, y0, 0.5], abs=0.12), name
        assert seen["landed"][name][2] < 0.1, name


@pytest.mark.timeout(420)  # ten vehicles connect over one dongle on the wall clock
def test_a_ten_vehicle_test_rig_logs_attitude_and_passes_the_memory_tester(
    tmp_path: Path,
) -> None:
    """The shipped rig (configs/rig10.yaml): channel 42 at 2M, addresses E7E7E74201 … 0A."""
    config = _config(tmp_path, "rig10.yaml", _free_port())
    addresses = [f"E7E7E742{n:02X}" for n in range(1, 11)]
    cache = tmp_path / "cache"
    cache.mkdir()
    uris = [f"radio://0/42/2M/{address}" for address in addresses]
    seen = _exec(config, "rig_check.py", str(cache), *uris, vrpn=False, timeout=400.0)
    assert sorted(seen) == sorted(uris)
    for uri, vehicle in seen.items():
        assert vehicle["roll"] != 0.0, uri  # sensor noise reaches the attitude estimate
        assert vehicle["pitch"] != 0.0, uri
        assert vehicle["written"], uri
        assert vehicle["read"], uri
        assert vehicle["valid"], uri
