"""TOC records shared by log and param, and the TOC CRC (crtp.md §7, §8)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol import (
    LogTocInfo,
    ParamTocInfo,
    TocInfoRequest,
    TocItem,
    TocItemMissing,
    TocItemRequest,
    decode_toc_item_reply,
    toc_crc,
)
from tests.protocol.strategies import name_text, u8, u16, u32


def test_request_goldens() -> None:
    assert TocInfoRequest().encode() == b"\x03"
    assert TocItemRequest(5).encode() == b"\x02\x05\x00"
    assert TocItemRequest(0x0102).encode() == b"\x02\x02\x01"


def test_info_goldens() -> None:
    # 03, u16 count 2, u32 CRC 0x12345678 little-endian: 7 bytes.
    assert ParamTocInfo(2, 0x12345678).encode() == bytes.fromhex("03020078563412")
    # Log adds u8 max blocks 16 (0x10) and u8 max ops 128 (0x80): 9 bytes.
    assert LogTocInfo(3, 0xDEADBEEF).encode() == bytes.fromhex("030300efbeadde1080")


def test_item_goldens() -> None:
    # 02, id 1, type 07 (log float), "pm\0vbat\0".
    item = TocItem(1, 0x07, "pm", "vbat")
    assert item.encode() == b"\x02\x01\x00\x07pm\x00vbat\x00"
    assert item.complete_name == "pm.vbat"
    assert decode_toc_item_reply(item.encode()) == item
    assert TocItemMissing().encode() == b"\x02"
    assert decode_toc_item_reply(b"\x02") == TocItemMissing()


def test_item_limits() -> None:
    with pytest.raises(EncodeError, match="30"):
        TocItem(0, 1, "g" * 13, "n" * 12).encode()  # 4 + 14 + 13 = 31 bytes
    with pytest.raises(EncodeError, match="NUL"):
        TocItem(0, 1, "a\0b", "c").encode()
    with pytest.raises(DecodeError, match="no NUL"):
        TocItem.decode(b"\x02\x01\x00\x07pm\x00vbat")
    with pytest.raises(DecodeError, match="nothing after"):
        TocItem.decode(b"\x02\x01\x00\x07pm\x00vbat\x00x")


def test_crc_changes_with_the_toc_and_ignores_order() -> None:
    a, b = TocItem(0, 7, "pm", "vbat"), TocItem(1, 2, "pm", "vbatMV")
    assert toc_crc([a, b]) == toc_crc([b, a])
    assert toc_crc([a, b]) != toc_crc([a])
    assert toc_crc([a, b]) != toc_crc([a, TocItem(1, 1, "pm", "vbatMV")])
    assert toc_crc([]) == 0


items = st.builds(TocItem, u16, u8, name_text, name_text)


@given(items)
def test_item_round_trip(item: TocItem) -> None:
    assert decode_toc_item_reply(item.encode()) == item


@given(u16, u32, u8, u8)
def test_info_round_trip(count: int, crc: int, blocks: int, ops: int) -> None:
    assert ParamTocInfo.decode(ParamTocInfo(count, crc).encode()) == ParamTocInfo(count, crc)
    record = LogTocInfo(count, crc, blocks, ops)
    assert LogTocInfo.decode(record.encode()) == record


@given(u16)
def test_item_request_round_trip(ident: int) -> None:
    assert TocItemRequest.decode(TocItemRequest(ident).encode()) == TocItemRequest(ident)
