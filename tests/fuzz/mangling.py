"""Hypothesis strategies that mangle a valid file: its bytes, its lines and fields (CSV), or its JSON values."""

from __future__ import annotations

import copy
import json
import math
from typing import Any

import numpy as np
from hypothesis import strategies as st

from core.live import CATCH_UP_TIME_CONSTANTS
from core.session import CursorInput, ExpressionInput, RunRecord, SamplesInput, Stroke
from tests.fuzz.strategies import HUGE_INT

LONG_FIELD = "1" * 140_000  # over the csv module's field limit of 131072 characters
#: Replacements for one field of a CSV line.
ODD_FIELDS = (
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e400",
    "-1e400",
    "1e-320",
    "5e-324",
    "1e300",
    "1.7976931348623157e308",
    "-1.7976931348623157e308",
    str(HUGE_INT),
    "9" * 5000,
    "",
    " ",
    '"1"',
    '"1,2"',
    '"',
    "1,2",
    "abc",
    "0x10",
    "1_000",
    "\u0661",
    "1\x00",
    "\x00",
    "\ufeff1",
    "1e",
    "--1",
    "+1",
    "1.5e3",
    "0",
    "-0",
    LONG_FIELD,
    "x" * 140_000,
)
ODD_BYTES = (b"\xef\xbb\xbf", b"\x00", b"\xff", b"\xc3", b"\r", b"\n", b"\r\n", b",", b'"', b"\t", b"\xe2\x80\xa8")


#: What a mangled CSV may do to a whole column: scale it (a time axis down to subnormal steps, values up to the
#: edge of the float range), or put the two ends of the float range on neighbouring lines.
COLUMN_CHANGES = ("1e-320", "1e-300", "1e300", "1e308", "-1", "0", "extremes")


def _column_changed(lines: list[bytes], column: int, change: str) -> list[bytes]:
    changed = []
    for index, line in enumerate(lines):
        cells = line.split(b",")
        if column < len(cells):
            try:
                value = float(cells[column])
            except ValueError:
                changed.append(line)
                continue
            if change == "extremes":
                value = (1.7976931348623157e308, -1.7976931348623157e308)[index % 2]
            else:
                value *= float(change)
            cells[column] = repr(value).encode()
        changed.append(b",".join(cells))
    return changed


@st.composite
def mangled_csv(draw: st.DrawFn, original: bytes) -> bytes:
    """``original`` (a CSV file) with one to three of: fields replaced, lines dropped, duplicated, swapped or cut,
    bytes inserted or deleted, a byte-order mark, other line endings, the file truncated."""
    lines = original.split(b"\n")
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(
            st.sampled_from(
                [
                    "field",
                    "field",
                    "field",
                    "drop",
                    "duplicate",
                    "swap",
                    "cut",
                    "bytes",
                    "delete",
                    "bom",
                    "endings",
                    "truncate",
                    "header",
                    "column",
                ]
            )
        )
        index = draw(st.integers(0, max(0, len(lines) - 1)))
        if kind == "field" and lines:
            cells = lines[index].split(b",")
            cell = draw(st.integers(0, len(cells) - 1))
            cells[cell] = draw(st.one_of(st.sampled_from(ODD_FIELDS), st.text(max_size=4))).encode(
                "utf-8", "surrogatepass"
            )
            lines[index] = b",".join(cells)
        elif kind == "drop" and lines:
            del lines[index]
        elif kind == "duplicate" and lines:
            lines.insert(index, lines[index])
        elif kind == "swap" and len(lines) > 1:
            other = draw(st.integers(0, len(lines) - 1))
            lines[index], lines[other] = lines[other], lines[index]
        elif kind == "cut" and lines:
            lines[index] = lines[index][: draw(st.integers(0, len(lines[index])))]
        elif kind in ("bytes", "delete") and lines:
            line = lines[index]
            at = draw(st.integers(0, len(line)))
            if kind == "bytes":
                lines[index] = (
                    line[:at]
                    + draw(st.one_of(st.sampled_from(ODD_BYTES), st.binary(min_size=1, max_size=3)))
                    + line[at:]
                )
            else:
                lines[index] = line[:at] + line[at + draw(st.integers(1, 5)) :]
        elif kind == "bom":
            lines[0] = b"\xef\xbb\xbf" + lines[0] if lines else b"\xef\xbb\xbf"
        elif kind == "endings":
            ending = draw(st.sampled_from([b"\r\n", b"\r", b"\n\n", b"\x85"]))
            lines = ending.join(lines).split(b"\n")
        elif kind == "truncate":
            text = b"\n".join(lines)
            lines = text[: draw(st.integers(0, len(text)))].split(b"\n")
        elif kind == "column" and len(lines) > 2:
            lines[1:] = _column_changed(lines[1:], draw(st.integers(0, 7)), draw(st.sampled_from(COLUMN_CHANGES)))
        elif kind == "header" and lines:
            lines[0] = draw(
                st.sampled_from([b"T,X,Y", b" t , x , y ", b"t,x,y,z", b"t;x;y", b"", b"t,x", b"run,t,x,y"])
            )
    return b"\n".join(lines)


# --------------------------------------------------------------------------- JSON
#: Values a mangled JSON field may take: wrong types, huge and tiny numbers, NaN and infinities, deep lists.
ODD_JSON_VALUES: tuple[Any, ...] = (
    None,
    True,
    False,
    0,
    -1,
    1,
    2,
    HUGE_INT,
    -HUGE_INT,
    10**30,
    1e300,
    -1e300,
    1e-320,
    5e-324,
    math.nan,
    math.inf,
    -math.inf,
    0.5,
    "",
    "1",
    "nan",
    "rk4",
    "euler",
    "follow",
    "ONLINE",
    "OFFLINE_MANUAL",
    "expression",
    "samples",
    "stroke",
    "cursor",
    "0.6*cos(t)",
    "t**-1",
    "a\x00b",
    "\ud800",
    "x" * 140_000,
    [],
    [1.0],
    [[1.0, 2.0]],
    [None],
    ["1"],
    [[[[[]]]]],
    {},
    {"kind": "samples"},
    [1e308, -1e308],
    [0.0, 1e-320],
)


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every place in a JSON document (dict keys and list indexes), lists of numbers sampled at a few indexes."""
    found = [prefix]
    if isinstance(node, dict):
        for key, value in node.items():
            found.extend(_paths(value, (*prefix, key)))
    elif isinstance(node, list):
        if node and all(isinstance(item, (int, float)) for item in node):
            indexes = sorted({0, 1, len(node) // 2, len(node) - 1} & set(range(len(node))))
            found.extend((*prefix, index) for index in indexes)
        else:
            for index, value in enumerate(node):
                found.extend(_paths(value, (*prefix, index)))
    return found


#: Values :func:`mangled_document` may give a key everywhere at once.
EVERYWHERE_VALUES = (5e-324, 1e-320, 1e-300, 1e-9, 1e300, 1.7976931348623157e308, 0.0, -1.0, HUGE_INT, math.inf, "1")


def _set_everywhere(node: Any, name: str, value: Any) -> None:
    if isinstance(node, dict):
        for key in node:
            if key == name:
                node[key] = value
            else:
                _set_everywhere(node[key], name, value)
    elif isinstance(node, list):
        for item in node:
            _set_everywhere(item, name, value)


def _parent(document: Any, path: tuple[Any, ...]) -> Any:
    node = document
    for key in path[:-1]:
        node = node[key]
    return node


@st.composite
def mangled_document(draw: st.DrawFn, original: dict[str, Any]) -> Any:
    """A deep copy of ``original`` with one to three of: a key deleted or added, a value replaced by an odd one,
    a list emptied, grown or nested, numbers scaled to overflow or underflow, the whole document replaced."""
    document = copy.deepcopy(original)
    if draw(st.integers(0, 4)) == 0:
        # One value for a key everywhere (a run's parameters.h and its input.h must agree, say).
        _set_everywhere(
            document,
            draw(st.sampled_from(["h", "vmax", "gain", "tmin", "tmax", "l1"])),
            draw(st.sampled_from(EVERYWHERE_VALUES)),
        )
    places = _paths(document)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(places))
        kind = draw(
            st.sampled_from(
                [
                    "replace",
                    "replace",
                    "replace",
                    "delete",
                    "add",
                    "scale",
                    "nest",
                    "grow",
                    "extremes",
                    "squeeze",
                    "root",
                ]
            )
        )
        if kind == "root":
            return draw(st.sampled_from([None, [], "session", 2, [original], {"format": "twolink-session"}]))
        if not path:
            continue
        try:
            parent = _parent(document, path)
            key = path[-1]
            value = parent[key]
        except (KeyError, IndexError, TypeError):
            continue  # an earlier change removed this place
        if kind == "replace":
            parent[key] = copy.deepcopy(draw(st.sampled_from(ODD_JSON_VALUES)))
        elif kind == "delete":
            del parent[key]
        elif kind == "add" and isinstance(parent, dict):
            parent[draw(st.sampled_from(["extra", "", "kind", "number", "\x00"]))] = 1
        elif kind == "scale" and isinstance(value, (int, float)) and not isinstance(value, bool):
            factor = draw(st.sampled_from([1e300, 1e-300, -1.0, 0.0, 1e308, 1.0000001]))
            parent[key] = value * factor if isinstance(value, float) else value * HUGE_INT
        elif kind == "nest":
            parent[key] = [value]
        elif kind == "grow" and isinstance(value, list) and value:
            parent[key] = value + value[-1:] * draw(st.integers(1, 3))
        elif kind in ("extremes", "squeeze") and isinstance(value, list) and len(value) >= 2:
            if not all(isinstance(item, (int, float)) and not isinstance(item, bool) for item in value):
                continue
            if kind == "extremes":  # neighbours at both ends of the float range: their difference overflows
                at = draw(st.integers(0, len(value) - 2))
                parent[key] = [*value[:at], 1.7976931348623157e308, -1.7976931348623157e308, *value[at + 2 :]]
            else:  # the whole list (a time axis, say) scaled down to subnormal steps
                parent[key] = [item * 1e-320 for item in value]
    return document


def as_json_bytes(document: Any, *, bom: bool = False, nul: bool = False) -> bytes:
    """``document`` as JSON the way a careless writer might: NaN and Infinity as bare words, maybe a BOM or NULs."""
    text = json.dumps(document, ensure_ascii=False, allow_nan=True)
    data = text.encode("utf-8", "surrogatepass")
    if bom:
        data = b"\xef\xbb\xbf" + data
    if nul:
        data = data[: len(data) // 2] + b"\x00" + data[len(data) // 2 :]
    return data


# --------------------------------------------------------------------------- replay budget
#: Replays longer than this (and not refused at once for being over the core's cap) are skipped: slow, and valid.
MOST_REPLAYED_SAMPLES = 20_000
CORE_CAP = 10_000_000


def replay_size(record: RunRecord) -> tuple[float, float]:
    """Bounds on how many samples a replay of ``record`` makes (before the core's cap refuses it)."""
    h = record.parameters.h
    run_input = record.input
    with np.errstate(all="ignore"):
        if isinstance(run_input, ExpressionInput):
            count = (run_input.tmax - run_input.tmin) / h + 1
            return count, count
        if isinstance(run_input, SamplesInput):
            return float(run_input.t.size), float(run_input.t.size)
        if isinstance(run_input, Stroke):
            least = (float(run_input.times[-1]) - float(run_input.times[0])) / h
            return least, run_input.duration_bound(record.parameters.retime_vmax) / h + 1
        assert isinstance(run_input, CursorInput)
        count = (float(run_input.t[-1]) - float(run_input.t[0])) / h + 1
        if record.catch_up:  # the run goes on after the release for up to CATCH_UP_TIME_CONSTANTS / K seconds
            return count, min(count + CATCH_UP_TIME_CONSTANTS / (record.parameters.gain * h) + 1, CORE_CAP)
        return count, count


def quick_to_replay(record: RunRecord) -> bool:
    """True when a replay of ``record`` is short, or so long that the core refuses it at once."""
    least, most = replay_size(record)
    return most <= MOST_REPLAYED_SAMPLES or least > 1.1 * CORE_CAP
