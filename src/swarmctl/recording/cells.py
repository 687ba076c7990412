"""How one value becomes one CSV cell, and the compiled row formatters that do it in bulk.

A column's :class:`Column` says how its cells are written (docs/csv-format.md "Cells");
:func:`format_cell` is that rule for one cell, and :func:`cells_formatter` builds the
function that writes a whole row of values with one ``%`` format per pattern of cell types —
the same text, about three times faster than a ``format()`` call per cell
(``tools/bench/bench_station.py``), which matters because the station writes ~40 cells per
vehicle 100 times a second.
"""

from __future__ import annotations

import csv
import enum
import io
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from operator import itemgetter
from typing import Any, Literal, TypeVar

__all__ = [
    "Column",
    "ColumnKind",
    "RowsCells",
    "RowsText",
    "cells_formatter",
    "csv_text",
    "format_cell",
    "format_float",
    "lines_formatter",
]

ColumnKind = Literal["float", "int", "bool", "text", "kind"]


@dataclass(frozen=True, slots=True)
class Column:
    """How one record field is written: its unit, its resolution and what it means."""

    kind: ColumnKind
    unit: str
    meaning: str
    decimals: int = 0
    """Digits after the decimal point for floats (6 for metres → 1 µm resolution)."""
    optional: bool = True
    """Whether the cell may be empty (the value was not known at that tick)."""


def format_float(value: float, decimals: int) -> str:
    """Write ``value`` with exactly ``decimals`` digits after the point (``0.500000``).

    A value that rounds to zero loses its sign (``-0.000`` becomes ``0.000``) so that a sign
    flip in the noise does not look like data; nan/inf are written ``nan``/``inf``/``-inf``.
    This is the rule for one cell; rows are written by the compiled formatters below, which
    produce the same text for every cell.
    """
    text = f"{value:.{decimals}f}"
    if text[0] == "-" and not text.strip("-0."):
        return text[1:]
    return text


def format_cell(value: object, column: Column) -> str:
    """One value as its cell: empty for None, ``1``/``0`` for booleans, floats by ``column``."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "1" if value else "0"
    if column.kind == "float" and isinstance(value, int | float):
        return format_float(float(value), column.decimals)
    if isinstance(value, enum.Enum):
        return str(value.value)
    return str(value)


#: Most differently-typed rows a record class keeps a compiled plan for (a flight has a few:
#: grounded, airborne, before/after the first telemetry); past it the cache starts afresh.
_MAX_PLANS = 256

_Plan = TypeVar("_Plan")

#: Rows of cell values, each in column order → their CSV cells.
RowsCells = Callable[[Sequence[tuple[Any, ...]]], list[tuple[str, ...]]]
#: Rows of cell values, each in column order → their CSV lines, as one string.
RowsText = Callable[[Sequence[tuple[Any, ...]]], str]

#: The line ending ``csv.writer`` ends every row with (the ``excel`` dialect).
_LINE_END = "\r\n"
#: Characters that make ``csv.writer`` (``QUOTE_MINIMAL``) quote a cell.
_QUOTED = (",", '"', "\r", "\n")
#: Text cells a lines formatter remembers as plain or not (a flight has a handful: vehicle
#: names and state names); the memory starts afresh past this many.
_MAX_PLAIN_CACHE = 4096


def csv_text(rows: Sequence[Sequence[str]]) -> str:
    """Rows of cells as ``csv.writer`` writes them (quoted where needed, CRLF line ends)."""
    buffer = io.StringIO()
    csv.writer(buffer).writerows(rows)
    return buffer.getvalue()


def _plain_test() -> Callable[[str], bool]:
    """A memoised test: True when a text cell goes into a line as it is — ``csv.writer``
    would not quote it, and the minus-zero fix (``_MINUS_ZERO``) cannot touch it."""
    known: dict[str, bool] = {}

    def plain(text: str) -> bool:
        verdict = known.get(text)
        if verdict is None:
            if len(known) >= _MAX_PLAIN_CACHE:
                known.clear()
            verdict = known[text] = "-0" not in text and not any(c in text for c in _QUOTED)
        return verdict

    return plain


def _numeric_spec(value_type: type, column: Column) -> str | None:
    """The ``%`` conversion that writes a value of this exact type as ``_format_cell`` would.

    None for types the plan leaves to ``_format_cell`` (text, enums, floats outside float
    columns, subclasses such as numpy scalars).
    """
    if value_type is bool:
        return "%d"
    if value_type is int:
        return f"%.{column.decimals}f" if column.kind == "float" else "%d"
    if value_type is float and column.kind == "float":
        return f"%.{column.decimals}f"
    return None


def _pick(indices: Sequence[int]) -> Callable[[tuple[Any, ...]], tuple[Any, ...]]:
    """``itemgetter`` that always returns a tuple (it returns a bare item for one index)."""
    if len(indices) == 1:
        (only,) = indices
        return lambda values: (values[only],)
    if not indices:
        return lambda values: ()
    return itemgetter(*indices)


#: The sign of a numeric cell that rounded to zero (``-0.000`` before a comma or a line end).
#: A numeric cell holds a ``-`` only as its first character and plain text never holds
#: ``-0``, so in a line of plain text this matches exactly those cells — in one scan of the
#: text, rather than one per number of decimals.
_MINUS_ZERO = re.compile(r"-(?=0(?:\.0*)?[,\r])")


def _compile_plan(specs: tuple[tuple[str, Column], ...], types: tuple[type, ...]) -> RowsCells:
    """The cells function for rows whose values have exactly these ``types``.

    Every numeric cell goes through one precompiled ``"%.6f,%.3f,…," % values`` — for all the
    rows given at once (one C call for a whole tick of ~40 cells per vehicle, instead of one
    ``format()`` per cell); None cells are empty in that string already, and the few text
    cells are put in after splitting it (they may hold commas, so they are never part of the
    string that is split), so ``_MINUS_ZERO`` finds exactly the cells that rounded to minus
    zero.
    """
    pattern: list[str] = []
    numeric: list[int] = []
    texts: list[int] = []
    others: list[tuple[int, Column]] = []
    for index, ((_, column), value_type) in enumerate(zip(specs, types, strict=True)):
        spec = None if value_type is type(None) else _numeric_spec(value_type, column)
        pattern.append("" if spec is None else spec)
        if spec is not None:
            numeric.append(index)
        elif value_type is str:
            texts.append(index)  # a str is its own cell
        elif value_type is not type(None):
            others.append((index, column))
    template = ",".join(pattern) + ","
    width = len(pattern)
    pick = _pick(numeric)

    def plan(rows: Sequence[tuple[Any, ...]]) -> list[tuple[str, ...]]:
        text = _fill(template, pick, rows)
        if "-0" in text:
            text = _MINUS_ZERO.sub("", text)
        cells = text.split(",")  # width cells per row, then the "" after the last comma
        written: list[tuple[str, ...]] = []
        start = 0
        for values in rows:
            row = cells[start : start + width]
            start += width
            for index in texts:
                row[index] = values[index]
            for index, column in others:
                row[index] = format_cell(values[index], column)
            written.append(tuple(row))
        return written

    return plan


def _fill(
    template: str,
    pick: Callable[[tuple[Any, ...]], tuple[Any, ...]],
    rows: Sequence[tuple[Any, ...]],
) -> str:
    """``template`` once per row, filled with every row's picked values in one ``%`` call."""
    if len(rows) == 1:
        return template % pick(rows[0])
    numbers: list[Any] = []
    for values in rows:
        numbers += pick(values)
    return (template * len(rows)) % tuple(numbers)


def _compile_lines_plan(
    specs: tuple[tuple[str, Column], ...],
    types: tuple[type, ...],
    cells: RowsCells,
    plain: Callable[[str], bool],
) -> RowsText:
    """The lines function for rows whose values have exactly these ``types``.

    The same ``%`` format as ``_compile_plan``, with the text cells put in by ``%s`` and the
    CSV line ends written by the format itself: no splitting into cells and joining again
    (the sink's ``csv.writer`` used to cost half as much as formatting the row). Rows whose text
    cells are not plain (they need quoting, or hold a ``-0``), and rows with other cell types
    (enums, numpy scalars), are written cell by cell through ``csv.writer`` instead.
    """
    pattern: list[str] = []
    picked: list[int] = []
    texts: list[int] = []
    for index, ((_, column), value_type) in enumerate(zip(specs, types, strict=True)):
        if value_type is type(None):
            pattern.append("")
            continue
        spec = _numeric_spec(value_type, column)
        if spec is None and value_type is not str:
            return lambda rows: csv_text(cells(rows))
        if spec is None:
            spec = "%s"
            texts.append(index)
        pattern.append(spec)
        picked.append(index)
    template = ",".join(pattern) + _LINE_END
    pick = _pick(picked)

    def plan(rows: Sequence[tuple[Any, ...]]) -> str:
        for values in rows:
            for index in texts:
                if not plain(values[index]):
                    return csv_text(cells(rows))
        text = _fill(template, pick, rows)
        if "-0" in text:
            text = _MINUS_ZERO.sub("", text)
        return text

    return plan


def lines_formatter(specs: tuple[tuple[str, Column], ...]) -> RowsText:
    """Build the function that writes rows of cell values as their CSV lines, in one string.

    The text is exactly what ``csv.writer`` writes for the cells of ``cells_formatter``; it
    is what the flight recorder buffers, so that neither formatting nor flushing handles one
    cell at a time.
    """
    cells = cells_formatter(specs)
    plain = _plain_test()
    plans: dict[tuple[type, ...], RowsText] = {}

    def compile_plan(types: tuple[type, ...]) -> RowsText:
        return _compile_lines_plan(specs, types, cells, plain)

    def rows_text(rows: Sequence[tuple[Any, ...]]) -> str:
        chunks = [plan(group) for plan, group in _runs(rows, plans, compile_plan)]
        return chunks[0] if len(chunks) == 1 else "".join(chunks)

    return rows_text


def _runs(
    rows: Sequence[tuple[Any, ...]],
    plans: dict[tuple[type, ...], _Plan],
    compile_plan: Callable[[tuple[type, ...]], _Plan],
) -> list[tuple[_Plan, list[tuple[Any, ...]]]]:
    """Split ``rows`` into runs of consecutive rows with one pattern of types, with its plan.

    Plans are compiled on first sight and kept in ``plans`` (at most ``_MAX_PLANS``: a log whose
    patterns never repeat must not grow without bound).
    """
    runs: list[tuple[_Plan, list[tuple[Any, ...]]]] = []
    for values in rows:
        types = tuple(map(type, values))
        plan = plans.get(types)
        if plan is None:
            if len(plans) >= _MAX_PLANS:
                plans.clear()
            plan = plans[types] = compile_plan(types)
        if runs and runs[-1][0] is plan:
            runs[-1][1].append(values)
        else:
            runs.append((plan, [values]))
    return runs


def cells_formatter(specs: tuple[tuple[str, Column], ...]) -> RowsCells:
    """Build the function that writes rows of cell values (in column order) as CSV cells.

    Formatting cells was the station's largest per-tick cost (~40 cells per vehicle per tick,
    measured with ``tools/bench/bench_station.py``). The pattern of types (which cells are None,
    floats, ints, text) repeats from tick to tick and from vehicle to vehicle, so each
    pattern's plan is compiled once, and consecutive rows of one pattern are written together.
    """
    plans: dict[tuple[type, ...], RowsCells] = {}

    def compile_plan(types: tuple[type, ...]) -> RowsCells:
        return _compile_plan(specs, types)

    def rows_cells(rows: Sequence[tuple[Any, ...]]) -> list[tuple[str, ...]]:
        written: list[tuple[str, ...]] = []
        for plan, group in _runs(rows, plans, compile_plan):
            written += plan(group)
        return written

    return rows_cells
