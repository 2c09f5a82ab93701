"""Fuzz the studies: evenly spaced values between any two numbers, and studies of values of any kind."""

from __future__ import annotations

import math
import warnings

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from core.session import RunRecord
from core.study import MAX_STUDY_RUNS, Study, linear_values
from tests.fuzz.contract import outcome, refused
from tests.fuzz.strategies import SPECIAL_NUMBERS, fuzz_settings

FUZZ = fuzz_settings(60)
BASE = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0, 0.05, l1=1.0, l2=0.8, vmax=1.0, h=0.01)
# Finite floats of every size, the ends of the float range among them; and anything a caller may pass.
finite = st.floats(allow_nan=False, allow_infinity=False)
anything = st.one_of(finite, st.sampled_from(SPECIAL_NUMBERS), st.integers(), st.text(max_size=3), st.none())


@FUZZ
@given(finite, finite, st.integers(1, 50))
def test_linear_values_are_finite_and_keep_their_ends(start: float, stop: float, count: int) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy's overflow warnings are findings
        values = linear_values(start, stop, count)
    assert len(values) == count and all(math.isfinite(value) for value in values)
    assert values[0] == start and (count == 1 or values[-1] == stop)
    low, high = min(start, stop), max(start, stop)
    assert all(low <= value <= high for value in values)
    with np.errstate(all="ignore"):
        spaced = np.linspace(start, stop, count)
    if np.all(np.isfinite(spaced)):
        assert values == tuple(float(value) for value in spaced)  # as numpy spaces them, where numpy can


@FUZZ
@given(anything, anything, st.one_of(st.integers(-2, MAX_STUDY_RUNS + 2), anything))
def test_linear_values_refuse_what_is_not_a_range(start: object, stop: object, count: object) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        values = outcome(linear_values, start, stop, count)
    if refused(values):
        assert values.code == "ARG_ERROR" and len(values.error.message) < 200, values.error
    else:
        assert all(math.isfinite(value) for value in values)


@FUZZ
@given(st.lists(anything, min_size=1, max_size=4))
def test_a_study_takes_usable_values_and_names_any_other(values: list[object]) -> None:
    study = outcome(Study, BASE, "gain", tuple(values))
    if refused(study):
        assert study.code == "ARG_ERROR" and "values[" in study.error.message and len(study.error.message) < 300
    else:
        assert all(math.isfinite(value) and value > 0 for value in study.values)
