"""Hypothesis strategies shared by the protocol tests: wire-exact numbers and mutated bytes."""

from __future__ import annotations

from hypothesis import strategies as st

#: A float that survives an f32 round trip unchanged (NaN-free, width 32).
f32 = st.floats(width=32, allow_nan=False)
#: A float that survives an IEEE half round trip unchanged.
f16 = st.floats(width=16, allow_nan=False)
#: A float that survives an f64 round trip (all of them but NaN).
f64 = st.floats(allow_nan=False)

u8 = st.integers(0, 0xFF)
u16 = st.integers(0, 0xFFFF)
u24 = st.integers(0, 0xFF_FFFF)
u32 = st.integers(0, 0xFFFF_FFFF)
i16 = st.integers(-0x8000, 0x7FFF)
i32 = st.integers(-0x8000_0000, 0x7FFF_FFFF)

#: Latin-1 names without NUL, short enough for a TOC item (group + name ≤ 24 bytes).
name_text = st.text(
    alphabet=st.characters(min_codepoint=1, max_codepoint=255), min_size=0, max_size=12
)


@st.composite
def mutated(draw: st.DrawFn, seed: bytes) -> bytes:
    """``seed`` with a few random edits: flip a byte, truncate, extend or replace a byte."""
    data = bytearray(seed)
    for _ in range(draw(st.integers(1, 3))):
        action = draw(st.sampled_from(["flip", "truncate", "extend", "set"]))
        if action == "flip" and data:
            index = draw(st.integers(0, len(data) - 1))
            data[index] ^= 1 << draw(st.integers(0, 7))
        elif action == "truncate" and data:
            del data[draw(st.integers(0, len(data) - 1)) :]
        elif action == "extend":
            data += draw(st.binary(min_size=1, max_size=4))
        elif data:
            data[draw(st.integers(0, len(data) - 1))] = draw(u8)
    return bytes(data)


def fuzz_input(seed: bytes) -> st.SearchStrategy[bytes]:
    """Random bytes, or a mutation of a valid encoding (which reaches deeper code paths)."""
    return st.one_of(st.binary(max_size=40), mutated(seed))
