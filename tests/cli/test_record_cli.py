"""``swarmctl mocap --record``, ``swarmctl sim vrpn --replay`` and ``logging.record_mocap`` as a
user runs them: subprocesses, bounded by the commands' own ``--duration`` and by reading their
output (``tests.children``), never by fixed sleeps."""

from __future__ import annotations

import subprocess
import sys
import time
from typing import TYPE_CHECKING

import pytest

from swarmctl.cli import main
from swarmctl.mocap.recording_file import read_recording
from tests.children import CHILD_BOUND_S, reap_process
from tests.cli.commands import ENV, FOUR, ROOT, STARTS, json_bodies, sim_vrpn, swarmctl

if TYPE_CHECKING:
    from pathlib import Path


def test_record_then_replay_the_recording_to_the_client(tmp_path: Path) -> None:
    recording = tmp_path / "four.vrpn"
    with sim_vrpn(str(FOUR), "--duration", "60") as (_, address):
        recorded = swarmctl(
            "mocap", "--server", f"tcp://{address}", "--duration", "1", "--json",
            "--record", recording,
        )  # fmt: skip
    assert recorded.returncode == 0, recorded.stderr
    assert f"to {recording}" in recorded.stderr
    script = read_recording(recording)
    assert set(script.devices) == set(STARTS)
    with sim_vrpn("--replay", str(recording), "--loop") as (process, address):
        replayed = swarmctl("mocap", "--server", address, "--duration", "1.5", "--json")
        process.terminate()  # Ctrl-C's cousin; the replay ends cleanly
        process.communicate(timeout=60)
    assert replayed.returncode == 0, replayed.stderr
    bodies = json_bodies(replayed.stdout)
    assert sorted(bodies) == sorted(STARTS)
    for name, start in STARTS.items():
        assert bodies[name]["position"] == pytest.approx(start, abs=0.005)
        assert int(bodies[name]["frames"]) > 0  # type: ignore[call-overload]


def test_a_replay_ends_after_its_last_frame(tmp_path: Path) -> None:
    hand = ROOT / "configs" / "recordings" / "hand-gesture.vrpn"
    with sim_vrpn("--replay", str(hand), "--speed", "20") as (process, address):
        watched = swarmctl("mocap", "--server", f"tcp://{address}", "--duration", "1.5", "--json")
        out, err = process.communicate(timeout=60)
    assert process.returncode == 0, err
    assert "frames, 1 passes" in out
    assert watched.returncode == 0, watched.stderr
    (hand_body,) = json_bodies(watched.stdout).values()
    assert hand_body["position"] == pytest.approx([0.0, -1.5, 0.2])  # the recording's end


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["sim", "vrpn"], "give a CONFIG, or --replay FILE"),
        (["sim", "vrpn", str(FOUR), "--loop"], "--speed and --loop need --replay FILE"),
        (["sim", "vrpn", "--replay", "missing.vrpn"], "recording missing.vrpn: cannot read it"),
        (["sim", "vrpn", "--replay", str(FOUR)], "VRPN log cookie"),
        (["mocap", "--sim", str(FOUR), "--record", str(FOUR)], "the file exists; not overwriting"),
    ],
    ids=["nothing", "loop", "missing", "not-vrpn", "exists"],
)
def test_bad_record_and_replay_arguments_are_one_line(args: list[str], message: str) -> None:
    result = swarmctl(*args)
    assert result.returncode != 0
    assert message in result.stderr
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_fly_records_the_mocap_stream_beside_its_csv(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    config = tmp_path / "one.yaml"
    text = (ROOT / "configs" / "one.yaml").read_text()
    config.write_text(text.replace("logging:\n", "logging:\n  record_mocap: true\n", 1))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    code = main(
        ["fly", str(config), "--sim", "--lockstep", "--duration", "3", "--log-dir", str(tmp_path)]
    )
    err = capsys.readouterr().err
    assert code == 0, err
    (csv,) = tmp_path.glob("flight-*[0-9].csv")
    vrpn = csv.with_suffix(".vrpn")
    assert f"mocap recording: {vrpn}" in err
    script = read_recording(vrpn)
    assert "cf1" in script.devices
    assert script.paced_by == "receive"
    assert script.duration_s > 1.0


def test_a_killed_recorder_leaves_a_recording_of_whole_records(tmp_path: Path) -> None:
    recording = tmp_path / "killed.vrpn"
    with sim_vrpn(str(FOUR), "--duration", "100") as (_, address):
        command = [sys.executable, "-m", "swarmctl", "mocap", "--server", f"tcp://{address}"]
        recorder = subprocess.Popen(
            [*command, "--json", "--record", str(recording)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            cwd=ROOT,
            env=ENV,
        )
        try:
            end = time.monotonic() + CHILD_BOUND_S
            while time.monotonic() < end and recorder.poll() is None:  # until ~1 s recorded
                if recording.exists() and recording.stat().st_size > 40_000:
                    break
                time.sleep(0.05)
            assert recorder.poll() is None, "the recorder ended by itself"
            recorder.kill()  # SIGKILL: no chance to flush or close anything
        finally:
            reap_process(recorder)
    script = read_recording(recording)
    assert script.truncated_bytes == 0  # every write was one whole record
    assert set(script.devices) == set(STARTS)
    assert len(script.frames) > 50
