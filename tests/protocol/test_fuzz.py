"""Every decoder, fed random and mutated bytes, returns a value or raises DecodeError, nothing else.

Each decoder gets one valid seed encoding; hypothesis mixes pure random bytes with mutations of
that seed (bit flips, truncation, extension), which reach past the first length check. When the
decoder accepts the input, re-encoding must give the same bytes back: a decoder may not invent
information it then cannot reproduce.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import pytest
from hypothesis import given, settings

from swarmctl import protocol as p
from swarmctl.errors import DecodeError, EncodeError
from tests.protocol.strategies import fuzz_input

if TYPE_CHECKING:
    from collections.abc import Callable

_ENTRY = p.LogBlockEntry.of(1, p.LogType.FLOAT)
_POSE_ITEM = p.PackedPoseItem(1, 2, 3, 4, 0xC000_0000)

#: (name, decoder, a valid payload for it).
CASES: list[tuple[str, Callable[[bytes], Any], bytes]] = [
    ("packet", p.CrtpPacket.decode, b"\x3c\x01\x02"),
    ("console", p.ConsoleText.decode, b"hello"),
    ("link_echo", p.LinkEcho.decode, b"\x00\x01"),
    ("source_request", p.SourceRequest.decode, b"\x00"),
    ("source_reply", p.SourceReply.decode, p.SourceReply().encode()),
    ("version_request", p.VersionRequest.decode, b"\x00"),
    ("version_reply", p.decode_version_reply, b"\x00\x0c\x00\x00\x00"),
    ("platform", p.PlatformMessage.decode, b"\x03\x01"),
    ("rpyt", p.Rpyt.decode, p.Rpyt(1.0, 2.0, 3.0, 4).encode()),
    ("generic_setpoint", p.decode_generic_setpoint, p.PositionSetpoint(1, 2, 3, 4).encode()),
    ("full_state", p.FullStateSetpoint.decode, b"\x06" + bytes(28)),
    ("cppm", p.CppmSetpoint.decode, p.CppmSetpoint(1, 2, 3, 4, (5,)).encode()),
    ("manual", p.ManualSetpoint.decode, p.ManualSetpoint(1, 2, 3, 4, True).encode()),
    ("notify_stop", p.NotifySetpointStop.decode, b"\x00\x01\x00\x00\x00"),
    ("ext_position", p.ExternalPosition.decode, p.ExternalPosition(1, 2, 3).encode()),
    (
        "localization_generic",
        p.decode_localization_generic,
        p.PackedExternalPose((_POSE_ITEM,)).encode(),
    ),
    ("packed_position", p.PackedExternalPosition.decode, bytes(14)),
    ("supervisor_command", p.decode_supervisor_command, b"\x81\x01\x00"),
    ("supervisor_query", p.InfoQuery.decode, b"\x0c"),
    ("supervisor_info", p.decode_supervisor_info_reply, b"\x8c\x18\x01"),
    ("high_level", p.decode_high_level_command, p.HlGoTo(1, 2, 3, 4, 5).encode()),
    ("high_level_reply", p.HighLevelReply.decode, b"\x07\x00\x00\x00"),
    ("toc_info_request", p.TocInfoRequest.decode, b"\x03"),
    ("toc_item_request", p.TocItemRequest.decode, b"\x02\x01\x00"),
    ("param_toc_info", p.ParamTocInfo.decode, p.ParamTocInfo(1, 2).encode()),
    ("log_toc_info", p.LogTocInfo.decode, p.LogTocInfo(1, 2).encode()),
    ("toc_item", p.decode_toc_item_reply, p.TocItem(1, 7, "pm", "vbat").encode()),
    ("param_read_request", p.ParamReadRequest.decode, b"\x01\x00"),
    ("param_read_reply", p.ParamReadReply.decode, b"\x01\x00\x00\x05"),
    ("param_write", p.ParamWrite.decode, b"\x01\x00\x05"),
    ("param_misc_request", p.decode_param_misc_request, b"\x00a\x00b\x00\x08\x01"),
    ("param_misc_reply", p.decode_param_misc_reply, b"\x07\x01\x00\x00\x01"),
    ("log_control_request", p.decode_log_control_request, p.CreateBlock(1, (_ENTRY,)).encode()),
    ("log_control_reply", p.LogControlReply.decode, b"\x06\x01\x00"),
    ("log_data", p.LogData.decode, b"\x01\x00\x00\x00\x00\x00\x80\x3f"),
    ("memory_count_request", p.MemoryCountRequest.decode, b"\x01"),
    ("memory_count_reply", p.MemoryCountReply.decode, b"\x01\x00"),
    ("memory_details_request", p.MemoryDetailsRequest.decode, b"\x02\x00"),
    ("memory_details_reply", p.MemoryDetailsReply.decode, p.MemoryDetailsReply(0, 1, 2).encode()),
]

#: Decoders that read a flag byte as "non-zero = true", as the firmware does, so that a byte
#: like 0x02 decodes but re-encodes as 0x01.
LENIENT = {"manual", "generic_setpoint", "supervisor_command", "supervisor_info", "high_level"}


def _reencode(value: Any) -> bytes:
    if isinstance(value, p.CrtpPacket):
        return value.encode()
    encoded: bytes = value.encode()
    return encoded


@pytest.mark.parametrize(("name", "decoder", "seed"), CASES, ids=[c[0] for c in CASES])
def test_seed_decodes(name: str, decoder: Callable[[bytes], Any], seed: bytes) -> None:
    assert _reencode(decoder(seed)) == seed


@pytest.mark.parametrize(("name", "decoder", "seed"), CASES, ids=[c[0] for c in CASES])
def test_decoder_fuzz(name: str, decoder: Callable[[bytes], Any], seed: bytes) -> None:
    @settings(max_examples=150, deadline=None)
    @given(fuzz_input(seed))
    def check(raw: bytes) -> None:
        try:
            value = decoder(raw)
        except DecodeError:
            return
        try:
            again = _reencode(value)
        except EncodeError as exc:
            raise AssertionError(
                f"{name}: decoded {value!r} from {raw.hex()}, cannot re-encode"
            ) from exc
        # Decoding what we re-encoded gives the same record (repr, so NaN compares equal).
        assert repr(decoder(again)) == repr(value)
        # Byte-exact, except for lenient flag bytes and NaN payloads: Python floats quieten a
        # signalling NaN on the f32 round trip, which changes bit 22.
        if name not in LENIENT and "nan" not in repr(value):
            assert again == raw, f"{name}: {raw.hex()} → {value!r} → {again.hex()}"

    check()


#: Record classes whose decoder is fuzzed through a dispatcher listed in ``CASES``.
VIA_DISPATCHER = {
    p.StopSetpoint, p.VelocityWorldSetpoint, p.ZDistanceSetpoint, p.AltHoldSetpoint,
    p.HoverSetpoint, p.PositionSetpoint, p.ExternalPose, p.PackedExternalPose,
    p.LegacyEmergencyStop, p.LegacyEmergencyStopWatchdog, p.ArmRequest, p.RecoverRequest,
    p.EmergencyStopRequest, p.EmergencyStopWatchdog, p.ArmReply, p.RecoverReply,
    p.InfoFlagReply, p.StateBitfieldReply, p.HlStop, p.HlTakeoff, p.HlLand, p.HlGoTo,
    p.HlSpiral, p.HlStartTrajectory, p.HlDefineTrajectory, p.TocItem, p.TocItemMissing,
    p.SetByNameRequest, p.ParamMiscRequest, p.SetByNameReply, p.ValueUpdated,
    p.ParamMiscReply, p.CreateBlock, p.AppendBlock, p.DeleteBlock, p.StartBlock, p.StopBlock,
    p.ResetLog, p.StartBlockV2, p.ProtocolVersionReply, p.FirmwareVersionReply,
    p.DeviceTypeReply, p.PackedPositionItem, p.PackedPoseItem, p.LogBlockEntry,
}  # fmt: skip


def test_every_decoder_is_fuzzed() -> None:
    direct = {getattr(decoder, "__self__", None) for _, decoder, _ in CASES}
    decodable = {
        obj
        for name in p.__all__
        if isinstance(obj := getattr(p, name), type) and hasattr(obj, "decode")
    }
    assert decodable - direct - VIA_DISPATCHER == set()
