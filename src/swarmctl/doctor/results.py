"""One line of ``swarmctl doctor``'s report (``Check``) and the verdict over all of them.

A check has a section, a status (``OK`` ✔, ``WARN`` ⚠, ``FAIL`` ✘), one line saying what was
found, and for a failure one sentence saying how to fix it. GO means nothing failed: warnings
are worth reading but do not block a flight. Pure values.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Iterable

__all__ = ["Check", "Section", "Status", "verdict"]


class Status(enum.Enum):
    """How one check came out; the value is what ``--json`` writes."""

    OK = "ok"
    WARN = "warn"
    FAIL = "fail"

    @property
    def symbol(self) -> str:
        """✔, ⚠ or ✘."""
        return {"ok": "✔", "warn": "⚠", "fail": "✘"}[self.value]


class Section(enum.Enum):
    """The four groups of checks, in the order they are printed."""

    USB = "usb"
    MOCAP = "mocap"
    VEHICLES = "vehicles"
    RADIO = "radio"


@dataclass(frozen=True, slots=True)
class Check:
    """One line of the doctor's report."""

    section: Section
    status: Status
    detail: str
    """What was found, one line."""
    fix: str | None = None
    """For a failure (and some warnings): what to do about it, one sentence."""

    @classmethod
    def ok(cls, section: Section, detail: str) -> Check:
        """A passed check."""
        return cls(section, Status.OK, detail)

    @classmethod
    def warn(cls, section: Section, detail: str, fix: str | None = None) -> Check:
        """A warning: worth knowing, does not block the flight."""
        return cls(section, Status.WARN, detail, fix)

    @classmethod
    def fail(cls, section: Section, detail: str, fix: str) -> Check:
        """A failure, with its fix: the verdict becomes NO-GO."""
        return cls(section, Status.FAIL, detail, fix)


def verdict(checks: Iterable[Check]) -> bool:
    """GO (True) when no check failed."""
    return all(check.status is not Status.FAIL for check in checks)
