"""Log port 5 of the simulated firmware: blocks created and started over real packets, data at
the requested period with the dynamics' values, the firmware's errnos, the 1 s rule (§7)."""

from __future__ import annotations

import itertools
import math
import struct

import pytest

from swarmctl import protocol as p
from swarmctl.sim.firmware.log import convert_log_value
from tests.sim._firmware_host import HOVER, HostLink, make_vehicle, packet

FLOAT = p.LogType.FLOAT
NAMES = ("stateEstimate.z", "stabilizer.thrust", "motor.m1", "pm.vbatMV", "acc.z", "gyro.x")


def _connected() -> tuple[HostLink, dict[str, tuple[int, p.LogType]]]:
    _, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.settle()
    toc = {i.complete_name: (i.ident, p.LogType(i.type_byte)) for i in vehicle.log.toc_items}
    return link, toc


def _control(link: HostLink, record: p.RoutedRecord) -> p.LogControlReply:
    reply = link.request(record, port=p.Port.LOG, channel=1, prefix=record.encode()[:1])
    return p.LogControlReply.decode(reply.data)


def _entries(
    toc: dict[str, tuple[int, p.LogType]], names: tuple[str, ...]
) -> tuple[p.LogBlockEntry, ...]:
    return tuple(p.LogBlockEntry.of(*toc[name]) for name in names)


def test_a_100_hz_block_carries_the_dynamics_values_at_the_requested_period() -> None:
    link, toc = _connected()
    swarm = link.vehicle.swarm
    link.send(p.Rpyt(0.0, 0.0, 0.0, 0))  # thrust lock off
    entries = _entries(toc, NAMES)
    layout = p.LogBlockLayout.from_entries(entries)
    assert _control(link, p.CreateBlock(7, entries)).errno == p.Errno.OK
    assert _control(link, p.StartBlock(7, 1)).errno == p.Errno.OK  # 1 × 10 ms
    # The host talks at 400 Hz, climbing at 1.2 × hover and feeding the true position back as
    # mocap would, so the values keep changing; it notes what the dynamics say after every
    # packet, which lands on every whole 10 ms.
    truth: dict[int, tuple[float, ...]] = {}
    samples: list[p.LogData] = []
    end = link.t + 1.0
    while link.t < end:
        if round(link.t / link.step) % 2:
            link.send(p.Rpyt(0.0, 0.0, 0.0, round(1.2 * HOVER)))
        else:
            link.send(p.ExternalPosition(*(float(v) for v in swarm.position[0])))
        stamp = round((link.t - link.vehicle.boot_time) * 1000)
        truth[stamp] = tuple(swarm.log_value(0, name) for name in NAMES)
        samples += [p.LogData.decode(r.data) for r in link.inbox if r.port is p.Port.LOG]
        link.inbox.clear()
    assert len(samples) >= 95
    stamps = [s.timestamp_ms for s in samples]
    assert all(b - a == 10 for a, b in itertools.pairwise(stamps))
    assert {s.block_id for s in samples} == {7}
    heights = [layout.decode_values(s.values)[0] for s in samples]
    assert heights[0] < 0.01 < heights[-1], "the vehicle lifted off while logging"
    for sample in samples:
        expected = truth[sample.timestamp_ms]
        decoded = layout.decode_values(sample.values)
        for name, got, want in zip(NAMES, decoded, expected, strict=True):
            kind = toc[name][1]
            if kind is FLOAT:
                assert got == pytest.approx(want, rel=1e-6, abs=1e-9), name
            else:
                assert got == int(want), name


def test_start_v2_in_milliseconds_stop_and_period_zero_sends_once() -> None:
    link, toc = _connected()
    entries = _entries(toc, ("pm.vbat", "supervisor.info"))
    assert _control(link, p.CreateBlock(1, entries)).errno == p.Errno.OK
    assert _control(link, p.StartBlockV2(1, 25)).errno == p.Errno.OK
    link.poll(160)  # 0.4 s
    stamps = [p.LogData.decode(r.data).timestamp_ms for r in link.inbox if r.channel == 2]
    link.inbox.clear()
    assert len(stamps) >= 14
    assert {b - a for a, b in itertools.pairwise(stamps)} == {25}
    assert _control(link, p.StopBlock(1)).errno == p.Errno.OK
    link.poll(10)
    link.inbox.clear()
    assert link.nothing_on(p.Port.LOG, 2, polls=80)
    assert _control(link, p.StartBlock(1, 0)).errno == p.Errno.OK
    link.poll(10)
    once = [r for r in link.inbox if r.channel == 2]
    assert len(once) == 1
    (vbat, info) = p.LogBlockLayout.from_entries(entries).decode_values(
        p.LogData.decode(once[0].data).values
    )
    assert vbat == pytest.approx(float(link.vehicle.swarm.vbat[0]), rel=1e-3)
    assert int(info) & 0x8  # canFly on the floor: the CF2 armed itself


def test_block_errnos_follow_log_c() -> None:
    link, toc = _connected()
    floats = [name for name, (_, kind) in toc.items() if kind is FLOAT]
    six = _entries(toc, tuple(floats[:6]))
    assert _control(link, p.CreateBlock(1, six)).errno == p.Errno.OK
    assert _control(link, p.CreateBlock(1, six)).errno == p.Errno.EEXIST
    # 6 floats = 24 bytes; one more float is 28 > 26: E2BIG, and a u16 still fits.
    assert _control(link, p.AppendBlock(1, _entries(toc, (floats[6],)))).errno == p.Errno.E2BIG
    assert _control(link, p.AppendBlock(1, _entries(toc, ("pm.vbatMV",)))).errno == p.Errno.OK
    assert _control(link, p.AppendBlock(9, six)).errno == p.Errno.ENOENT
    unknown = (p.LogBlockEntry.of(len(toc) + 3, FLOAT),)
    assert _control(link, p.CreateBlock(2, unknown)).errno == p.Errno.ENOENT
    assert _control(link, p.StartBlock(42, 10)).errno == p.Errno.ENOENT
    assert _control(link, p.DeleteBlock(42)).errno == p.Errno.ENOENT
    assert _control(link, p.DeleteBlock(2)).errno == p.Errno.OK
    # E2BIG leaves the entries before the failing one in the block, as log.c does.
    partial = _entries(toc, tuple(floats[:7]))
    assert _control(link, p.CreateBlock(3, partial)).errno == p.Errno.E2BIG
    assert link.vehicle.log.ops_in_use() == 7 + 6
    unknown_command = link.request(
        packet(p.Port.LOG, 1, b"\x0f\x03"), port=p.Port.LOG, channel=1, prefix=b"\x0f"
    )
    assert unknown_command.data == bytes((0x0F, 3, p.Errno.ENOEXEC))
    assert _control(link, p.ResetLog()).errno == p.Errno.OK
    assert link.vehicle.log.block_ids == ()


def test_sixteen_blocks_and_128_variables_then_enomem() -> None:
    link, toc = _connected()
    one = _entries(toc, ("pm.state",))
    for block in range(16):
        assert _control(link, p.CreateBlock(block, one)).errno == p.Errno.OK
    assert _control(link, p.CreateBlock(16, one)).errno == p.Errno.ENOMEM
    assert _control(link, p.ResetLog()).errno == p.Errno.OK
    nine = _entries(toc, ("pm.state",) * 9)  # 9 one-byte entries per packet
    for block in range(14):
        assert _control(link, p.CreateBlock(block, nine)).errno == p.Errno.OK  # 126 ops
    assert _control(link, p.CreateBlock(14, nine)).errno == p.Errno.ENOMEM
    assert link.vehicle.log.ops_in_use() == 128


def test_one_second_without_radio_resets_the_log_system() -> None:
    link, toc = _connected()
    assert _control(link, p.CreateBlock(4, _entries(toc, ("pm.vbat",)))).errno == p.Errno.OK
    assert _control(link, p.StartBlock(4, 5)).errno == p.Errno.OK  # 50 ms
    link.poll(100)
    assert any(r.channel == 2 for r in link.inbox)
    link.inbox.clear()
    link.t += 1.5  # the host goes quiet
    link.poll(40)
    assert link.vehicle.statistics().log_resets == 1
    assert link.vehicle.log.block_ids == ()
    assert not [r for r in link.inbox if r.channel == 2 and r.data[0] == 4 and r.data]
    assert _control(link, p.StartBlock(4, 5)).errno == p.Errno.ENOENT


def test_a_quiet_second_with_no_running_block_resets_nothing() -> None:
    link, toc = _connected()
    assert _control(link, p.CreateBlock(4, _entries(toc, ("pm.vbat",)))).errno == p.Errno.OK
    link.t += 2.0
    link.poll(10)
    assert link.vehicle.log.block_ids == (4,)
    assert link.vehicle.statistics().log_resets == 0


@pytest.mark.parametrize(
    ("value", "storage", "fetch", "expected"),
    [
        (1.5, FLOAT, p.LogType.FP16, struct.pack("<e", 1.5)),
        (1e6, FLOAT, p.LogType.FP16, struct.pack("<e", math.inf)),
        (-2.9, FLOAT, p.LogType.INT8, struct.pack("<b", -2)),
        (300.7, FLOAT, p.LogType.UINT8, bytes((300 & 0xFF,))),
        (1e12, FLOAT, p.LogType.INT32, struct.pack("<i", 2**31 - 1)),
        (40000.0, p.LogType.UINT16, FLOAT, struct.pack("<f", 40000.0)),
        (-1.0, p.LogType.INT8, p.LogType.UINT16, struct.pack("<H", 0xFFFF)),
        (70000.0, p.LogType.UINT16, p.LogType.UINT32, struct.pack("<I", 70000 - 65536)),
        (math.nan, FLOAT, p.LogType.INT16, b"\x00\x00"),
    ],
)
def test_values_are_converted_to_the_fetch_type_as_the_firmware_does(
    value: float, storage: p.LogType, fetch: p.LogType, expected: bytes
) -> None:
    assert convert_log_value(value, storage, fetch) == expected


def test_storage_nibble_of_the_request_is_ignored_and_fetch_type_is_used() -> None:
    link, toc = _connected()
    ident, kind = toc["pm.vbat"]
    assert kind is FLOAT
    entry = p.LogBlockEntry(ident, p.LogType.UINT8, p.LogType.FP16)  # "stored u8, fetch FP16"
    assert _control(link, p.CreateBlock(5, (entry,))).errno == p.Errno.OK
    assert _control(link, p.StartBlock(5, 0)).errno == p.Errno.OK
    link.poll(6)
    (data,) = [p.LogData.decode(r.data) for r in link.inbox if r.channel == 2]
    (half,) = struct.unpack("<e", data.values)
    assert half == pytest.approx(float(link.vehicle.swarm.vbat[0]), abs=2e-3)
