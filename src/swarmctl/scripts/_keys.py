"""Messages for a script key or name that is not one: named, with the closest match.

``steps: [{at: 1, takeof: all}]`` says ``unknown key `takeof` — did you mean `takeoff`?``
instead of listing every action it did not find.
"""

from __future__ import annotations

import difflib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = ["one_of", "unknown"]


def unknown(key: object, allowed: tuple[str, ...], what: str = "key") -> str:
    """``unknown key `takeof` — did you mean `takeoff`?`` (or the list when nothing is close)."""
    close = difflib.get_close_matches(str(key), allowed, n=1, cutoff=0.6)
    listing = f"expected one of {', '.join(allowed)}"
    if not close:
        return f"unknown {what} `{key}`; {listing}"
    hint = f"unknown {what} `{key}` — did you mean `{close[0]}`?"
    return hint if what == "key" else f"{hint} ({listing})"


def one_of(raw: Mapping[str, Any], kinds: tuple[str, ...], options: tuple[str, ...]) -> str:
    """The one key of ``raw`` that is in ``kinds`` (an action, an expectation kind).

    Raises:
        ValueError: the message: an unknown key (named, with a close match), none or two.
    """
    found = [key for key in raw if key in kinds]
    strangers = [key for key in raw if key not in kinds and key not in options]
    if strangers and len(found) != 1:
        raise ValueError(unknown(strangers[0], (*kinds, *options)))
    if not found:
        raise ValueError(
            f"no {'action' if 'at' in options else 'expectation'}; give one of {', '.join(kinds)}"
        )
    if len(found) > 1:
        raise ValueError(f"`{found[0]}` and `{found[1]}` in one entry; give each its own")
    return found[0]
