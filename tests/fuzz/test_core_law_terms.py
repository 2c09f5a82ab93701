"""Fuzz the law's terms: runs recording parameters of any kind, samples of any index, ellipses of any size."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from core import Arm, Reference, RunResult, simulate
from core.law_terms import MAX_ELLIPSE_POINTS, law_terms, law_terms_at
from tests.fuzz.contract import outcome, refused
from tests.fuzz.strategies import ODD_SCALARS, SPECIAL_NUMBERS, fuzz_settings

FUZZ = fuzz_settings(60)
RUN = simulate(Arm(1.0, 0.8), Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0, 0.05, 0.01), vmax=1.0)
PARAMETERS = ("l1", "l2", "vmax", "h", "gain")
values = st.one_of(st.floats(), st.sampled_from(SPECIAL_NUMBERS), st.sampled_from(ODD_SCALARS), st.integers())


@FUZZ
@given(
    st.dictionaries(st.sampled_from(PARAMETERS), values),
    st.sampled_from(["OFFLINE_GIVEN", "ONLINE"]),
    st.integers(-12, 12),
)
def test_a_run_with_any_parameters_has_finite_terms_or_arg_error(
    parameters: dict[str, Any], mode: str, index: int
) -> None:
    settings: dict[str, Any] = {"l1": RUN.l1, "l2": RUN.l2, "vmax": RUN.vmax, "h": RUN.h, "gain": RUN.gain}
    settings.update(parameters)
    run = outcome(
        RunResult.from_columns,
        [getattr(RUN, name) for name in ("t", "q1", "q2", "x", "y", "dx", "dy")],
        mode=mode,
        **settings,
    )
    if refused(run):
        assert run.code == "ARG_ERROR" and len(run.error.message) < 200, run.error
        return
    for name in PARAMETERS:  # what a run holds is a float: NaN (not recorded) or what the simulator takes
        value = getattr(run, name)
        assert type(value) is float and (math.isnan(value) or value > 0), (name, value)
    terms = outcome(law_terms_at, run, index)
    if refused(terms):
        assert terms.code == "ARG_ERROR", terms.error
        return
    with np.errstate(all="ignore"):
        assert all(math.isfinite(v) for v in (*terms.tip, *terms.feed_forward, *terms.semi_axes)), terms


@FUZZ
@given(st.one_of(values, st.integers(-5, 200), st.integers(MAX_ELLIPSE_POINTS - 2, 10**500)), st.floats(-1, 1))
def test_an_ellipse_of_any_size_is_drawn_or_refused(points: Any, radians: float) -> None:
    terms = law_terms(Arm(1.0, 0.8), 0.0, 1.0, 1.0, 0.5, 0.0, 0.0, gain=1.0)
    drawn = outcome(terms.ellipse, radians, points)
    if refused(drawn):
        assert drawn.code == "ARG_ERROR" and len(drawn.error.message) < 200, drawn.error
        return
    xs, ys = drawn
    assert 3 <= len(xs) == len(ys) == points <= MAX_ELLIPSE_POINTS
