"""Compressed quaternion: golden values, accuracy and range safety (crtp.md §4.2)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol import compress_quaternion, decompress_quaternion
from tests.protocol.strategies import u32

unit = st.floats(-1.0, 1.0, allow_nan=False)
quaternions = st.tuples(unit, unit, unit, unit).filter(lambda q: sum(c * c for c in q) > 1e-6)


def test_identity_golden() -> None:
    # Largest component w (index 3) goes in bits 31-30; x, y, z are 0 → 3 << 30.
    assert compress_quaternion((0.0, 0.0, 0.0, 1.0)) == 0xC000_0000
    assert decompress_quaternion(0xC000_0000) == (0.0, 0.0, 0.0, 1.0)


def test_quarter_turn_about_z_golden() -> None:
    # (0, 0, √½, √½): z and w tie, the first (index 2) wins. The others are x = 0, y = 0 and
    # w = √½ → magnitude round(√½ × √2 × 511) = 511 in the lowest 10 bits: 2 << 30 | 0x1FF.
    half = math.sqrt(0.5)
    assert compress_quaternion((0.0, 0.0, half, half)) == 0x8000_01FF


def test_sign_is_folded_into_the_largest_component() -> None:
    # q and -q are the same rotation; the largest component is always sent positive.
    q = (0.1, -0.2, 0.3, -0.9)
    assert compress_quaternion(q) == compress_quaternion(tuple(-c for c in q))  # type: ignore[arg-type]


def test_invalid_inputs() -> None:
    with pytest.raises(EncodeError, match="non-zero"):
        compress_quaternion((0.0, 0.0, 0.0, 0.0))
    with pytest.raises(EncodeError, match="finite"):
        compress_quaternion((math.inf, 0.0, 0.0, 1.0))
    with pytest.raises(DecodeError, match="u32"):
        decompress_quaternion(1 << 32)


@given(quaternions)
def test_compression_is_accurate_to_about_a_milliradian(
    q: tuple[float, float, float, float],
) -> None:
    norm = math.sqrt(sum(c * c for c in q))
    expected = [c / norm for c in q]
    result = decompress_quaternion(compress_quaternion(q))
    # Same rotation up to sign: |<q, r>| close to 1; each component within 2e-3.
    dot = sum(a * b for a, b in zip(expected, result, strict=True))
    sign = 1.0 if dot >= 0 else -1.0
    assert all(abs(sign * a - b) < 2e-3 for a, b in zip(expected, result, strict=True))


@given(u32)
def test_decompression_never_fails_and_stays_normalised(packed: int) -> None:
    q = decompress_quaternion(packed)
    assert all(math.isfinite(c) for c in q)
    assert sum(c * c for c in q) <= 1.5 + 1e-9
