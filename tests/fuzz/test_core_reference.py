"""Fuzz core.Reference's builders and checks, sample_count, and the run inputs (Stroke, ExpressionInput, ...)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from core import Arm, CursorInput, ExpressionInput, Reference, SamplesInput, Stroke, colon, sample_count
from tests.fuzz.contract import assert_finite, assert_finite_reference, outcome, refused
from tests.fuzz.strategies import (
    arguments,
    arms,
    bad_paths,
    bad_values,
    expressions,
    fuzz_settings,
    good_x_expressions,
    good_y_expressions,
    paths,
    references,
    speeds,
    steps,
    tame,
    times,
)

FUZZ = fuzz_settings(45)
spans = st.floats(0.01, 1.0)


@st.composite
def colon_arguments(draw: st.DrawFn) -> dict[str, Any]:
    tmin = draw(times)
    return draw(arguments({"tmin": st.just(tmin), "tmax": st.just(tmin + draw(spans)), "h": steps}))


@FUZZ
@given(colon_arguments())
def test_sample_count(args: dict[str, Any]) -> None:
    count = outcome(sample_count, args["tmin"], args["tmax"], args["h"])
    if not refused(count):
        assert isinstance(count, int) and 1 <= count <= 10_000_000
    grid = outcome(colon, args["tmin"], tame(args["h"]), args["tmax"])
    if not refused(grid):
        assert_finite(grid)
        assert grid.ndim == 1 and grid.size == sample_count(args["tmin"], args["tmax"], tame(args["h"]))
        assert grid[0] == float(args["tmin"]) and grid[-1] <= float(args["tmax"])
        assert np.all(np.diff(grid) > 0), "colon's values do not increase"


@st.composite
def sample_arguments(draw: st.DrawFn) -> dict[str, Any]:
    xs, ys = draw(paths(Arm(1.0, 0.8)))
    tmin = draw(times)
    h = draw(steps)
    tmax = draw(st.sampled_from([None, tmin + (len(xs) - 1) * h, tmin + len(xs) * h]))
    valid = {
        "x": st.just(xs),
        "y": st.just(ys),
        "h": st.just(h),
        "tmin": st.just(tmin),
        "tmax": st.just(tmax),
        "source": st.just("samples"),
    }
    return draw(arguments(valid))


@FUZZ
@given(sample_arguments())
def test_from_samples(args: dict[str, Any]) -> None:
    reference = outcome(Reference.from_samples, **args)
    if not refused(reference):
        assert_finite_reference(reference)


@st.composite
def expression_arguments(draw: st.DrawFn) -> dict[str, Any]:
    tmin = draw(times)
    valid = {
        "x_expr": st.one_of(good_x_expressions, expressions),
        "y_expr": st.one_of(good_y_expressions, expressions),
        "tmin": st.just(tmin),
        "tmax": st.just(tmin + draw(spans)),
        "h": steps,
    }
    args = draw(arguments(valid))
    args["h"] = tame(args["h"])
    return args


@FUZZ
@given(expression_arguments())
def test_from_expression(args: dict[str, Any]) -> None:
    reference = outcome(Reference.from_expression, **args)
    if not refused(reference):
        assert_finite_reference(reference)
        assert len(reference) == sample_count(args["tmin"], args["tmax"], args["h"])


@st.composite
def stroke_arguments(draw: st.DrawFn) -> dict[str, Any]:
    xs, ys = draw(paths(Arm(1.0, 0.8), max_size=20))
    gaps = draw(st.lists(st.sampled_from([0.0, 0.001, 0.01, 0.05]), min_size=len(xs) - 1, max_size=len(xs) - 1))
    stamps = [0.0]
    for gap in gaps:
        stamps.append(stamps[-1] + gap)
    valid = {
        "times": st.just(stamps),
        "xs": st.just(xs),
        "ys": st.just(ys),
        "h": steps,
        "retime_vmax": st.one_of(st.none(), speeds),
    }
    args = draw(arguments(valid))
    args["h"] = tame(args["h"])
    # Retiming at a crawl makes a long (slow, valid) stroke: keep it to some thousands of samples.
    args["retime_vmax"] = tame(args["retime_vmax"], low=0.1)
    return args


@FUZZ
@given(stroke_arguments())
def test_from_stroke(args: dict[str, Any]) -> None:
    reference = outcome(Reference.from_stroke, **args)
    if not refused(reference):
        assert_finite_reference(reference)
        vmax = args["retime_vmax"]
        if vmax is not None:
            assert np.all(np.abs(reference.vx) <= vmax) and np.all(np.abs(reference.vy) <= vmax)


@FUZZ
@given(bad_paths)
def test_from_csv_paths(path: Any) -> None:
    reference = outcome(Reference.from_csv, path)
    assert refused(reference), f"{path!r} read as a reference"  # the scratch folder holds no reference file


@FUZZ
@given(st.tuples(references(Arm(1.0, 0.8)), arguments({"arm": arms, "vmax": speeds})))
def test_check_and_masks(case: tuple[Reference, dict[str, Any]]) -> None:
    reference, args = case
    violation = outcome(reference.check, args["arm"], args["vmax"])
    if not refused(violation) and violation is not None:
        assert 0 <= violation.index < len(reference)
        error = violation.to_error()
        assert error.code == violation.code
    mask = outcome(reference.unreachable_mask, args["arm"])
    if not refused(mask):
        assert mask.shape == (len(reference),) and mask.dtype == np.bool_
    fast = outcome(reference.too_fast_mask, args["vmax"])
    if not refused(fast):
        assert fast.shape == (len(reference),) and fast.dtype == np.bool_
    # Retiming to a crawl is valid and makes millions of samples: a vmax that slow is tamed to 0.1 m/s.
    vmax = tame(args["vmax"], low=0.1)
    slower = outcome(reference.retimed, vmax)
    if not refused(slower):
        assert_finite_reference(slower)
        assert slower.h == reference.h and slower.tmin == reference.tmin and slower.tmax >= reference.tmax
        limit = float(vmax) * (1 + 1e-9)
        assert np.all(np.abs(slower.vx) <= limit) and np.all(np.abs(slower.vy) <= limit)


@st.composite
def constructor_arguments(draw: st.DrawFn) -> dict[str, Any]:
    xs, ys = draw(paths(Arm(1.0, 0.8)))
    h = draw(steps)
    valid = {"t": st.just(np.arange(len(xs)) * h), "x": st.just(xs), "y": st.just(ys), "h": st.just(h)}
    return draw(arguments(valid))


@FUZZ
@given(constructor_arguments())
def test_reference_constructor(args: dict[str, Any]) -> None:
    reference = outcome(Reference, **args)
    if not refused(reference):
        assert_finite_reference(reference)


# --------------------------------------------------------------------------- inputs
@FUZZ
@given(expression_arguments())  # the same fields as Reference.from_expression's
def test_expression_input(args: dict[str, Any]) -> None:
    h = args.pop("h")
    made = outcome(ExpressionInput, **args)
    if refused(made):
        return
    count = outcome(made.sample_count, h)
    if not refused(count):
        assert isinstance(count, int) and count >= 1
    reference = outcome(made.reference, h)
    if not refused(reference):
        assert_finite_reference(reference)


@st.composite
def samples_input_arguments(draw: st.DrawFn) -> dict[str, Any]:
    xs, ys = draw(paths(Arm(1.0, 0.8)))
    h = draw(steps)
    t0 = draw(times)
    valid = {
        "t": st.just([t0 + k * h for k in range(len(xs))]),
        "x": st.just(xs),
        "y": st.just(ys),
        "h": st.just(h),
        "name": st.sampled_from(["", "ref.csv"]),
    }
    return draw(arguments(valid))


@FUZZ
@given(samples_input_arguments())
def test_samples_input(args: dict[str, Any]) -> None:
    made = outcome(SamplesInput, **args)
    if refused(made):
        return
    reference = outcome(made.reference)
    if not refused(reference):
        assert_finite_reference(reference)
        again = outcome(SamplesInput.from_reference, reference, made.name)
        assert not refused(again) and again == made


@FUZZ
@given(stroke_arguments())
def test_stroke_input(args: dict[str, Any]) -> None:
    made = outcome(Stroke, args["times"], args["xs"], args["ys"])
    if refused(made):
        return
    assert len(made) >= 1
    assert_finite(made.duration)
    bound = outcome(made.duration_bound, args["retime_vmax"])
    reference = outcome(made.reference, args["h"], args["retime_vmax"])
    if not refused(bound):
        assert isinstance(bound, float) and bound >= made.duration
        if math.isinf(bound):
            # Retimed to a vmax near 0 (or points near the ends of the float range), the stroke lasts longer than
            # any number: the only bound is inf, and no reference can be made of it.
            assert refused(reference), reference
        elif not refused(reference):
            assert reference.tmax <= bound + args["h"] * (1 + 1e-9) + 1e-12


@st.composite
def cursor_arguments(draw: st.DrawFn) -> dict[str, Any]:
    xs, ys = draw(paths(Arm(1.0, 0.8), max_size=20))
    h = draw(steps)
    return draw(
        arguments({"t": st.just([k * h for k in range(len(xs))]), "x": st.just(xs), "y": st.just(ys)}, max_bad=1)
    )


@FUZZ
@given(cursor_arguments())
def test_cursor_input(args: dict[str, Any]) -> None:
    made = outcome(CursorInput, **args)
    if not refused(made):
        x, y = made.path()
        assert_finite(x, y)


@FUZZ
@given(st.one_of(bad_values, st.lists(st.lists(st.floats(-2, 2), min_size=3, max_size=3), max_size=5), bad_values))
def test_cursor_input_from_array(table: Any) -> None:
    made = outcome(CursorInput.from_array, table)
    if not refused(made):
        assert_finite(made.t, made.x, made.y)
        assert math.isfinite(float(made.t[0]))
