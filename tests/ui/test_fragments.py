"""Rich segments → prompt_toolkit fragments: same text, same colours, one fragment per run."""

from __future__ import annotations

import io
import re

from rich.console import Console
from rich.style import Style

from swarmctl.ui.fragments import StyleCache, fragments_of_lines
from swarmctl.ui.live_screen import LiveView
from swarmctl.ui.views import swarm_view
from tests.ui.snapshots import BUSY
from tests.ui.test_live_screen import layout, swarm
from tests.ui.test_views import render


def test_styles_become_prompt_toolkit_style_strings() -> None:
    styles = StyleCache()
    assert styles.string(None) == ""
    assert styles.string(Style.parse("bold red")) == "bold fg:ansired"
    assert styles.string(Style.parse("yellow")) == "fg:ansiyellow"
    assert styles.string(Style.parse("bold reverse")) == "bold reverse"
    assert styles.string(Style.parse("dim")) == "fg:ansibrightblack"
    assert styles.string(Style.parse("bright_red on blue")) == "fg:ansibrightred bg:ansiblue"
    assert styles.string(Style.parse("#ff8000")) == "fg:#ff8000"


def test_the_fragments_carry_the_same_text_as_the_view() -> None:
    console = Console(file=io.StringIO(), width=100, color_system="standard")
    lines = console.render_lines(swarm_view(BUSY), console.options, pad=False)
    fragments = fragments_of_lines(lines, StyleCache())
    text = "".join(text for _, text in fragments)
    assert "\n".join(line.rstrip() for line in text.split("\n")) + "\n" == render(swarm_view(BUSY))
    styles = {style for style, text in fragments if "STALE 250ms" in text}
    assert styles == {"bold fg:ansired"}


def test_a_49_vehicle_screen_is_a_few_hundred_fragments_not_one_per_character() -> None:
    snapshot = swarm(49)
    view = LiveView(lambda: snapshot, layout=layout(49))
    fragments = view.fragments(120, 40)
    characters = sum(len(text) for _, text in fragments)
    assert characters > 3000
    assert len(fragments) < characters / 5
    plain = re.sub(r"\x1b\[[0-9;]*m", "", view.text(120, 40))
    assert "".join(text for _, text in fragments) == plain
