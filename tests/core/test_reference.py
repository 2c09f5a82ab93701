"""References: the sample-count rule, the derivative, CSV and stroke builders, and Reference.check."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core import (
    ArgError,
    FileError,
    FileFormatError,
    FirstPointNotReachableError,
    InfiniteSignalError,
    InvalidInputSizeError,
    MaxSpeedExceededError,
    PointNotReachableError,
    Reference,
    Stroke,
    sample_count,
)
from core.inputs import CursorInput
from core.reference import colon
from tests.common import ARM


@pytest.mark.parametrize(
    "tmin, tmax, h, count",
    [
        (0, 0.3, 0.1, 4),
        (-0.1, 1, 0.001, 1101),
        (0, 6, 0.001, 6001),
        (0, 1, 0.1, 11),
        (0, 1, 0.3, 4),  # 0, 0.3, 0.6, 0.9: MATLAB stops before tmax
        (0, 0.7, 0.1, 8),
        (1, 1.001, 0.001, 2),
        (0, 0.05, 0.1, 1),
    ],
)
def test_sample_count_is_matlab_colon(tmin: float, tmax: float, h: float, count: int) -> None:
    assert sample_count(tmin, tmax, h) == count


@pytest.mark.parametrize(
    "tmin, tmax, h",
    [(0, 1, 0), (0, 1, -0.1), (1, 1, 0.1), (1, 0, 0.1), (math.nan, 1, 0.1), (0, math.inf, 0.1), (0, 1, "a")],
)
def test_sample_count_bad_parameters_are_arg_error(tmin: object, tmax: object, h: object) -> None:
    with pytest.raises(ArgError):
        sample_count(tmin, tmax, h)  # type: ignore[arg-type]


def test_from_samples_length_must_match_the_grid() -> None:
    t = -0.1 + np.arange(1100) * 0.001
    with pytest.raises(InvalidInputSizeError) as caught:
        Reference.from_samples(0.6 * np.cos(t), 0.6 * np.sin(t), h=0.001, tmin=-0.1, tmax=1.0)
    assert "1101" in caught.value.message and "1100" in caught.value.message
    t = -0.1 + np.arange(1101) * 0.001
    reference = Reference.from_samples(0.6 * np.cos(t), 0.6 * np.sin(t), h=0.001, tmin=-0.1, tmax=1.0)
    assert len(reference) == 1101 and reference.tmin == -0.1 and reference.tmax == pytest.approx(1.0)


def test_from_samples_unequal_x_and_y() -> None:
    with pytest.raises(InvalidInputSizeError, match="x has 3 samples but y has 2"):
        Reference.from_samples([1.0, 1.1, 1.2], [0.0, 0.0], h=0.1)
    with pytest.raises(InvalidInputSizeError, match="empty"):
        Reference.from_samples([], [], h=0.1)


def test_from_samples_non_finite_names_the_sample() -> None:
    with pytest.raises(InfiniteSignalError, match=r"y is not finite \(inf\) at sample 3 \(t = 0.2 s\)"):
        Reference.from_samples([1.0, 1.1, 1.2], [0.0, 0.0, math.inf], h=0.1)
    with pytest.raises(InfiniteSignalError, match="sample 2"):
        Reference.from_samples([1.0, math.nan], [0.0, 0.0], h=0.1)


@pytest.mark.parametrize("h, tmin", [(0.0, 0.0), (-0.1, 0.0), (math.nan, 0.0), (0.1, math.inf)])
def test_from_samples_bad_parameters(h: float, tmin: float) -> None:
    with pytest.raises(ArgError):
        Reference.from_samples([1.0, 1.1], [0.0, 0.0], h=h, tmin=tmin)
    with pytest.raises(ArgError):
        Reference.from_samples(["a", "b"], [0.0, 0.0], h=0.1)


def test_derivative_is_forward_then_backward_at_the_end() -> None:
    reference = Reference.from_samples([0.0, 1.0, 3.0, 3.0], [1.0, 0.5, 0.5, 2.0], h=0.5, tmin=2.0)
    np.testing.assert_array_equal(reference.t, [2.0, 2.5, 3.0, 3.5])
    np.testing.assert_array_equal(reference.vx, [2.0, 4.0, 0.0, 0.0])
    np.testing.assert_array_equal(reference.vy, [-1.0, 0.0, 3.0, 3.0])
    single = Reference.from_samples([1.0], [0.5], h=0.1)
    np.testing.assert_array_equal(single.vx, [0.0])
    np.testing.assert_array_equal(single.vy, [0.0])


def test_reference_arrays_are_read_only() -> None:
    reference = Reference.from_samples([1.0, 1.1], [0.0, 0.0], h=0.1)
    for name in ("t", "x", "y", "vx", "vy"):
        with pytest.raises(ValueError):
            getattr(reference, name)[0] = 5.0


def test_from_expression_grid_and_values() -> None:
    reference = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1, 0.001)
    assert len(reference) == 1101 and reference.source == "expression"
    # MATLAB's colon: the first half counted up from tmin, the second down from tmax.
    np.testing.assert_array_equal(reference.t[:550], -0.1 + np.arange(550) * 0.001)
    assert reference.t[550] == (-0.1 + 1.0) / 2  # an odd count: the middle sample halfway between the ends
    np.testing.assert_array_equal(reference.t[551:], 1.0 - np.arange(549, -1, -1) * 0.001)
    np.testing.assert_array_equal(reference.t, colon(-0.1, 0.001, 1.0))
    np.testing.assert_array_equal(reference.x, 0.6 * np.cos(reference.t))


def matlab_colon(a: float, d: float, b: float) -> list[float]:
    """MATLAB's a:d:b for d > 0, one value at a time, as MathWorks describes its algorithm (a second implementation)."""
    steps = math.floor((b - a) / d + 0.5)
    last = a + steps * d
    if abs(last - b) < 4.440892098500626e-16 * max(abs(a), abs(b)):
        count, last = steps + 1, b
    elif last > b:
        count, last = steps, a + (steps - 1) * d
    else:
        count = steps + 1
    values = [math.nan] * count
    values[0] = a
    if count > 1:
        values[count - 1] = last
        half = (count - 1) // 2
        for k in range(half - 1):
            values[k + 1] = a + (k + 1.0) * d
            values[count - k - 2] = last - (k + 1.0) * d
        if 2 * half == count - 1:
            values[half] = (a + last) / 2.0
        else:
            values[half] = a + half * d
            values[half + 1] = last - half * d
    return values


@pytest.mark.parametrize(
    "tmin, h, tmax, count, last",
    [
        (0.0, 0.1, 0.3, 4, 0.3),  # ends at exactly 0.3, not 0.30000000000000004
        (0.0, 0.001, 1 - 1e-12, 1000, 0.999),  # MATLAB: 1,000 samples, not 1,001
        (-0.1, 0.001, 1.0, 1101, 1.0),
        (0.0, 0.1, 1.0, 11, 1.0),
        (1.0, 0.2, 2.0, 6, 2.0),
        (0.0, 0.3, 1.0, 4, 0.8999999999999999),
        (0.0, 1e-5, 1.0, 100001, 1.0),
        (-3.0, 0.7, 2.6, 9, 2.6),
        (1e6, 0.1, 1e6 + 0.5, 6, 1e6 + 0.5),
        (0.0, 0.1, 0.05, 1, 0.0),
    ],
)
def test_time_grids_are_matlabs_colon_in_count_and_value(tmin, h, tmax, count, last) -> None:
    grid = colon(tmin, h, tmax)
    assert len(grid) == count == sample_count(tmin, tmax, h)
    assert grid[-1] == last
    assert grid.tolist() == matlab_colon(tmin, h, tmax)


@settings(max_examples=200, deadline=None)
@given(
    tmin=st.floats(-1e3, 1e3, allow_nan=False),
    h=st.floats(1e-2, 10.0, allow_nan=False),
    span=st.floats(1e-3, 1e2, allow_nan=False),
)
def test_any_grid_is_value_for_value_the_second_implementation(tmin: float, h: float, span: float) -> None:
    assert colon(tmin, h, tmin + span).tolist() == matlab_colon(tmin, h, tmin + span)


def test_too_many_samples_is_arg_error_not_memory_error() -> None:
    with pytest.raises(ArgError, match="more than the 10,000,000 one run may hold"):
        Reference.from_expression("t", "t", 0.0, 1e9, 1e-9)
    with pytest.raises(ArgError, match="more than the 10,000,000 one run may hold"):
        Reference.from_stroke([0.0, 1e9], [1.0, 1.1], [0.0, 0.0], h=1e-9)
    with pytest.raises(ArgError, match="one run may hold"):
        sample_count(0.0, 1.0, 1e-320)


# --------------------------------------------------------------------- CSV references
def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def test_from_csv_reads_a_uniform_file(tmp_path: Path) -> None:
    path = write(tmp_path / "ref.csv", "t, x, y\n0.5,1.0,0.0\n0.6,1.1,0.1\n\n0.7,1.2,0.3\n")
    reference = Reference.from_csv(path)
    assert reference.source == "csv" and len(reference) == 3
    assert reference.h == pytest.approx(0.1)
    np.testing.assert_array_equal(reference.t, [0.5, 0.6, 0.7])
    np.testing.assert_array_equal(reference.y, [0.0, 0.1, 0.3])
    np.testing.assert_allclose(reference.vx, [1.0, 1.0, 1.0])


@pytest.mark.parametrize(
    "text, line, hint",
    [
        ("time,x,y\n0,1,0\n0.1,1,0\n", 1, "header"),
        ("t,x\n0,1\n", 1, "header"),
        ("t,x,y\n0,1,0\n0.1,1\n", 3, "expected 3 values"),
        ("t,x,y\n0,1,0\n0.1,one,0\n", 3, "not three numbers"),
        ("t,x,y\n0,1,0\n0.1,inf,0\n", 3, "finite"),
        ("t,x,y\n0,1,0\n0.1,1,0\n0.3,1,0\n0.4,1,0\n", 4, "uniform step"),
        ("t,x,y\n0,0,0\n0.1,1,0\n0.2,1,0\n0.3,1,0\n0.45,1,0\n", 6, "uniform step"),
        ("t,x,y\n0,1,0\n0.15,1,0\n0.2,1,0\n0.3,1,0\n0.4,1,0\n", 3, "uniform step"),
        ("t,x,y\n0,1,0\n\n0.1,1,0\n\n0.2,1,0\n0.35,1,0\n", 7, "uniform step"),  # blank lines counted
        ("t,x,y\n0,1,0\n-0.1,1,0\n-0.2,1,0\n", 3, "must increase"),
        ("t,x,y\n0,1,0\n0.1,1,0\n0.1,1,0\n0.3,1,0\n", 4, "must increase"),
    ],
)
def test_from_csv_format_errors_name_the_line(tmp_path: Path, text: str, line: int, hint: str) -> None:
    with pytest.raises(FileFormatError) as caught:
        Reference.from_csv(write(tmp_path / "ref.csv", text))
    assert f"line {line}:" in caught.value.message
    assert hint in caught.value.message


@pytest.mark.parametrize("text", ["", "t,x,y\n", "t,x,y\n0,1,0\n"])
def test_from_csv_needs_two_samples(tmp_path: Path, text: str) -> None:
    with pytest.raises(FileFormatError):
        Reference.from_csv(write(tmp_path / "ref.csv", text))


def test_from_csv_binary_file_is_format_error(tmp_path: Path) -> None:
    path = tmp_path / "ref.csv"
    path.write_bytes(b"\xff\xfe\x00t,x,y")
    with pytest.raises(FileFormatError):
        Reference.from_csv(path)


def test_from_csv_missing_file_or_folder_is_file_error(tmp_path: Path) -> None:
    with pytest.raises(FileError, match="does not exist"):
        Reference.from_csv(tmp_path / "nowhere.csv")
    with pytest.raises(FileError):
        Reference.from_csv(tmp_path)


# -------------------------------------------------------------------------- strokes
def test_stroke_replays_at_the_drawing_speed() -> None:
    reference = Reference.from_stroke([5.0, 6.0], [0.5, 0.7], [0.0, 0.4], h=0.25)
    assert reference.source == "stroke"
    np.testing.assert_allclose(reference.t, [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(reference.x, [0.5, 0.55, 0.6, 0.65, 0.7])
    np.testing.assert_allclose(reference.vy, 0.4)


def test_stroke_respects_uneven_timestamps() -> None:
    # Fast for 0.1 s, then slow for 0.9 s: the resampled curve keeps both speeds.
    reference = Reference.from_stroke([0.0, 0.1, 1.0], [0.5, 0.6, 0.7], [0.0, 0.0, 0.0], h=0.05)
    assert len(reference) == 21
    assert reference.x[1] == pytest.approx(0.55)
    assert reference.x[11] == pytest.approx(0.65)
    assert reference.vx[0] == pytest.approx(1.0) and reference.vx[10] == pytest.approx(0.1 / 0.9)


def test_stroke_duplicates_are_merged_keeping_the_last() -> None:
    reference = Reference.from_stroke([0.0, 0.0, 0.5, 0.5, 0.5, 1.0], [9.0, 0.5, 9.0, 9.0, 0.6, 0.7], [0.0] * 6, h=0.5)
    np.testing.assert_allclose(reference.x, [0.5, 0.6, 0.7])
    single = Reference.from_stroke([2.0, 2.0], [0.5, 0.6], [0.1, 0.2], h=0.01)
    assert len(single) == 1 and single.x[0] == 0.6 and single.y[0] == 0.2


def test_stroke_end_is_held_on_the_last_sample() -> None:
    reference = Reference.from_stroke([0.0, 0.25], [0.5, 1.0], [0.0, 0.0], h=0.1)
    np.testing.assert_allclose(reference.t, [0.0, 0.1, 0.2, 0.3])
    assert reference.x[-1] == 1.0


def test_stroke_retiming_respects_vmax() -> None:
    times = [0.0, 0.01, 0.02, 0.5]
    xs, ys = [1.0, 1.3, 1.3, 1.35], [0.0, 0.0, -0.4, -0.4]
    fast = Reference.from_stroke(times, xs, ys, h=0.001)
    violation = fast.check(ARM, vmax=1.0)
    assert violation is not None and violation.code == "MAX_SPEED_EXCEEDED_ERROR"
    slow = Reference.from_stroke(times, xs, ys, h=0.001, retime_vmax=1.0)
    assert np.all(np.abs(slow.vx) <= 1.0) and np.all(np.abs(slow.vy) <= 1.0)
    assert slow.check(ARM, vmax=1.0) is None
    assert slow.tmax >= 0.7  # 0.3 m and 0.4 m at <= 1 m/s, then the slow part
    # The slow last segment is left as drawn.
    middle_of_last_segment = int(np.searchsorted(slow.t, slow.tmax - 0.24))
    assert slow.vx[middle_of_last_segment] == pytest.approx(0.05 / 0.48, rel=1e-6)
    np.testing.assert_allclose(slow.x[[0, -1]], [1.0, 1.35])


@settings(max_examples=100, deadline=None, database=None)
@given(
    steps=st.lists(
        st.tuples(st.floats(0.0, 0.05), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3)), min_size=1, max_size=30
    ),
    vmax=st.floats(0.1, 5.0),
    h=st.sampled_from([0.001, 0.004, 0.01]),
)
def test_retimed_strokes_never_exceed_vmax(steps: list[tuple[float, float, float]], vmax: float, h: float) -> None:
    times, xs, ys = [0.0], [1.0], [0.0]
    for dt, dx, dy in steps:
        times.append(times[-1] + dt)
        xs.append(xs[-1] + dx)
        ys.append(ys[-1] + dy)
    reference = Reference.from_stroke(times, xs, ys, h=h, retime_vmax=vmax)
    assert np.all(np.abs(reference.vx) <= vmax) and np.all(np.abs(reference.vy) <= vmax)
    assert reference.x[-1] == pytest.approx(xs[-1], abs=1e-12)


def test_stroke_bad_input() -> None:
    with pytest.raises(InvalidInputSizeError):
        Reference.from_stroke([0.0, 0.1], [0.5], [0.0, 0.0], h=0.01)
    with pytest.raises(InvalidInputSizeError):
        Reference.from_stroke([], [], [], h=0.01)
    with pytest.raises(InfiniteSignalError):
        Reference.from_stroke([0.0, 0.1], [0.5, math.nan], [0.0, 0.0], h=0.01)
    with pytest.raises(ArgError, match="must not decrease"):
        Reference.from_stroke([0.0, 0.2, 0.1], [0.5, 0.6, 0.7], [0.0] * 3, h=0.01)
    with pytest.raises(ArgError):
        Reference.from_stroke([0.0, 0.1], [0.5, 0.6], [0.0, 0.0], h=0.0)
    with pytest.raises(ArgError):
        Reference.from_stroke([0.0, 0.1], [0.5, 0.6], [0.0, 0.0], h=0.01, retime_vmax=-1.0)


# ---------------------------------------------------------------------------- check
def line(xs: list[float], h: float = 0.1) -> Reference:
    return Reference.from_samples(xs, [0.0] * len(xs), h=h)


def test_check_returns_none_for_a_valid_reference() -> None:
    assert line([1.0, 1.01, 1.02]).check(ARM, vmax=1.0) is None


def test_check_returns_the_first_violation() -> None:
    # Sample 3 (index 2) leaves the ring, and the step after sample 5 is too fast: the first wins.
    violation = line([1.0, 1.05, 1.9, 1.5, 1.5, 0.5, 0.5]).check(ARM, vmax=9.0)
    assert violation is not None
    assert violation.code == "POINT_NOT_REACHABLE_ERROR" and violation.index == 2
    assert violation.t == pytest.approx(0.2) and violation.x == 1.9 and violation.value == pytest.approx(1.9)
    assert "t = 0.2 s" in violation.message and "sample 3" in violation.message
    assert isinstance(violation.to_error(), PointNotReachableError)
    # Now the speed comes first: 0.5 m in 0.1 s leaving sample 2.
    violation = line([1.0, 1.05, 1.55, 1.9]).check(ARM, vmax=1.0)
    assert violation is not None and violation.code == "MAX_SPEED_EXCEEDED_ERROR"
    assert violation.index == 1 and violation.value == pytest.approx(5.0)
    assert "5 m/s along x" in violation.message
    assert isinstance(violation.to_error(), MaxSpeedExceededError)


def test_check_speed_is_per_axis_not_the_norm() -> None:
    # 0.08 m/s on each axis: the norm is 0.113 but no component exceeds 0.1.
    reference = Reference.from_samples([1.0, 1.008], [0.0, 0.008], h=0.1)
    assert reference.check(ARM, vmax=0.1) is None
    violation = reference.check(ARM, vmax=0.079)
    assert violation is not None and violation.code == "MAX_SPEED_EXCEEDED_ERROR"


def test_check_first_point() -> None:
    violation = line([2.1, 1.0]).check(ARM, vmax=100.0)
    assert violation is not None and violation.code == "FIRST_POINT_NOT_REACHABLE_ERROR"
    assert violation.index == 0
    assert violation.message.startswith("First point (2.10, 0.00) is outside the reachable ring 0.20 < r < 1.80")
    assert isinstance(violation.to_error(), FirstPointNotReachableError)


def test_check_bad_vmax() -> None:
    with pytest.raises(ArgError):
        line([1.0, 1.1]).check(ARM, vmax=0.0)


def test_csv_with_a_byte_order_mark_reads_like_plain_utf8(tmp_path) -> None:
    """Spreadsheets save "CSV UTF-8" with a BOM; the header must still be recognised."""
    path = tmp_path / "bom.csv"
    path.write_text("\ufefft,x,y\n0,0.5,0\n0.1,0.6,0\n", encoding="utf-8")
    reference = Reference.from_csv(path)
    assert reference.x.tolist() == [0.5, 0.6]


def test_from_csv_field_over_the_limit_is_an_error_at_its_line(tmp_path: Path) -> None:
    """Longer than the csv module's limit: FILE_FORMAT_ERROR naming the line, without quoting the field in full."""
    with pytest.raises(FileFormatError, match="line 3: not valid CSV") as caught:
        Reference.from_csv(write(tmp_path / "ref.csv", "t,x,y\n0,1,0\n0.1," + "9" * 131_073 + ",0\n"))
    assert len(caught.value.message) < 400


def test_from_csv_quotes_a_bad_line_in_part_only(tmp_path: Path) -> None:
    with pytest.raises(FileFormatError, match="is not three numbers") as caught:
        Reference.from_csv(write(tmp_path / "ref.csv", "t,x,y\n0,1,0\n0.1," + "x" * 100_000 + ",0\n"))
    assert len(caught.value.message) < 400


# Regressions found by the fuzz tests (tests/fuzz): each was a traceback or a silently wrong reference.
def test_a_start_time_too_large_for_the_step_is_refused() -> None:
    # 1e300 + 0.01 == 1e300: the samples all had the same time, and the run recorded a t that never moved.
    with pytest.raises(ArgError, match="lost to rounding"):
        Reference.from_samples([1.0, 1.01], [0.0, 0.0], 0.01, tmin=1e300)


def test_the_constructor_checks_what_it_is_given() -> None:
    with pytest.raises(ArgError, match="h must be a number"):
        Reference(t=[0.0, 0.1], x=[1.0, 1.0], y=[0.0, 0.0], h="")  # type: ignore[arg-type]  # TypeError in numpy
    with pytest.raises(InvalidInputSizeError):
        Reference(t=[0.0, 0.1], x=[1.0], y=[0.0, 0.0], h=0.1)
    with pytest.raises(InfiniteSignalError):
        Reference(t=[0.0, 0.1], x=[1.0, math.nan], y=[0.0, 0.0], h=0.1)
    with pytest.raises(ArgError, match="t must increase"):
        Reference(t=[0.1, 0.0], x=[1.0, 1.0], y=[0.0, 0.0], h=0.1)


def test_checks_refuse_a_bad_vmax_or_arm_as_arg_error() -> None:
    reference = Reference.from_samples([1.0, 1.01, 1.02], [0.0, 0.0, 0.0], 0.01)
    with pytest.raises(ArgError):
        reference.too_fast_mask(())  # type: ignore[arg-type]  # a broadcasting ValueError
    with pytest.raises(ArgError):
        reference.check("arm", 1.0)  # type: ignore[arg-type]  # AttributeError
    with pytest.raises(ArgError):
        reference.unreachable_mask(None)  # type: ignore[arg-type]


def test_samples_that_are_not_real_numbers_are_arg_error() -> None:
    with pytest.raises(ArgError):
        Reference.from_stroke(np.array([0.0, 1j]), [1.0, 1.0], [0.0, 0.0], 0.1)  # ComplexWarning before
    with pytest.raises(ArgError):
        Reference.from_samples(["1", "2"], [0.0, 0.0], 0.1)  # numeric text was taken as numbers
    with pytest.raises(ArgError):
        CursorInput.from_array(np.zeros((1, 3), dtype=complex))
    with pytest.raises(ArgError):
        Stroke([0.0, 0.1], [1.0, 1.1], [0.0, 0.0]).duration_bound(b"x")  # type: ignore[arg-type]  # TypeError


def test_a_csv_whose_speeds_overflow_is_a_file_format_error(tmp_path: Path) -> None:
    # The difference of neighbouring values overflowed with a RuntimeWarning, and the speed was -inf.
    path = write(tmp_path / "ref.csv", "t,x,y\n0,1,0\n0.1,-1.7976931348623157e308,0\n0.2,1,0\n")
    with pytest.raises(FileFormatError, match="speed along x is not finite"):
        Reference.from_csv(path)
    times = write(tmp_path / "times.csv", "t,x,y\n-1.7976931348623157e308,1,0\n1.7976931348623157e308,1,0\n")
    with pytest.raises(FileFormatError):
        Reference.from_csv(times)


def test_strokes_at_the_ends_of_the_floats_are_arg_errors() -> None:
    """ArgError rather than numpy's overflow RuntimeWarnings; a bound that overflows is inf."""
    huge = 1.7976931348623157e308
    with pytest.raises(ArgError, match="span more seconds"):  # np.diff overflowed with a RuntimeWarning
        Stroke([-huge, huge], [1.0, 1.0], [0.0, 0.0])
    with pytest.raises(ArgError, match="describes a run of inf samples"):  # "overflow in scalar divide"
        Reference.from_stroke([0.0, 0.002], [1.0, 1.1], [0.0, 0.0], 5e-324)
    assert Stroke([0.0, 1.0], [-huge, huge], [0.0, 0.0]).duration_bound(1.0) == math.inf


def _long_reference(path: Path, rows: int, bad_line: int | None = None) -> Path:
    lines = [f"{k * 1e-3!r},{0.5 + 1e-4 * k!r},0.25\n" for k in range(rows)]
    if bad_line is not None:
        lines[bad_line - 2] = "0.001,abc,0.0\n"
    return write(path, "t,x,y\n" + "".join(lines))


def test_a_long_csv_reads_in_bulk_and_names_a_bad_line_quickly(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # 1,000,000 rows read at 75,000 a second, and a bad line 3 was reported only after 12.1 s: every line
    # went through the csv module, float() and numpy one by one. Now numpy parses the file in parts, and a
    # part it refuses is read line by line to name the line. Work is counted here; timings: bench_files.py.
    import core.reference_csv

    rows_line_by_line: list[int] = []
    checked = core.reference_csv._checked_rows

    def counted(rows, first_line, where, values, lines):  # type: ignore[no-untyped-def]
        rows = list(rows)
        rows_line_by_line.append(len(rows))
        return checked(rows, first_line, where, values, lines)

    monkeypatch.setattr(core.reference_csv, "_checked_rows", counted)
    good = Reference.from_csv(_long_reference(tmp_path / "good.csv", 200_000))
    assert len(good) == 200_000 and good.x[-1] == 0.5 + 1e-4 * 199_999 and rows_line_by_line == []
    for bad_line in (3, 150_000):
        with pytest.raises(FileFormatError, match=f"line {bad_line}: '0.001,abc,0.0' is not three numbers"):
            Reference.from_csv(_long_reference(tmp_path / "bad.csv", 200_000, bad_line))
        part_rows = core.reference_csv._PART_CHARACTERS // 20  # the lines are over 20 characters long
        assert len(rows_line_by_line) == 1 and rows_line_by_line[0] <= part_rows, rows_line_by_line
        rows_line_by_line.clear()
