"""Flight-log records: the golden header, cell formatting, and the row round trip."""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import re
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError
from swarmctl.model import Alert
from swarmctl.recording import (
    EVENT_COLUMNS,
    TICK_COLUMNS,
    Column,
    EventKind,
    EventRecord,
    TickRecord,
    TickRows,
    format_float,
)
from swarmctl.recording.cells import format_cell

DOCS = Path(__file__).resolve().parents[2] / "docs" / "csv-format.md"

#: The published format. Adding, renaming or reordering a field must update this list (and
#: docs/csv-format.md): users' scripts depend on it. Append new columns at the end.
GOLDEN_TICK_HEADER = (
    "t_s,vehicle,state,x_m,y_m,z_m,yaw_deg,sp_x_m,sp_y_m,sp_z_m,sp_yaw_deg,"
    "roll_cmd_deg,pitch_cmd_deg,yawrate_cmd_dps,thrust_cmd,vbat_V,ack_rate,latency_ms,"
    "mocap_age_ms,"
    "x_p_deg,x_i_deg,x_d_deg,y_p_deg,y_i_deg,y_d_deg,z_p_counts,z_i_counts,z_d_counts,"
    "yaw_p_dps,yaw_i_dps,yaw_d_dps,"
    "cf_roll_deg,cf_pitch_deg,cf_yaw_deg,yaw_offset_deg,tick_period_ms,compute_us,"
    "link_acked,link_retries,mocap_seq,mocap_skipped,"
    "est_x_m,est_y_m,est_z_m,ctrl_x_m,ctrl_y_m,ctrl_z_m"
)
GOLDEN_EVENT_HEADER = "t_s,vehicle,kind,text"


def test_golden_tick_header() -> None:
    assert ",".join(TICK_COLUMNS) == GOLDEN_TICK_HEADER
    assert tuple(f.name for f in dataclasses.fields(TickRecord)) == TICK_COLUMNS


def test_golden_event_header() -> None:
    assert ",".join(EVENT_COLUMNS) == GOLDEN_EVENT_HEADER


def test_the_stable_prefix_is_spelled_as_published() -> None:
    prefix = (
        "t_s", "vehicle", "state", "x_m", "y_m", "z_m", "yaw_deg", "sp_x_m", "sp_y_m", "sp_z_m",
        "sp_yaw_deg", "roll_cmd_deg", "pitch_cmd_deg", "yawrate_cmd_dps", "thrust_cmd",
        "vbat_V", "ack_rate", "latency_ms", "mocap_age_ms",
    )  # fmt: skip
    assert TICK_COLUMNS[: len(prefix)] == prefix


@pytest.mark.parametrize("cls", [TickRecord, EventRecord])
def test_every_field_describes_its_column(cls: type) -> None:
    for f in dataclasses.fields(cls):
        column = f.metadata["column"]
        assert isinstance(column, Column)
        assert column.meaning, f.name
        if column.kind == "float":
            assert column.unit, f"{f.name} is a float without a unit"
            assert 1 <= column.decimals <= 6, f.name


def test_pid_terms_name_their_units() -> None:
    pid = [name for name in TICK_COLUMNS if re.fullmatch(r"(x|y|z|yaw)_[pid]_\w+", name)]
    assert len(pid) == 12
    units = {name.split("_", 2)[2] for name in pid}
    assert units == {"deg", "counts", "dps"}


def test_docs_list_every_column_with_a_unit_row() -> None:
    text = DOCS.read_text(encoding="utf-8")
    for name in (*TICK_COLUMNS, *EVENT_COLUMNS):
        assert f"| `{name}` |" in text, f"docs/csv-format.md does not document {name}"


@pytest.mark.parametrize(
    ("value", "decimals", "text"),
    [
        (0.5, 6, "0.500000"),
        (2.0, 6, "2.000000"),
        (-1.25, 3, "-1.250"),
        (0.1234567, 6, "0.123457"),
        (1234.5678919, 6, "1234.567892"),
        (-0.0000001, 6, "0.000000"),
        (-0.0, 3, "0.000"),
        (-0.0004, 3, "0.000"),
        (-0.0005001, 3, "-0.001"),
        (38000.04, 1, "38000.0"),
        (math.nan, 3, "nan"),
        (math.inf, 3, "inf"),
        (-math.inf, 3, "-inf"),
    ],
)
def test_format_float(value: float, decimals: int, text: str) -> None:
    assert format_float(value, decimals) == text


def test_missing_values_are_empty_cells_not_none() -> None:
    row = dict(
        zip(
            TICK_COLUMNS, TickRecord(t_s=1.0, vehicle="cf1", state="GROUNDED").to_row(), strict=True
        )
    )
    assert row["x_m"] == ""
    assert row["vbat_V"] == ""
    assert row["link_acked"] == ""
    assert row["thrust_cmd"] == "0"
    assert "None" not in row.values()


def test_cells_use_the_documented_resolution() -> None:
    record = TickRecord(
        t_s=12.0000004,
        vehicle="cf1",
        state="HOVER",
        x_m=-0.4751234,
        yaw_deg=12.34567,
        vbat_V=3.91234,
        ack_rate=0.98765,
        z_p_counts=1234.56,
        compute_us=812.345,
        link_acked=False,
        link_retries=2,
        thrust_cmd=38123,
    )
    row = dict(zip(TICK_COLUMNS, record.to_row(), strict=True))
    assert row["t_s"] == "12.000000"
    assert row["x_m"] == "-0.475123"
    assert row["yaw_deg"] == "12.346"
    assert row["vbat_V"] == "3.912"
    assert row["ack_rate"] == "0.9877"
    assert row["z_p_counts"] == "1234.6"
    assert row["compute_us"] == "812.3"
    assert row["roll_cmd_deg"] == "0.000"
    assert row["link_acked"] == "0"
    assert row["link_retries"] == "2"
    assert row["thrust_cmd"] == "38123"


finite = st.floats(min_value=-1e5, max_value=1e5, allow_nan=False)


def _tick_records() -> st.SearchStrategy[TickRecord]:
    values: dict[str, st.SearchStrategy[Any]] = {}
    for f in dataclasses.fields(TickRecord):
        column: Column = f.metadata["column"]
        base: st.SearchStrategy[Any]
        if column.kind == "float":
            base = finite
        elif column.kind == "int":
            base = st.integers(min_value=0, max_value=65535)
        elif column.kind == "bool":
            base = st.booleans()
        else:
            base = st.text(min_size=1, max_size=12)
        values[f.name] = st.one_of(st.none(), base) if column.optional else base
    return st.fixed_dictionaries(values).map(lambda kwargs: TickRecord(**kwargs))


@given(_tick_records())
def test_tick_round_trip_within_resolution(record: TickRecord) -> None:
    parsed = TickRecord.from_row(dict(zip(TICK_COLUMNS, record.to_row(), strict=True)))
    for f in dataclasses.fields(TickRecord):
        column: Column = f.metadata["column"]
        before, after = getattr(record, f.name), getattr(parsed, f.name)
        if column.kind == "float" and before is not None:
            assert after == pytest.approx(before, abs=0.5 * 10**-column.decimals + 1e-9)
        else:
            assert after == before, f.name


@given(
    t_s=finite,
    vehicle=st.one_of(st.none(), st.text(min_size=1)),
    kind=st.sampled_from(EventKind),
    text=st.text(),
)
def test_event_round_trip(t_s: float, vehicle: str | None, kind: EventKind, text: str) -> None:
    record = EventRecord(t_s, vehicle, kind, text)
    parsed = EventRecord.from_row(dict(zip(EVENT_COLUMNS, record.to_row(), strict=True)))
    assert parsed.t_s == pytest.approx(t_s, abs=1e-6)
    assert (parsed.vehicle, parsed.kind, parsed.text) == (vehicle, kind, text)


def test_event_from_alert() -> None:
    event = EventRecord.from_alert(
        Alert(t_s=3.25, level="warning", text="battery low", vehicle="cf2")
    )
    assert event == EventRecord(3.25, "cf2", EventKind.ALERT, "warning: battery low")
    assert event.to_row() == ("3.250000", "cf2", "alert", "warning: battery low")


def test_station_wide_event_has_an_empty_vehicle_cell() -> None:
    assert EventRecord(0.0, None, EventKind.NOTE, "flight start").to_row()[1] == ""


def _good_row() -> dict[str, str]:
    return dict(
        zip(TICK_COLUMNS, TickRecord(t_s=1.0, vehicle="cf1", state="HOVER").to_row(), strict=True)
    )


def test_from_row_missing_column_says_which() -> None:
    row = _good_row()
    del row["z_m"]
    with pytest.raises(DecodeError, match="expected column 'z_m'"):
        TickRecord.from_row(row)


@pytest.mark.parametrize(
    ("column", "cell", "message"),
    [
        ("x_m", "abc", "column x_m: expected a float, got 'abc'"),
        ("thrust_cmd", "1.5", "column thrust_cmd: expected a int, got '1.5'"),
        ("link_acked", "yes", "column link_acked: expected a bool, got 'yes'"),
        ("t_s", "", "column t_s: expected a value, got an empty cell"),
    ],
)
def test_from_row_bad_cell_says_expected_and_actual(column: str, cell: str, message: str) -> None:
    row = _good_row()
    row[column] = cell
    with pytest.raises(DecodeError, match=re.escape(message)):
        TickRecord.from_row(row)


def test_event_from_row_rejects_unknown_kind() -> None:
    with pytest.raises(DecodeError, match="column kind: expected a kind, got 'weird'"):
        EventRecord.from_row({"t_s": "1", "vehicle": "", "kind": "weird", "text": "x"})


_any_cell = st.one_of(
    st.none(),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([-0.0, 0.0, -1e-7, -0.0004, -0.00049, 0.5, 2.0]),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.booleans(),
)


@given(st.data())
def test_compiled_rows_match_the_cell_rule_for_any_mix_of_cell_types(data: st.DataObject) -> None:
    kwargs: dict[str, Any] = {}
    for f in dataclasses.fields(TickRecord):
        column: Column = f.metadata["column"]
        if column.kind == "text":
            kwargs[f.name] = data.draw(st.text(alphabet='ab,-0."\n', min_size=1, max_size=6))
        else:
            kwargs[f.name] = data.draw(_any_cell)
    record = TickRecord(**kwargs)
    expected = tuple(
        format_cell(getattr(record, f.name), f.metadata["column"])
        for f in dataclasses.fields(TickRecord)
    )
    assert record.to_row() == expected
    assert record.to_row() == expected  # the second row of a pattern uses the cached plan


def test_minus_zero_cells_lose_their_sign_but_small_negatives_keep_it() -> None:
    row = dict(
        zip(
            TICK_COLUMNS,
            TickRecord(
                t_s=-0.0, vehicle="cf1", state="HOVER", x_m=-1e-7, y_m=-2e-6, yaw_deg=-0.0004
            ).to_row(),
            strict=True,
        )
    )
    assert (row["t_s"], row["x_m"], row["y_m"], row["yaw_deg"]) == (
        "0.000000",
        "0.000000",
        "-0.000002",
        "0.000",
    )


def test_tick_rows_write_exactly_what_their_records_write() -> None:
    hover = TickRecord(t_s=1.0, vehicle="cf1", state="HOVER", x_m=-0.25, thrust_cmd=38000)
    records = (  # one pattern of cell types, another, then the first again
        hover,
        dataclasses.replace(hover, vehicle="cf2", x_m=-0.0000001),
        TickRecord(t_s=1.0, vehicle="cf,3", state="GROUNDED", vbat_V=3.9, link_acked=True),
        dataclasses.replace(hover, vehicle="cf4", yaw_deg=-0.0),
        dataclasses.replace(hover, vehicle="cf5"),
    )
    rows = TickRows(tuple(dataclasses.astuple(r) for r in records))
    assert rows.records() == records
    assert rows.to_rows() == [r.to_row() for r in records]
    x_cells = [row[3] for row in rows.to_rows()]
    assert x_cells == ["-0.250000", "0.000000", "", "-0.250000", "-0.250000"]


def test_tick_rows_reject_a_row_of_the_wrong_width() -> None:
    with pytest.raises(ValueError, match=f"a tick row has {len(TICK_COLUMNS)} values, got 3"):
        TickRows(((1.0, "cf1", "HOVER"),))


def _cell_values(column: Column) -> st.SearchStrategy[Any]:
    """Values of every type a tick column may hold, including the awkward ones."""
    if column.kind == "text":
        return st.sampled_from(["cf1", "HOVER", "cf,2", 'say "hi"', "a\r\nb", "cf-0.000", "-0", ""])
    if column.kind == "bool":
        return st.none() | st.booleans()
    if column.kind == "int":
        return st.none() | st.integers(-(10**6), 10**6) | st.booleans()
    tiny = st.floats(-(10.0**-column.decimals), 10.0**-column.decimals)
    return st.none() | st.floats() | tiny | st.integers(-1000, 1000) | st.sampled_from([-0.0])


_TICK_ROW = st.tuples(*(_cell_values(f.metadata["column"]) for f in dataclasses.fields(TickRecord)))


@given(st.lists(_TICK_ROW, min_size=1, max_size=4))
def test_tick_rows_text_is_what_csv_writer_writes_of_their_cells(
    rows: list[tuple[Any, ...]],
) -> None:
    """The recorder buffers ``to_text``; the cells are the reference (csv quoting included)."""
    tick_rows = TickRows(tuple(rows))
    buffer = io.StringIO()
    csv.writer(buffer).writerows(tick_rows.to_rows())
    assert tick_rows.to_text() == buffer.getvalue()
    assert "".join(TickRecord(*row).to_text() for row in rows) == buffer.getvalue()
