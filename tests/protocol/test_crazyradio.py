"""Crazyradio USB protocol codec: golden bytes (crtp.md §1), round trips, fuzzing."""

from __future__ import annotations

import contextlib

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.model import DataRate
from swarmctl.protocol.crazyradio import (
    ControlRequest,
    InlineAckFrame,
    InlineOutFrame,
    RadioAck,
    RadioModel,
    RadioStatus,
    RadioVersion,
    ScanResult,
    VendorRequest,
    ard_ack_bytes,
    ard_delay_us,
    ard_value_for_ack_bytes,
    ard_value_for_delay_us,
    decode_address,
    encode_address,
    identify_model,
    pa_ard_delay_for_ack_bytes,
)

payloads = st.binary(min_size=0, max_size=32)
rates = st.sampled_from(list(DataRate))
retries = st.integers(0, 15)


# -- request codes and control requests -----------------------------------------------------------


def test_request_codes_match_the_firmware_table() -> None:
    assert VendorRequest.SET_RADIO_CHANNEL == 0x01
    assert VendorRequest.SET_RADIO_ADDRESS == 0x02
    assert VendorRequest.SET_DATA_RATE == 0x03
    assert VendorRequest.SET_RADIO_POWER == 0x04
    assert VendorRequest.SET_RADIO_ARD == 0x05
    assert VendorRequest.SET_RADIO_ARC == 0x06
    assert VendorRequest.ACK_ENABLE == 0x10
    assert VendorRequest.SET_CONT_CARRIER == 0x20
    assert VendorRequest.SCAN_CHANNELS == 0x21
    assert VendorRequest.SET_INLINE_MODE == 0x23
    assert VendorRequest.SET_PACKET_LOSS_SIMULATION == 0x30
    assert VendorRequest.LAUNCH_BOOTLOADER == 0xFF


@pytest.mark.parametrize(
    ("request_", "wire"),
    [
        (ControlRequest.vendor_out(VendorRequest.SET_RADIO_CHANNEL, 80), "4001500000000000"),
        (
            ControlRequest.vendor_out(
                VendorRequest.SET_RADIO_ADDRESS, data=bytes.fromhex("E7E7E7E701")
            ),
            "400200000000 0500 E7E7E7E701",
        ),
        (ControlRequest.vendor_out(VendorRequest.SET_RADIO_ARD, 0xA0), "4005a00000000000"),
        (
            ControlRequest.vendor_out(VendorRequest.SCAN_CHANNELS, 0, 125, b"\xff"),
            "402100007d000100ff",
        ),
        (ControlRequest.vendor_in(VendorRequest.SCAN_CHANNELS, 64), "c021000000004000"),
    ],
)
def test_control_request_golden_bytes(request_: ControlRequest, wire: str) -> None:
    assert request_.encode() == bytes.fromhex(wire)
    assert ControlRequest.decode(bytes.fromhex(wire)) == request_


def test_control_request_rejects_a_short_or_missing_data_stage() -> None:
    with pytest.raises(DecodeError, match="expected 5 data bytes, got 2"):
        ControlRequest.decode(bytes.fromhex("4002000000000500E7E7"))
    with pytest.raises(DecodeError, match="at least 8"):
        ControlRequest.decode(b"\x40\x01")
    with pytest.raises(EncodeError):
        ControlRequest(0x40, 0x02, length=5, data=b"\x01").encode()


@given(
    st.sampled_from([0x40, 0xC0]),
    st.integers(0, 255),
    st.integers(0, 0xFFFF),
    st.integers(0, 0xFFFF),
    st.binary(max_size=64),
)
def test_control_request_round_trip(
    kind: int, code: int, value: int, index: int, data: bytes
) -> None:
    if kind == 0xC0:
        request = ControlRequest.vendor_in(code, len(data), value, index)
    else:
        request = ControlRequest.vendor_out(code, value, index, data)
    assert ControlRequest.decode(request.encode()) == request


# -- status byte and legacy IN transfer -----------------------------------------------------------


@pytest.mark.parametrize(
    ("wire", "status"),
    [
        ("00", RadioStatus(False)),
        ("01", RadioStatus(True)),
        ("03", RadioStatus(True, power_detector=True)),
        ("31", RadioStatus(True, retries=3)),
        ("f3", RadioStatus(True, power_detector=True, retries=15)),
    ],
)
def test_status_byte_golden(wire: str, status: RadioStatus) -> None:
    assert RadioStatus.decode(bytes.fromhex(wire)) == status
    assert status.encode() == bytes.fromhex(wire)


def test_status_ignores_reserved_bits() -> None:
    assert RadioStatus.decode(b"\x0d") == RadioStatus(True, False, 0)


@given(st.booleans(), st.booleans(), retries)
def test_status_round_trip(ack: bool, power: bool, count: int) -> None:
    status = RadioStatus(ack, power, count)
    assert RadioStatus.decode(status.encode()) == status


@pytest.mark.parametrize(
    ("wire", "ack"),
    [
        ("00", RadioAck(False)),
        ("01f3", RadioAck(True, payload=b"\xf3")),
        ("13f7", RadioAck(True, True, 1, b"\xf7")),
        ("01" + "ab" * 32, RadioAck(True, payload=b"\xab" * 32)),
    ],
)
def test_radio_ack_golden(wire: str, ack: RadioAck) -> None:
    assert RadioAck.decode(bytes.fromhex(wire)) == ack
    assert ack.encode() == bytes.fromhex(wire)


@pytest.mark.parametrize(
    ("wire", "message"),
    [
        ("", "expected 1..33 bytes, got 0"),
        ("01" + "00" * 33, "expected 1..33 bytes, got 34"),
        ("00f3", "no payload without the ack bit"),
    ],
)
def test_radio_ack_rejects(wire: str, message: str) -> None:
    with pytest.raises(DecodeError, match=message):
        RadioAck.decode(bytes.fromhex(wire))


@given(st.booleans(), st.booleans(), retries, payloads)
def test_radio_ack_round_trip(ack: bool, power: bool, count: int, payload: bytes) -> None:
    record = RadioAck(ack, power, count, payload if ack else b"")
    assert RadioAck.decode(record.encode()) == record


# -- inline mode ----------------------------------------------------------------------------------


def test_inline_out_frame_golden() -> None:
    frame = InlineOutFrame(80, DataRate.RATE_2M, 0xE7E7E7E7E7, b"\xff")
    wire = bytes.fromhex("09 12 50 E7E7E7E7E7 FF")
    assert frame.encode() == wire
    assert InlineOutFrame.decode(wire) == frame
    no_ack = InlineOutFrame(2, DataRate.RATE_1M, 0xFFE7E7E7E7, b"", ack_enabled=False)
    assert no_ack.encode() == bytes.fromhex("08 01 02 FFE7E7E7E7")


def test_inline_out_frame_rejects() -> None:
    with pytest.raises(DecodeError, match="length byte 9, got 8"):
        InlineOutFrame.decode(bytes.fromhex("08 12 50 E7E7E7E7E7 FF"))
    with pytest.raises(DecodeError, match="inline data rate"):
        InlineOutFrame.decode(bytes.fromhex("08 13 50 E7E7E7E7E7"))
    with pytest.raises(DecodeError, match=r"8\.\.40 bytes"):
        InlineOutFrame.decode(b"\x03\x12\x50")
    with pytest.raises(EncodeError):
        InlineOutFrame(80, DataRate.RATE_2M, 1 << 40, b"").encode()
    with pytest.raises(EncodeError):
        InlineOutFrame(80, DataRate.RATE_2M, 1, bytes(33)).encode()


@given(st.integers(0, 255), rates, st.integers(0, (1 << 40) - 1), payloads, st.booleans())
def test_inline_out_round_trip(
    channel: int, rate: DataRate, address: int, payload: bytes, ack: bool
) -> None:
    frame = InlineOutFrame(channel, rate, address, payload, ack)
    assert InlineOutFrame.decode(frame.encode()) == frame


def test_inline_ack_frame_golden() -> None:
    assert InlineAckFrame(True, 1, b"\xf3").encode() == bytes.fromhex("03 11 F3")
    assert InlineAckFrame.decode(bytes.fromhex("03 11 F3")) == InlineAckFrame(True, 1, b"\xf3")
    with_rssi = InlineAckFrame(True, 0, b"\xf3", rssi_dbm=-45)
    assert with_rssi.encode() == bytes.fromhex("04 01 2D F3")
    assert InlineAckFrame.decode(bytes.fromhex("04 01 2D F3"), with_rssi=True) == with_rssi
    invalid = InlineAckFrame.decode(bytes.fromhex("02 06"))
    assert invalid.invalid_settings
    assert invalid.weak_signal
    assert not invalid.ack


def test_inline_ack_power_detector_is_the_opposite_of_weak_signal() -> None:
    assert InlineAckFrame(True, payload=b"\xf3").to_radio_ack().power_detector
    assert not InlineAckFrame(True, weak_signal=True).to_radio_ack().power_detector
    assert not InlineAckFrame(False).to_radio_ack().power_detector
    assert InlineAckFrame(True, rssi_dbm=-70).to_radio_ack().rssi_dbm == -70


def test_inline_ack_rejects() -> None:
    with pytest.raises(DecodeError, match="length byte 3, got 4"):
        InlineAckFrame.decode(bytes.fromhex("04 11 F3"))
    with pytest.raises(DecodeError, match=r"3\.\.35 bytes, got 2"):
        InlineAckFrame.decode(bytes.fromhex("02 11"), with_rssi=True)


@given(
    st.booleans(), retries, payloads, st.booleans(), st.booleans(), st.none() | st.integers(-255, 0)
)
def test_inline_ack_round_trip(
    ack: bool, count: int, payload: bytes, weak: bool, invalid: bool, rssi: int | None
) -> None:
    frame = InlineAckFrame(ack, count, payload, weak, invalid, rssi)
    assert InlineAckFrame.decode(frame.encode(), with_rssi=rssi is not None) == frame


# -- scan result ----------------------------------------------------------------------------------


def test_scan_result_golden() -> None:
    assert ScanResult.decode(bytes([2, 80, 125])) == ScanResult((2, 80, 125))
    assert ScanResult((2, 80)).encode() == b"\x02\x50"
    assert ScanResult.decode(b"") == ScanResult(())


def test_scan_result_of_64_bytes_means_nothing_found() -> None:
    assert ScanResult.decode(bytes(range(64))).channels == ()


def test_scan_result_rejects_impossible_channels() -> None:
    with pytest.raises(DecodeError, match=r"0\.\.125, got 200"):
        ScanResult.decode(bytes([2, 200]))
    with pytest.raises(EncodeError):
        ScanResult(tuple(range(64))).encode()


@given(st.lists(st.integers(0, 125), max_size=63))
def test_scan_result_round_trip(channels: list[int]) -> None:
    result = ScanResult(tuple(channels))
    assert ScanResult.decode(result.encode()) == result


# -- ARD, addresses, versions ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("delay_us", "value"),
    [(250, 0), (500, 1), (600, 1), (2000, 7), (4000, 15), (100, 0), (9000, 15)],
)
def test_ard_delay_encoding_follows_cflib(delay_us: int, value: int) -> None:
    assert ard_value_for_delay_us(delay_us) == value


def test_ard_wvalue_forms() -> None:
    assert ard_delay_us(0x00) == 250
    assert ard_delay_us(0x0F) == 4000
    assert ard_delay_us(0xA0) is None
    assert ard_value_for_ack_bytes(32) == 0xA0
    assert ard_value_for_ack_bytes(0) == 0x80
    assert ard_ack_bytes(0xA0) == 32
    assert ard_ack_bytes(0x05) is None
    with pytest.raises(EncodeError):
        ard_value_for_ack_bytes(33)


@pytest.mark.parametrize(
    ("rate", "ack_bytes", "delay_us"),
    [
        (DataRate.RATE_2M, 32, 500),
        (DataRate.RATE_2M, 5, 250),
        (DataRate.RATE_1M, 15, 250),
        (DataRate.RATE_1M, 16, 500),
        (DataRate.RATE_250K, 0, 250),
        (DataRate.RATE_250K, 8, 750),
        (DataRate.RATE_250K, 32, 1500),
    ],
)
def test_pa_firmware_ard_step_table(rate: DataRate, ack_bytes: int, delay_us: int) -> None:
    assert pa_ard_delay_for_ack_bytes(rate, ack_bytes) == delay_us


def test_address_bytes_are_most_significant_first() -> None:
    assert encode_address(0xE7E7E7E701) == bytes.fromhex("E7E7E7E701")
    assert decode_address(bytes.fromhex("E7E7E7E701")) == 0xE7E7E7E701
    assert decode_address(bytes.fromhex("E7E7E7")) == 0xE7E7E7
    with pytest.raises(DecodeError):
        decode_address(bytes(6))
    with pytest.raises(EncodeError):
        encode_address(1 << 40)


@pytest.mark.parametrize(("bcd", "text"), [(0x9955, "99.55"), (0x0504, "5.4"), (0x0053, "0.53")])
def test_version_reads_like_cflib(bcd: int, text: str) -> None:
    assert str(RadioVersion(bcd)) == text


@pytest.mark.parametrize(
    ("bcd", "product", "model"),
    [
        (0x9955, "Crazyradio PA USB Dongle", RadioModel.PA),
        (0x0504, "Crazyradio 2.0", RadioModel.CR2),
        (0x0053, "Crazyradio USB Dongle", RadioModel.PA),
        (0x0053, None, RadioModel.PA),
        (0x9955, None, RadioModel.PA),
        (0x0504, None, RadioModel.CR2),
        (0x0302, None, RadioModel.CR2),
        (0x0504, "Crazyradio PA USB Dongle", RadioModel.PA),
    ],
)
def test_model_identification(bcd: int, product: str | None, model: RadioModel) -> None:
    assert identify_model(bcd, product) is model


# -- fuzzing: decoders raise DecodeError and nothing else -----------------------------------------


@given(st.binary(max_size=80))
def test_decoders_only_raise_decode_error(data: bytes) -> None:
    decoders = [
        RadioStatus.decode,
        RadioAck.decode,
        InlineOutFrame.decode,
        InlineAckFrame.decode,
        lambda d: InlineAckFrame.decode(d, with_rssi=True),
        ScanResult.decode,
        ControlRequest.decode,
        decode_address,
    ]
    for decode in decoders:
        with contextlib.suppress(DecodeError):
            decode(data)
