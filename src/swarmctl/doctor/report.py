"""``swarmctl doctor``'s report as text lines or as one JSON-ready object (pure).

Text: one line per check, ``✔``/``⚠``/``✘`` and its section, a ``fix:`` line under a failure
(and under a warning that has one), then the verdict line. JSON: ``{"verdict", "go",
"checks": [{"section", "status", "detail", "fix"}], "elapsed_s"}``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.doctor.results import Status, verdict

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.doctor.results import Check

__all__ = ["report_lines", "report_object", "verdict_line"]

_WIDTH = max(len("vehicles"), len("mocap"), len("radio"), len("usb"))


def verdict_line(checks: Sequence[Check], elapsed_s: float) -> str:
    """``GO: …`` or ``NO-GO: …`` with the counts, and the failed checks' subjects."""
    failed = [c for c in checks if c.status is Status.FAIL]
    warned = sum(c.status is Status.WARN for c in checks)
    passed = sum(c.status is Status.OK for c in checks)
    counts = f"{passed} passed, {warned} warnings, {len(failed)} failed in {elapsed_s:.1f} s"
    if verdict(checks):
        return f"GO: {counts}"
    return f"NO-GO: {counts}; fix the ✘ lines above before anyone arms a vehicle"


def report_lines(checks: Sequence[Check], elapsed_s: float) -> list[str]:
    """The text report, one string per line."""
    lines = []
    for check in checks:
        lines.append(f"{check.status.symbol} {check.section.value:<{_WIDTH}}  {check.detail}")
        if check.fix is not None:
            lines.append(f"  {'':<{_WIDTH}}    fix: {check.fix}")
    lines.append(verdict_line(checks, elapsed_s))
    return lines


def report_object(checks: Sequence[Check], elapsed_s: float) -> dict[str, object]:
    """The ``--json`` object: the verdict and every check."""
    go = verdict(checks)
    return {
        "verdict": "GO" if go else "NO-GO",
        "go": go,
        "elapsed_s": round(elapsed_s, 3),
        "checks": [
            {
                "section": c.section.value,
                "status": c.status.value,
                "detail": c.detail,
                "fix": c.fix,
            }
            for c in checks
        ],
    }
