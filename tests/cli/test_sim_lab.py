"""``swarmctl sim exec`` as a lab: cflib's own rig procedures against configs/rig10.yaml.

Every test runs ``sim exec`` in its own session and kills that whole process group when it is
done, so a hung child (cflib threads, the simulated world) never outlives the test. No speed is
asserted: latency figures belong to ``tools/bench/bench_echo.py``; here the bounds are only "it
came back".
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from swarmctl.sim.firmware.bootloader import FLASH_REFUSED
from swarmctl.sim.firmware.nrf import RSSI_SAMPLE

pytest.importorskip("cflib")

ROOT = Path(__file__).resolve().parents[2]
RIG10 = ROOT / "configs" / "rig10.yaml"
SCRIPTS = Path(__file__).resolve().parent / "lab_scripts"
RIG = [f"radio://0/42/2M/E7E7E742{i:02X}" for i in range(1, 11)]


def sim_exec(
    *command: str | Path, config: Path = RIG10, vrpn: bool = False, timeout: float = 200.0
) -> subprocess.CompletedProcess[str]:
    """Run ``swarmctl sim exec CONFIG [--no-vrpn] -- COMMAND``; reap its process group always."""
    words = [sys.executable, "-m", "swarmctl", "sim", "exec", str(config)]
    words += ["--"] if vrpn else ["--no-vrpn", "--"]
    child = subprocess.Popen(
        [*words, *map(str, command)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    try:
        out, err = child.communicate(timeout=timeout)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(child.pid, signal.SIGKILL)
        child.wait()
    return subprocess.CompletedProcess(child.args, child.returncode, out, err)


def _lines(stdout: str, word: str) -> list[list[str]]:
    return [line.split()[1:] for line in stdout.splitlines() if line.startswith(word + " ")]


#: Each test starts a wall-clock simulation and several cflib connections (a TOC download is a
#: few seconds each on a busy machine): more than the suite's default per-test timeout.
LAB_TIMEOUT_S = 240

pytestmark = pytest.mark.timeout(LAB_TIMEOUT_S)


def test_connect_disconnect_reconnect_with_and_without_toc_cache_power_cycle_and_rssi(
    tmp_path: Path,
) -> None:
    result = sim_exec(sys.executable, SCRIPTS / "link_cycle.py", tmp_path, RIG[9])
    assert result.returncode == 0, result.stderr[-2000:]
    connects = _lines(result.stdout, "CONNECT")
    assert [(uri, label) for uri, label, *_ in connects] == [
        (RIG[9], label) for label in ("nocache", "fill", "cached")
    ]
    assert all(int(items) > 100 and value == "250.0" for _, _, items, value, _ in connects)
    assert len({items for _, _, items, _, _ in connects}) == 1  # the cache holds the same TOC
    assert any(tmp_path.iterdir()), "cflib wrote its TOC cache"
    ((uri, items, value),) = _lines(result.stdout, "POWERCYCLED")
    assert (uri, items, value) == (RIG[9], connects[0][2], "250.0")
    ((count, rssi),) = _lines(result.stdout, "RSSI")
    assert int(count) >= 5
    assert float(rssi) == pytest.approx(RSSI_SAMPLE)


def test_reboot_to_bootloader_and_back_with_flashing_refused() -> None:
    result = sim_exec(sys.executable, SCRIPTS / "bootloader.py", RIG[2])
    assert result.returncode == 0, result.stderr[-2000:]
    assert _lines(result.stdout, "STARTED") == [["True", "True"]]
    ((nrf_page, nrf_pages, stm_page, stm_pages),) = _lines(result.stdout, "TARGETS")
    assert (nrf_page, stm_page, stm_pages) == ("1024", "1024", "1024")
    assert int(nrf_pages) > 0
    assert _lines(result.stdout, "FLASH") == [["False", str(FLASH_REFUSED)]]
    assert _lines(result.stdout, "FIRMWARE") == [["True"]]
    assert _lines(result.stdout, "BACK") == [["250.0"]]


@pytest.mark.parametrize("vehicles", [1, 10])
def test_every_echo_comes_back_as_cflib_measures_it(vehicles: int) -> None:
    bench = ROOT / "tools" / "bench" / "cflib_echo.py"
    result = sim_exec(sys.executable, bench, vehicles, "--boot-wait", "0.5", "--steady", "3")
    assert result.returncode == 0, result.stderr[-2000:]
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["vehicles"] == vehicles
    # Generous: "it came back" on a busy machine; the figures themselves are the bench's.
    assert 0 < report["first_max_ms"] < 3000
    assert 0 < report["steady_max_ms"] < 3000
    assert report["steady_mean_ms"] <= report["steady_max_ms"]


def _mocap_pose(line: str) -> list[float]:
    record = json.loads(line)
    assert record["name"] == "cf1"
    assert not record["stale"]
    return [float(v) for v in record["position"]]


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port: int = probe.getsockname()[1]
        return port


def test_two_programs_at_once_and_two_in_a_row_share_one_world(tmp_path: Path) -> None:
    """A cflib script hops cf1 while a mocap monitor watches; a later step reads it again."""
    config = tmp_path / "rig10.yaml"  # rig10 on a free VRPN port (the machine is shared)
    text = RIG10.read_text(encoding="utf-8")
    config.write_text(text.replace(":3883", f":{_free_port()}"), encoding="utf-8")
    mocap = f"{sys.executable} -m swarmctl mocap {config} --body cf1 --json"
    move = f"{sys.executable} {SCRIPTS / 'move.py'} {RIG[0]} 0.6"
    script = f"{mocap} --duration 8 & {move}; wait; {mocap} --duration 0.5"
    result = sim_exec("sh", "-c", script, config=config, vrpn=True)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "address already in use" not in result.stderr
    assert _lines(result.stdout, "MOVED") == [[RIG[0]]]
    during, after = (line for line in result.stdout.splitlines() if line.startswith("{"))
    watched, later = _mocap_pose(during), _mocap_pose(after)
    start_x = -1.0  # cf1's start in rig10.yaml
    assert watched[0] - start_x > 0.05, "the monitor saw the hop move cf1"
    assert later == pytest.approx(watched, abs=0.01)  # the next step finds it where it landed
