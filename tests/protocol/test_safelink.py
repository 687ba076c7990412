"""Safelink state machines, host and nRF halves, alone and talking over a lossy link (§2.5)."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmctl.errors import ProtocolError
from swarmctl.protocol import (
    NULL_PACKET,
    SAFELINK_ENABLE,
    HostSafelink,
    VehicleSafelink,
    is_empty_ack,
    is_null_header,
    is_safelink_handshake,
)


def _connected() -> tuple[HostSafelink, VehicleSafelink]:
    host, vehicle = HostSafelink(), VehicleSafelink()
    reception = vehicle.on_unicast(host.handshake_packet())
    assert host.on_handshake_ack(reception.ack)
    return host, vehicle


def test_handshake_bytes_and_counter_reset() -> None:
    host, vehicle = HostSafelink(), VehicleSafelink()
    assert host.handshake_packet() == b"\xff\x05\x01"
    assert is_safelink_handshake(b"\xf3\x05\x01")
    assert not is_safelink_handshake(b"\xff\x05\x01\x00")
    reception = vehicle.on_unicast(SAFELINK_ENABLE)
    # The nRF consumes the handshake, echoes it in the same ack and resets to up=1, down=1.
    assert reception.delivered is None
    assert reception.ack == b"\xff\x05\x01"
    assert vehicle.enabled
    assert vehicle.curr_up
    assert vehicle.curr_down
    assert not host.on_handshake_ack(None)
    assert not host.on_handshake_ack(b"\xf3")
    assert host.on_handshake_ack(reception.ack)
    assert host.enabled
    assert not host.up
    assert not host.down


def test_host_stamps_headers_and_toggles_up_only_after_an_ack() -> None:
    host, _ = _connected()
    # up=0, down=0: a cflib RPYT header 0x3C becomes 0x30.
    assert host.transmit(b"\x3c\x01") == b"\x30\x01"
    with pytest.raises(ProtocolError, match="not acked"):
        host.transmit(b"\x3c\x02")
    assert host.on_no_ack() == b"\x30\x01"  # identical bytes after a failure
    assert (host.up, host.down) == (False, False)
    assert host.on_ack(b"\xf3") == b"\xf3"  # down bit 0 matches: new (empty) payload
    assert (host.up, host.down) == (True, True)
    assert host.transmit(b"\x3c\x02") == b"\x3c\x02"  # up=1, down=1
    assert host.on_ack(b"\xf3") is None  # down bit 0 but 1 expected: a repeat
    assert not host.up
    assert host.down
    with pytest.raises(ProtocolError, match="no packet in flight"):
        host.on_ack(b"\xf7")
    with pytest.raises(ProtocolError, match="no packet in flight"):
        host.on_no_ack()


def test_vehicle_drops_uplink_repeats_and_resends_the_same_downlink() -> None:
    _, vehicle = _connected()
    vehicle.queue_downlink(b"\x52\xaa")
    first = vehicle.on_unicast(b"\x30\x01")  # up 0 != curr_up 1: new; down 0 != 1: advance
    assert first.delivered == b"\x30\x01"
    assert first.ack == b"\x52\xaa"  # stamped with curr_down = 0
    repeat = vehicle.on_unicast(b"\x30\x01")  # the ack was lost, host resends
    assert repeat.delivered is None
    assert repeat.ack == first.ack
    after = vehicle.on_unicast(b"\x3c\x02")  # up 1, down 1: new uplink, downlink confirmed
    assert after.delivered == b"\x3c\x02"
    assert after.ack == b"\xf7"  # queue empty: empty ack with curr_down = 1
    assert vehicle.queued == 0


def test_downlink_queue_capacity() -> None:
    vehicle = VehicleSafelink(queue_capacity=2)
    assert vehicle.queue_downlink(b"\x01")
    assert vehicle.queue_downlink(b"\x02")
    assert not vehicle.can_queue()
    assert not vehicle.queue_downlink(b"\x03")
    with pytest.raises(ProtocolError):
        VehicleSafelink(queue_capacity=0)
    with pytest.raises(ProtocolError):
        vehicle.queue_downlink(b"")


def test_without_safelink_a_lost_ack_duplicates_uplink_and_loses_downlink() -> None:
    host, vehicle = HostSafelink(), VehicleSafelink()
    vehicle.queue_downlink(b"\x52\x01")
    vehicle.queue_downlink(b"\x52\x02")
    first = vehicle.on_unicast(host.transmit(b"\x3c\x01"))
    assert first.ack == b"\x52\x01"  # this ack is lost on the way back
    again = vehicle.on_unicast(host.on_no_ack())
    assert again.delivered == b"\x3c\x01"  # duplicate delivered
    assert host.on_ack(again.ack) == b"\x52\x02"  # the first downlink packet is gone


def test_side_channels_bypass_the_counters() -> None:
    _, vehicle = _connected()
    up_before = vehicle.curr_up
    reboot = vehicle.on_unicast(b"\xf3\xfe\xff")
    assert reboot.delivered == b"\xf3\xfe\xff"
    assert vehicle.curr_up == up_before
    assert is_empty_ack(reboot.ack)


def test_repeated_handshake_bug_is_reproducible_and_retry_recovers() -> None:
    vehicle = VehicleSafelink(repeat_handshake_bug=True)
    host = HostSafelink()
    assert vehicle.on_unicast(host.handshake_packet()).ack == SAFELINK_ENABLE  # ack lost
    second = vehicle.on_unicast(host.handshake_packet())
    assert not host.on_handshake_ack(second.ack)  # nrf issue #120: no echo
    third = vehicle.on_unicast(host.handshake_packet())
    assert host.on_handshake_ack(third.ack)


def test_handshake_refused_while_a_packet_is_in_flight() -> None:
    host, _ = _connected()
    host.transmit(NULL_PACKET)
    with pytest.raises(ProtocolError, match="in flight"):
        host.handshake_packet()
    host.reset()
    assert not host.enabled
    assert host.in_flight is None


def _run_lossy_link(seed: int, uplink_loss: float, ack_loss: float, stale_ack: float = 0.0) -> None:
    """Host and nRF over a channel that drops uplink packets and acks at random.

    With ``stale_ack`` the host sometimes reads the previous transaction's ack instead of the
    current one (a late ack, the "packet swap" of crtp.md §2.5): only the down-bit check keeps
    that payload from being delivered twice.
    """
    rng = random.Random(seed)
    uplink = [bytes((0x3C, n)) for n in range(40)]
    downlink = [bytes((0x50, n, 0xEE)) for n in range(40)]
    host, vehicle = HostSafelink(), VehicleSafelink(queue_capacity=8)

    for _ in range(200):  # cflib tries 10 times; loss here can be heavy
        if rng.random() >= uplink_loss:
            reception = vehicle.on_unicast(host.handshake_packet())
            if rng.random() >= ack_loss and host.on_handshake_ack(reception.ack):
                break
    assert host.enabled

    to_send, to_queue = list(uplink), list(downlink)
    delivered_up: list[bytes] = []
    received_down: list[bytes] = []
    raw = host.transmit(to_send.pop(0))
    previous_ack: bytes | None = None
    for _ in range(20_000):
        while to_queue and vehicle.can_queue():
            vehicle.queue_downlink(to_queue.pop(0))
        acked = None
        if rng.random() >= uplink_loss:
            reception = vehicle.on_unicast(raw)
            if reception.delivered is not None:
                delivered_up.append(reception.delivered)
            if rng.random() >= ack_loss:
                acked = reception.ack
            if previous_ack is not None and rng.random() < stale_ack:
                acked = previous_ack
            previous_ack = reception.ack
        if acked is None:
            raw = host.on_no_ack()
            continue
        payload = host.on_ack(acked)
        if payload is not None and not is_empty_ack(payload):
            received_down.append(payload)
        if len(received_down) == len(downlink) and not to_send:
            break
        raw = host.transmit(to_send.pop(0) if to_send else NULL_PACKET)

    # Strip the safelink stamps (host bits 2-3 were 0x0C before stamping) and the null pings.
    data_up = [
        bytes((p[0] & 0xF3 | 0x0C,)) + p[1:] for p in delivered_up if not is_null_header(p[0])
    ]
    assert data_up == uplink
    assert [bytes((p[0] & 0xF3,)) + p[1:] for p in received_down] == downlink


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    uplink_loss=st.floats(0.0, 0.5),
    ack_loss=st.floats(0.0, 0.5),
    stale_ack=st.floats(0.0, 0.3),
)
def test_lossy_link_delivers_everything_exactly_once_in_order(
    seed: int, uplink_loss: float, ack_loss: float, stale_ack: float
) -> None:
    _run_lossy_link(seed, uplink_loss, ack_loss, stale_ack)


def test_lossy_link_with_heavy_loss_and_late_acks() -> None:
    _run_lossy_link(seed=7, uplink_loss=0.6, ack_loss=0.6, stale_ack=0.3)
