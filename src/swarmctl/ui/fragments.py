"""Rich segments as prompt_toolkit fragments: the live view handed over without an ANSI detour.

The full-screen app used to render the view to ANSI text and wrap it in prompt_toolkit's
``ANSI``, which parses the escape codes again on every redraw and yields one fragment per
character: 4 800 fragments for a 120×40 screen, each then split into lines and searched for a
cursor, ten times a second, on the event loop that runs the control ticks. Rich already knows
the runs of text that share a style (its segments), so this turns each segment into one
``(style, text)`` fragment, a few hundred per screen. Pure: no terminal, no IO.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rich.color import ColorType

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

    from prompt_toolkit.formatted_text import StyleAndTextTuples
    from rich.color import Color
    from rich.segment import Segment
    from rich.style import Style

__all__ = ["StyleCache", "fragments_of_lines"]

#: prompt_toolkit's names of the 16 standard terminal colours, by their ANSI number.
_ANSI_NAMES = (
    "ansiblack",
    "ansired",
    "ansigreen",
    "ansiyellow",
    "ansiblue",
    "ansimagenta",
    "ansicyan",
    "ansigray",
    "ansibrightblack",
    "ansibrightred",
    "ansibrightgreen",
    "ansibrightyellow",
    "ansibrightblue",
    "ansibrightmagenta",
    "ansibrightcyan",
    "ansiwhite",
)


def _colour(color: Color) -> str:
    if color.type is ColorType.DEFAULT:
        return ""
    if color.type is ColorType.STANDARD and color.number is not None:
        return _ANSI_NAMES[color.number]
    return color.get_truecolor().hex


class StyleCache:
    """Rich styles → prompt_toolkit style strings, each converted once (a view has a dozen)."""

    def __init__(self) -> None:
        self._strings: dict[Style | None, str] = {None: ""}

    def string(self, style: Style | None) -> str:
        """``style`` as prompt_toolkit spells it (``bold fg:ansired``); dim text is grey."""
        found = self._strings.get(style)
        if found is not None:
            return found
        assert style is not None
        words = [
            word for word in ("bold", "italic", "underline", "reverse") if getattr(style, word)
        ]
        colour = "" if style.color is None else _colour(style.color)
        if not colour and style.dim:
            colour = "ansibrightblack"
        if colour:
            words.append(f"fg:{colour}")
        if style.bgcolor is not None and _colour(style.bgcolor):
            words.append(f"bg:{_colour(style.bgcolor)}")
        found = " ".join(words)
        self._strings[style] = found
        return found


def fragments_of_lines(
    lines: Iterable[Sequence[Segment]], styles: StyleCache
) -> StyleAndTextTuples:
    """Rendered lines (``Console.render_lines``) as fragments, one per segment, lines joined
    by newlines; control segments and trailing blank lines are left out."""
    out: StyleAndTextTuples = []
    for line in lines:
        if out:
            out.append(("", "\n"))
        out.extend((styles.string(s.style), s.text) for s in line if s.text and not s.control)
    while out and out[-1] == ("", "\n"):
        out.pop()
    return out
