"""``parse_radio_uri``: dongle index vs serial, ranges, address padding (crtp.md §1.8)."""

from __future__ import annotations

import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.model import DataRate, RadioUri, parse_radio_uri


@pytest.mark.parametrize(
    ("netloc", "dongle"),
    [
        ("0", 0),
        ("12", 12),
        ("999999999", 999_999_999),  # 9 digits: still an index
        ("0123456789", "0123456789"),  # 10 digits: a serial, as cflib reads it
        ("E7E7E7E7E7", "E7E7E7E7E7"),
        ("abc", "abc"),  # not all digits: a serial
    ],
)
def test_dongle_is_an_index_or_a_serial(netloc: str, dongle: int | str) -> None:
    uri = parse_radio_uri(f"radio://{netloc}/80/2M/E7E7E7E7E7")
    assert uri.dongle == dongle
    assert type(uri.dongle) is type(dongle)


@pytest.mark.parametrize("channel", [0, 2, 80, 125])
def test_channels_in_range(channel: int) -> None:
    assert parse_radio_uri(f"radio://0/{channel}/2M/E7").channel == channel


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("radio://0/126/2M/E7", "channel 126 is out of range 0-125"),
        ("radio://0/-1/2M/E7", "channel '-1' is not a number"),
        ("radio://0/x/2M/E7", "channel 'x' is not a number"),
        ("radio://0/80/2G/E7", "data rate '2G' is not one of 250K, 1M, 2M"),
        ("radio://0/80/2M/E7E7E7E7E7E7", "address 'E7E7E7E7E7E7' has more than 10 hex digits"),
        ("radio://0/80/2M/XYZ", "address 'XYZ' is not hexadecimal"),
        ("radio://0/80/2M/0xE7", "address '0xE7' is not hexadecimal"),
        ("radio://0/80/2M/E7_E7", "address 'E7_E7' is not hexadecimal"),
        ("radio://0/80/2M/+E7", "address '+E7' is not hexadecimal"),
        ("usb://0", "'usb://0' does not start with radio://"),
        (
            "radio://0/80/2M",
            "'radio://0/80/2M' is not radio://<dongle>/<channel>/<250K|1M|2M>/<address hex>",
        ),
        (
            "radio://0//2M/E7",
            "'radio://0//2M/E7' is not radio://<dongle>/<channel>/<250K|1M|2M>/<address hex>",
        ),
    ],
)
def test_invalid_uris_name_the_part(text: str, message: str) -> None:
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        parse_radio_uri(text)


def test_rates_are_case_insensitive() -> None:
    assert parse_radio_uri("radio://0/80/250k/E7").datarate is DataRate.RATE_250K
    assert parse_radio_uri("radio://0/80/1m/E7").datarate is DataRate.RATE_1M


def test_short_address_is_left_padded() -> None:
    uri = parse_radio_uri("radio://0/80/2M/e7")
    assert uri.address == 0xE7
    assert str(uri) == "radio://0/80/2M/00000000E7"
    assert uri.address_bytes == bytes([0, 0, 0, 0, 0xE7])


def test_query_is_ignored() -> None:
    uri = parse_radio_uri("radio://1/90/2M/E7E7E7E701?rate_limit=100")
    assert uri == RadioUri(dongle=1, channel=90, datarate=DataRate.RATE_2M, address=0xE7E7E7E701)


@given(
    dongle=st.integers(0, 999_999_999) | st.text("ABCDEF0123456789", min_size=10, max_size=16),
    channel=st.integers(0, 125),
    datarate=st.sampled_from(DataRate),
    address=st.integers(0, 2**40 - 1),
)
def test_str_round_trips(dongle: int | str, channel: int, datarate: DataRate, address: int) -> None:
    uri = RadioUri(dongle=dongle, channel=channel, datarate=datarate, address=address)
    assert parse_radio_uri(str(uri)) == uri
