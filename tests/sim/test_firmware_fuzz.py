"""Fuzz: random and mutated packets never crash the simulated firmware and never move it.

Two vehicles hover side by side in one swarm, fed the same keep-alive setpoints at the same
times; only the first also gets the fuzz. Packets that could legitimately act (a well-formed
setpoint, a parameter write, an e-stop, a localization sample, a bootloader command …) are
filtered out with the protocol core's own decoders, so whatever is left is malformed or
harmless — and the two vehicles must end in exactly the same flight state.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swarmctl import protocol as p
from swarmctl.errors import DecodeError
from swarmctl.sim.air import RadioPipe
from swarmctl.sim.firmware.crazyflie import SimCrazyflie
from tests.sim._firmware_host import HOVER, PIPE, make_vehicle

if TYPE_CHECKING:
    from collections.abc import Callable

OWN_ID = PIPE.address & 0xFF
SEEDS = [
    p.to_packet(record).encode()
    for record in (
        p.Rpyt(1.0, -2.0, 3.0, 40000),
        p.PositionSetpoint(0.0, 0.0, 1.0, 0.0),
        p.HoverSetpoint(0.1, 0.0, 0.0, 0.5),
        p.VelocityWorldSetpoint(0.0, 0.0, 0.5, 0.0),
        p.ManualSetpoint(0.0, 0.0, 0.0, 50000),
        p.StopSetpoint(),
        p.NotifySetpointStop(),
        p.ParamWrite.of(3, p.ParamType.FLOAT, 1.0),
        p.SetByNameRequest.of("stabilizer.stop", p.ParamType.U8, 1),
        p.ParamReadRequest(3),
        p.ExternalPosition(1.0, 2.0, 3.0),
        p.ExternalPose(1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0),
        p.PackedExternalPosition((p.PackedPositionItem(OWN_ID, 1, 2, 3),)),
        p.EmergencyStopRequest(),
        p.ArmRequest(False),
        p.RecoverRequest(),
        p.InfoQuery(p.SupervisorQuery.GET_STATE_BITFIELD),
        p.HlTakeoff(1.0, 2.0),
        p.HlGoTo(1.0, 0.0, 1.0, 0.0, 2.0),
        p.HlStop(),
        p.CreateBlock(1, (p.LogBlockEntry.of(0, p.LogType.FLOAT),)),
        p.StartBlock(1, 1),
        p.ResetLog(),
        p.SourceRequest(),
        p.VersionRequest(p.VersionCommand.GET_PROTOCOL_VERSION),
        p.LinkEcho(b"hello"),
        p.MemoryCountRequest(),
    )
] + [b"\xff", b"\xf3\xfe\xf0\x01", b"\xf3\x03\x01\x10", b"\xff\x05\x01"]


def could_act(raw: bytes) -> bool:
    """True for a packet the firmware may legitimately act on (the fuzz skips those)."""
    if not raw:
        return False
    header, data = raw[0], raw[1:]
    if header & p.HEADER_MASK == p.NULL_HEADER:
        return len(data) >= 1 and data[0] in (0xFE, 0x03, 0x05)
    port, channel = header >> 4, header & 0x03
    if port in (p.Port.PARAM, p.Port.GENERIC_SETPOINT) and channel != 0:
        return True
    decoders: dict[tuple[int, int], Callable[[bytes], object]] = {
        (p.Port.COMMANDER, 0): p.Rpyt.decode,
        (p.Port.GENERIC_SETPOINT, 0): p.decode_generic_setpoint,
        (p.Port.LOCALIZATION, 0): p.ExternalPosition.decode,
        (p.Port.LOCALIZATION, 1): p.decode_localization_generic,
        (p.Port.LOCALIZATION, 2): p.PackedExternalPosition.decode,
        (p.Port.SUPERVISOR, 1): p.decode_supervisor_command,
        (p.Port.PLATFORM, 0): p.PlatformMessage.decode,
    }
    decoder = decoders.get((port, channel))
    if port == p.Port.HIGH_LEVEL:
        return channel == 0 and bool(data) and data[0] in {int(c) for c in p.HighLevelCommand}
    if decoder is None:
        return False
    try:
        decoder(data)
    except DecodeError:
        return False
    return True


@st.composite
def mutated(draw: st.DrawFn) -> bytes:
    raw = bytearray(draw(st.sampled_from(SEEDS)))
    for _ in range(draw(st.integers(1, 3))):
        how = draw(st.sampled_from(["cut", "grow", "flip", "header"]))
        if how == "cut" and raw:
            del raw[draw(st.integers(0, len(raw) - 1)) :]
        elif how == "grow":
            raw += draw(st.binary(min_size=1, max_size=4))
        elif how == "flip" and raw:
            raw[draw(st.integers(0, len(raw) - 1))] ^= 1 << draw(st.integers(0, 7))
        else:
            raw[:1] = bytes((draw(st.integers(0, 255)),))
    return bytes(raw[:32])


PACKETS = st.one_of(st.binary(min_size=0, max_size=32), mutated())


def _hovering_pair() -> tuple[SimCrazyflie, SimCrazyflie]:
    swarm, fuzzed = make_vehicle(n=2)
    twin = SimCrazyflie(
        swarm, 1, RadioPipe(80, PIPE.datarate, 0xE7E7E7E70B), timeline=fuzzed.timeline
    )
    for lane in (0, 1):
        swarm.set_pose(lane, (0.5 * lane, 0.0, 1.0))
        swarm.spawn_hovering(lane)
    _keep_alive((fuzzed, twin), 0.001, thrust=0)  # the thrust lock opens
    _keep_alive((fuzzed, twin), 0.002)
    return fuzzed, twin


def _keep_alive(vehicles: tuple[SimCrazyflie, ...], now: float, thrust: int = HOVER) -> None:
    raw = p.to_packet(p.Rpyt(0.0, 0.0, 0.0, thrust)).encode()
    for vehicle in vehicles:
        vehicle.on_unicast(raw, now)


def _assert_same_flight_state(fuzzed: SimCrazyflie, twin: SimCrazyflie) -> None:
    swarm = fuzzed.swarm
    assert swarm is twin.swarm
    offset = np.array([0.5, 0.0, 0.0])
    np.testing.assert_allclose(swarm.position[1] - offset, swarm.position[0], atol=1e-9)
    for rows in (swarm.velocity, swarm.quaternion, swarm.motor_pwm, swarm.body_rates):
        np.testing.assert_allclose(rows[0], rows[1], atol=1e-9)
    assert swarm.thrust_cmd[0] == swarm.thrust_cmd[1]
    assert swarm.supervisor_state[0] == swarm.supervisor_state[1]
    assert swarm.position_estimate[0][2] == swarm.position_estimate[1][2]
    assert fuzzed.thrust_locked == twin.thrust_locked
    assert fuzzed.pipe == PIPE


def _run(packets: list[bytes], broadcast: bool) -> None:
    fuzzed, twin = _hovering_pair()
    now = 0.01
    for k, raw in enumerate(packets):
        now += 0.003
        if k % 4 == 0:
            _keep_alive((fuzzed, twin), now - 0.001)
        if could_act(raw):
            continue
        if broadcast:
            fuzzed.on_broadcast(raw, now)
        else:
            assert fuzzed.on_unicast(raw, now) is not None
    fuzzed.timeline.advance(now + 0.2)
    _assert_same_flight_state(fuzzed, twin)
    assert float(fuzzed.swarm.thrust_cmd[0]) == HOVER  # still hovering, not stopped


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(PACKETS, min_size=1, max_size=60))
def test_unicast_fuzz_never_raises_and_never_moves_the_vehicle(packets: list[bytes]) -> None:
    _run(packets, broadcast=False)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(PACKETS, min_size=1, max_size=60))
def test_broadcast_fuzz_never_raises_and_never_moves_the_vehicle(packets: list[bytes]) -> None:
    _run(packets, broadcast=True)


def test_the_filter_lets_real_commands_through_so_the_comparison_can_fail() -> None:
    fuzzed, twin = _hovering_pair()
    stop = p.to_packet(p.StopSetpoint()).encode()
    assert could_act(stop)
    fuzzed.on_unicast(stop, 0.02)
    fuzzed.timeline.advance(0.3)
    assert float(fuzzed.swarm.thrust_cmd[0]) == 0.0
    assert float(twin.swarm.thrust_cmd[1]) == HOVER
