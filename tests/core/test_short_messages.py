"""Every value a message shows is short (``%g``-style), whatever its size: huge, tiny or negative, float or int."""

from __future__ import annotations

import ast
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from app.model.stroke_check import check_stroke
from core import LiveSimulator, Reference, RunResult, SimulationError, simulate
from core.checks import shown
from core.law_terms import law_terms_at
from core.session import RunRecord
from tests.common import ARM, ROOT
from tests.fuzz.strategies import fuzz_settings

# The longest run of digits a short number has: %g's six, a float's repr its seventeen.
LONGEST_DIGITS = 17
# Numbers of every size and sign: huge, tiny, around the ring's radii.
floats = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.sampled_from([1e300, -1e300, 1.7976931348623157e308, 5e-324, -1e-300, 12345678.9, -0.004]),
)
huge_ints = st.one_of(st.integers(min_value=10**15, max_value=10**60), st.integers(max_value=-(10**15)))


def assert_short(message: str) -> None:
    longest = max((len(digits) for digits in re.findall(r"\d+", message)), default=0)
    assert longest <= LONGEST_DIGITS, message[:200]
    assert len(message) < 600, message[:200]


def message_of(call: object, *args: object, **kwargs: object) -> str:
    try:
        call(*args, **kwargs)  # type: ignore[operator]
    except SimulationError as error:
        return error.message
    raise AssertionError(f"{call} accepted {args}")


def made(call: object, *args: object) -> object:
    """``call(*args)``, or None when it refused them (with a short message)."""
    try:
        with np.errstate(all="ignore"):
            return call(*args)  # type: ignore[operator]
    except SimulationError as error:
        assert_short(error.message)
        return None


@fuzz_settings(60)
@given(st.one_of(floats, huge_ints, st.integers()), st.one_of(st.none(), st.integers(0, 6)))
def test_shown_is_short_for_any_number(value: float, places: int | None) -> None:
    text = shown(value, places)
    assert len(text) <= 26, text
    assert_short(text)


@pytest.mark.parametrize(("value", "places", "text"), [(2.1, 2, "2.10"), (-0.5531, 3, "-0.553"), (1e300, 2, "1e+300")])
def test_shown_keeps_fixed_decimals_for_ordinary_sizes(value: float, places: int, text: str) -> None:
    assert shown(value, places) == text


def test_a_start_point_of_1e300_is_named_in_short() -> None:
    message = message_of(LiveSimulator(ARM, 1.0, 0.001).start, 0.0, 1e300, 0.0)
    assert "First point (1e+300, 0.00)" in message and "r = 1e+300 m" in message
    assert_short(message)


def test_an_index_of_50_digits_is_named_in_short() -> None:
    run = simulate(ARM, Reference.from_expression("1.0+0*t", "0.3+0*t", 0, 0.01, 0.001), vmax=1.0)
    message = message_of(law_terms_at, run, 10**50)
    assert "found an integer of 51 digits" in message
    assert_short(message)


@fuzz_settings(40)
@given(x=floats, y=floats)
def test_first_points_anywhere_are_named_in_short(x: float, y: float) -> None:
    if ARM.reachable(x, y):
        return
    assert_short(message_of(LiveSimulator(ARM, 1.0, 0.001).start, 0.0, x, y))
    reference = made(Reference.from_samples, [x, 1.0], [y, 0.3], 0.001)
    if reference is not None:
        assert_short(message_of(simulate, ARM, reference, 1.0))


@fuzz_settings(40)
@given(x=floats, y=floats, t=st.floats(1e-3, 1e300))
def test_points_left_anywhere_are_named_in_short(x: float, y: float, t: float) -> None:
    if ARM.reachable(x, y):
        return
    reference = made(Reference.from_samples, [1.0, 1.0, x], [0.3, 0.3, y], 0.001)
    if reference is not None:
        assert_short(message_of(simulate, ARM, reference, 1e308))
    live = LiveSimulator(ARM, 1.0, 0.001, edge="stop")
    live.start(0.0, 1.0, 0.3)
    live.push(0.01, x, y)
    assert_short(message_of(live.advance_to, 0.01))
    checked = made(check_stroke, np.array([0.0, t]), np.array([1.0, x]), np.array([0.3, y]), ARM, 1.0, t / 4)
    if checked is not None:
        assert_short(checked.note)  # type: ignore[attr-defined]


@fuzz_settings(30)
@given(number=huge_ints)
def test_huge_counts_are_named_in_short(number: int) -> None:
    run = simulate(ARM, Reference.from_expression("1.0+0*t", "0.3+0*t", 0, 0.01, 0.001), vmax=1.0)
    assert_short(message_of(law_terms_at, run, number))
    record = RunRecord.given("1.0+0*t", "0.3+0*t", 0, 0.01, l1=1.0, l2=0.8, vmax=1.0, h=0.001)
    cursor = [[0.0, 1.0, 0.3], [0.01, 1.0, 0.31]]
    live = RunRecord.live(cursor, l1=1.0, l2=0.8, vmax=1.0, h=0.001)
    for changed in ({"number": -abs(number)}, {"stopped_after": -abs(number)}):
        assert_short(message_of(type(record), record.mode, record.parameters, record.input, **changed))
    assert_short(message_of(type(live), live.mode, live.parameters, live.input, stopped_after=abs(number)))
    assert isinstance(run, RunResult)


def test_no_message_formats_a_number_with_fixed_decimals() -> None:
    """The cause, kept away: ``{x:.2f}`` prints 1e300 with 301 digits; ``shown(x, 2)`` does not (timings aside)."""
    fixed = []
    for path in [*ROOT.glob("core/*.py"), *ROOT.glob("app/**/*.py")]:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FormattedValue) and node.format_spec is not None:
                spec = ast.unparse(node.format_spec)
                if re.search(r"\.\d+f", spec) and "elapsed" not in ast.unparse(node.value):
                    fixed.append(f"{path.relative_to(ROOT)}:{node.lineno}: {ast.unparse(node.value)}")
    assert fixed == []
