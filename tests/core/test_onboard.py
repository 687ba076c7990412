"""Onboard mode on the pure core: mocap frames become packed broadcasts, plans become HL commands.

``configs/four-onboard.yaml`` (four vehicles on two dongles, two per channel) drives a
``SwarmCore`` with plain numbers, as ``test_rules`` does for offboard mode; the outputs are
decoded back with the protocol's own decoders.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from swarmctl.commands import EmergencyStop, GoTo, Land, Select, StartTrajectory, Takeoff
from swarmctl.config import load
from swarmctl.config.schema import BroadcastPayload, ControlMode, ControlModeConfig
from swarmctl.core import (
    BroadcastCommand,
    BroadcastFrame,
    LinkReading,
    SendCommands,
    SendSetpoints,
    TrajectoryUploaded,
    UploadTrajectory,
    WriteRecord,
)
from swarmctl.protocol import (
    EmergencyStopRequest,
    HlGoTo,
    HlLand,
    HlStartTrajectory,
    HlStop,
    HlTakeoff,
    LegacyEmergencyStop,
    PackedExternalPose,
    PackedExternalPosition,
    Port,
    decode_high_level_command,
    to_packet,
)
from swarmctl.recording.records import TickRecord, TickRows
from tests.core.test_rules import Flight

FOUR_ONBOARD = Path(__file__).resolve().parents[2] / "configs" / "four-onboard.yaml"


def _onboard_flight(broadcast: BroadcastPayload = BroadcastPayload.POSITIONS) -> Flight:
    config = load(FOUR_ONBOARD)
    config = replace(config, control=ControlModeConfig(ControlMode.ONBOARD, broadcast))
    flight = Flight(config)
    flight.connect()
    flight.run(0.1)
    assert flight.core.ready
    return flight


def _of(outputs: list[object], kind: type) -> list:  # type: ignore[type-arg]
    return [o for o in outputs if isinstance(o, kind)]


def test_the_shipped_onboard_config_is_onboard() -> None:
    assert load(FOUR_ONBOARD).onboard


def test_each_frame_is_broadcast_packed_per_dongle_with_the_address_byte_as_id() -> None:
    flight = _onboard_flight()
    flight.outputs.clear()
    flight.run(0.01)
    frames = _of(flight.outputs, BroadcastFrame)
    assert [(f.radio, f.channel) for f in frames] == [(0, 80), (1, 90)]
    items = {}
    for frame in frames:
        for packet in frame.packets:
            assert (packet.port, packet.channel) == (Port.LOCALIZATION, 2)
            for item in PackedExternalPosition.decode(packet.data).items:
                items[item.vehicle_id] = item.position
    assert items == {
        1: (-0.5, -0.5, 0.0),
        2: (0.5, -0.5, 0.0),
        3: (-0.5, 0.5, 0.0),
        4: (0.5, 0.5, 0.0),
    }
    # Onboard, no attitude setpoint goes out: the vehicles fly their own controllers.
    assert not _of(flight.outputs, SendSetpoints)


def test_a_stale_body_is_not_broadcast_and_poses_pack_two_per_packet() -> None:
    flight = _onboard_flight(BroadcastPayload.POSES)
    flight.hidden.add("cf2")
    flight.outputs.clear()
    flight.run(0.01)
    ids = []
    for frame in _of(flight.outputs, BroadcastFrame):
        for packet in frame.packets:
            ids += [item.vehicle_id for item in PackedExternalPose.decode(packet.data).items]
    assert sorted(ids) == [1, 3, 4]


def test_a_swarm_wide_takeoff_is_one_broadcast_per_channel() -> None:
    flight = _onboard_flight()
    flight.outputs.clear()
    flight.key(Takeoff())
    commands = _of(flight.outputs, BroadcastCommand)
    assert [(c.radio, c.channel) for c in commands] == [(0, 80), (1, 90)]
    for command in commands:
        takeoff = decode_high_level_command(command.packet.data)
        assert isinstance(takeoff, HlTakeoff)
        assert takeoff.group_mask == 0
        assert (takeoff.height, takeoff.duration) == (0.5, 2.0)
    assert not _of(flight.outputs, SendCommands)
    assert set(flight.core.flight_states().values()) == {"TAKEOFF"}


def test_one_vehicle_gets_its_commands_unicast_and_a_landing_ends_with_a_stop() -> None:
    flight = _onboard_flight()
    flight.key(Select(3))
    flight.outputs.clear()
    flight.key(Takeoff())
    (sent,) = _of(flight.outputs, SendCommands)
    ((index, packet),) = sent.packets
    assert index == 2
    assert isinstance(decode_high_level_command(packet.data), HlTakeoff)
    flight.run(2.1)
    assert flight.core.flight_states()["cf3"] == "HOVER"
    flight.outputs.clear()
    flight.key(GoTo(-0.5, 0.5, 1.0))
    (sent,) = _of(flight.outputs, SendCommands)
    goto = decode_high_level_command(sent.packets[0][1].data)
    assert isinstance(goto, HlGoTo)
    assert (goto.x, goto.y, goto.z) == (-0.5, 0.5, 1.0)
    assert goto.duration >= 1.0  # 0.5 m at goto_max_speed_mps 0.5
    flight.run(1.5)
    flight.outputs.clear()
    flight.key(Land())
    (sent,) = _of(flight.outputs, SendCommands)
    assert isinstance(decode_high_level_command(sent.packets[0][1].data), HlLand)
    flight.run(4.0)
    assert flight.core.flight_states()["cf3"] == "GROUNDED"
    sent_to_cf3 = [
        type(decode_high_level_command(p.data))
        for out in _of(flight.outputs, SendCommands)
        for _i, p in out.packets
    ]
    assert sent_to_cf3 == [HlLand, HlStop]


def _last_row(flight: Flight) -> TickRecord:
    rows = [
        row
        for out in _of(flight.outputs, WriteRecord)
        if isinstance(out.record, TickRows)
        for row in out.record.records()
    ]
    return rows[-1]


def test_the_sp_columns_are_the_vehicles_planner_replayed_on_the_ground() -> None:
    flight = _onboard_flight()
    flight.key(Takeoff())
    flight.outputs.clear()
    flight.run(0.5)
    early = _last_row(flight)
    assert early.vehicle == "cf4"
    assert (early.sp_x_m, early.sp_y_m) == (0.5, 0.5)
    assert early.sp_z_m is not None
    assert 0.0 < early.sp_z_m < 0.25  # the smooth start
    flight.run(1.6)
    top = _last_row(flight)
    assert top.sp_z_m == pytest.approx(0.5, abs=1e-6)
    # No controller runs on the ground: nothing commanded, no PID terms.
    assert (top.thrust_cmd, top.z_p_counts) == (0, None)


def test_space_broadcasts_the_emergency_stop_and_a_selection_sends_it_to_one() -> None:
    flight = _onboard_flight()
    flight.outputs.clear()
    flight.key(EmergencyStop())
    commands = _of(flight.outputs, BroadcastCommand)
    assert all(c.emergency for c in commands)
    assert {(c.channel, c.packet) for c in commands} == {
        (channel, packet)
        for channel in (80, 90)
        for packet in (to_packet(EmergencyStopRequest()), to_packet(LegacyEmergencyStop()))
    }
    flight = _onboard_flight()
    flight.outputs.clear()
    flight.key(EmergencyStop("cf2"))
    (sent,) = _of(flight.outputs, SendCommands)
    assert sent.emergency
    assert {i for i, _p in sent.packets} == {1}
    assert not _of(flight.outputs, BroadcastCommand)


FIGURE8 = Path(__file__).resolve().parents[2] / "configs" / "trajectories" / "figure8.csv"


def test_a_trajectory_is_uploaded_to_each_and_started_together_once_every_upload_ended() -> None:
    flight = _onboard_flight()
    flight.key(Takeoff())
    flight.run(2.1)
    flight.outputs.clear()
    text = FIGURE8.read_text(encoding="utf-8")
    flight.key(StartTrajectory(text, "figure8.csv"))
    uploads = _of(flight.outputs, UploadTrajectory)
    assert sorted(u.vehicle for u in uploads) == [0, 1, 2, 3]
    assert set(flight.core.flight_states().values()) == {"HOVER"}
    flight.outputs.clear()
    flight.give(TrajectoryUploaded(0))
    flight.give(TrajectoryUploaded(1, "no reply"))
    flight.give(TrajectoryUploaded(2))
    assert not _of(flight.outputs, BroadcastCommand)
    assert not _of(flight.outputs, SendCommands)
    flight.give(TrajectoryUploaded(3))
    states = flight.core.flight_states()
    assert states == {"cf1": "TRAJECTORY", "cf2": "HOVER", "cf3": "TRAJECTORY", "cf4": "TRAJECTORY"}
    # cf3 and cf4 are the whole of channel 90: one broadcast; cf1 shares 80 with cf2: unicast.
    (broadcast,) = _of(flight.outputs, BroadcastCommand)
    assert broadcast.channel == 90
    start = decode_high_level_command(broadcast.packet.data)
    assert isinstance(start, HlStartTrajectory)
    assert start.relative_position
    (unicast,) = _of(flight.outputs, SendCommands)
    assert [i for i, _p in unicast.packets] == [0]
    assert ("cf2", "trajectory upload failed, not flying it: no reply") in flight.alerts()


def test_a_vehicle_not_answering_unicast_polls_is_reported_once_until_it_answers() -> None:
    flight = _onboard_flight()
    for misses in (0, 1, 2, 3, 4, 5, 0, 3):
        flight.give(LinkReading(1, 1.0, 2.0, misses))
    silent = [text for name, text in flight.alerts() if name == "cf2" and "not answering" in text]
    assert len(silent) == 2
    assert silent[0].startswith("not answering unicast polls (3 in a row)")
