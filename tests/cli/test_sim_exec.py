"""``swarmctl sim exec``: unmodified cflib programs against the simulated hardware.

These run real child processes (the shim works at interpreter start-up), on the wall clock, so
they are the slowest tests of the radio layer: a few seconds each.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from swarmctl.cli.sim_exec import child_environment
from swarmctl.sim.shim import CONFIG_VARIABLE, SHIM_DIRECTORY, VRPN_VARIABLE
from tests.children import CHILD_BOUND_S

pytest.importorskip("cflib")

SWARMCTL = [sys.executable, "-m", "swarmctl"]


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port: int = probe.getsockname()[1]
        return port


def _config(tmp_path: Path, port: int = 3883) -> Path:
    path = tmp_path / "lab.yaml"
    path.write_text(
        f"""
radios:
  - index: 0
mocap:
  server: tcp://127.0.0.1:{port}
vehicles:
  - {{name: cf1, uri: radio://0/20/2M/E7E7E7E7E7, start: [0, 0, 0]}}
  - {{name: cf2, uri: radio://0/60/1M/E7E7E7E7E7, start: [1, 0, 0]}}
""",
        encoding="utf-8",
    )
    return path


def _run(*words: str | Path, timeout: float = CHILD_BOUND_S) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*SWARMCTL, *map(str, words)], capture_output=True, text=True, timeout=timeout
    )


SCAN = """
import cflib.crtp
cflib.crtp.init_drivers()
print("FOUND", sorted(uri for uri, _ in cflib.crtp.scan_interfaces()))
"""

CONNECT = """
import sys
import cflib.crtp
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.syncCrazyflie import SyncCrazyflie
cflib.crtp.init_drivers()
with SyncCrazyflie(sys.argv[1], cf=Crazyflie(rw_cache=None)) as scf:
    cf = scf.cf
    log_items = sum(len(group) for group in cf.log.toc.toc.values())
    param_items = sum(len(group) for group in cf.param.toc.toc.values())
    print("CONNECTED", log_items, param_items, cf.param.get_value("pid_rate.roll_kp"))
"""


def test_a_cflib_scan_lists_exactly_the_simulated_vehicles(tmp_path: Path) -> None:
    result = _run("sim", "exec", _config(tmp_path), "--no-vrpn", "--", sys.executable, "-c", SCAN)
    assert result.returncode == 0, result.stderr
    assert "FOUND ['radio://0/20/2M', 'radio://0/60/1M']" in result.stdout
    assert "simulated Crazyradio 0 (PA)" in result.stderr


def test_a_cflib_sync_crazyflie_connects_with_its_toc(tmp_path: Path) -> None:
    result = _run(
        "sim", "exec", _config(tmp_path), "--no-vrpn", "--",
        sys.executable, "-c", CONNECT, "radio://0/20/2M/E7E7E7E7E7",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    words = result.stdout.split()
    assert words[0] == "CONNECTED"
    log_items, param_items = int(words[1]), int(words[2])
    assert log_items > 30  # the simulated firmware's whole log TOC came through cflib
    assert param_items > 100
    assert words[3] == "250.0"  # and a param value cflib downloaded itself


def test_the_vrpn_server_runs_on_the_mocap_port_and_exit_codes_pass_through(
    tmp_path: Path,
) -> None:
    port = _free_port()
    # The server answers at once, but on a loaded machine its process may be busy starting
    # the simulation for a while: a bound for a hang, not a speed.
    probe = (
        "import socket, sys\n"
        f"s = socket.create_connection(('127.0.0.1', {port}), timeout={CHILD_BOUND_S / 2:g})\n"
        "print(s.recv(64)[:13].decode())\n"
        "sys.exit(3)\n"
    )
    result = _run("sim", "exec", _config(tmp_path, port), "--", sys.executable, "-c", probe)
    assert result.returncode == 3
    assert result.stdout.strip() == "vrpn: ver. 07"
    assert f"VRPN server on 127.0.0.1:{port}" in result.stderr


def test_a_broken_simulation_never_falls_through_to_real_usb(tmp_path: Path) -> None:
    env = child_environment(os.environ, str(tmp_path / "missing.yaml"), vrpn=False)
    result = subprocess.run(
        [sys.executable, "-c", "print('reached the program')"],
        env=env, capture_output=True, text=True, timeout=CHILD_BOUND_S,
    )  # fmt: skip
    assert result.returncode == 70
    assert "reached the program" not in result.stdout
    assert "cannot start the simulation" in result.stderr


def test_the_shim_still_runs_a_sitecustomize_it_shadows(tmp_path: Path) -> None:
    other = tmp_path / "site"
    other.mkdir()
    (other / "sitecustomize.py").write_text("print('chained')\n", encoding="utf-8")
    env = dict(os.environ)
    env.pop(CONFIG_VARIABLE, None)
    env["PYTHONPATH"] = os.pathsep.join([str(SHIM_DIRECTORY), str(other)])
    result = subprocess.run(
        [sys.executable, "-c", "print('program')"],
        env=env, capture_output=True, text=True, timeout=CHILD_BOUND_S,
    )  # fmt: skip
    assert result.stdout.split() == ["chained", "program"]


def test_the_child_environment_puts_the_shim_first() -> None:
    env = child_environment({"PYTHONPATH": "/x", "HOME": "/h"}, "lab.yaml", vrpn=False)
    entries = env["PYTHONPATH"].split(os.pathsep)
    assert entries[0] == str(SHIM_DIRECTORY)
    assert entries[-1] == "/x"
    assert Path(entries[1], "swarmctl", "__init__.py").exists()
    assert env[CONFIG_VARIABLE] == str(Path("lab.yaml").resolve())
    assert env[VRPN_VARIABLE] == "0"
    assert env["HOME"] == "/h"


def test_usage_errors(tmp_path: Path) -> None:
    config = _config(tmp_path)
    missing = _run("sim", "exec", config, "--")
    assert missing.returncode == 2
    assert "give a COMMAND" in missing.stderr
    unknown = _run("sim", "exec", config, "--no-such-option", "--", "true")
    assert unknown.returncode == 2
    not_found = _run("sim", "exec", config, "--no-vrpn", "--", "no-such-program-here")
    assert not_found.returncode == 127
    bad_config = _run("sim", "exec", tmp_path / "nope.yaml", "--", "true")
    assert bad_config.returncode == 1
    assert "no such file" in bad_config.stderr
