"""Reference.from_workspace (the original's model reading xstar and xstardot) and a given feed-forward speed."""

from __future__ import annotations

import numpy as np
import pytest

from core import ArgError, InfiniteSignalError, InvalidInputSizeError, Reference, colon, simulate
from tests.common import ARM

T = colon(0.0, 0.02, 1.0)
X, Y = 0.6 * np.cos(T), 0.6 * np.sin(T)


def tables(h: float, t: np.ndarray = T) -> tuple[np.ndarray, np.ndarray]:
    """xstar and xstardot of the signal at ``t`` (the original's get_signals: forward differences over ``h``)."""
    own = Reference.from_samples(0.6 * np.cos(t), 0.6 * np.sin(t), h, tmin=float(t[0]), tmax=float(t[-1]))
    return np.column_stack((own.t, own.x, own.y)), np.column_stack((own.t, own.vx, own.vy))


def test_a_signal_at_its_own_step_is_from_samples_bit_for_bit() -> None:
    t = colon(-0.1, 0.001, 1.0)
    signal, speed = tables(0.001, t)
    read = Reference.from_workspace(signal, speed, 0.001)
    own = Reference.from_samples(signal[:, 1], signal[:, 2], 0.001, tmin=-0.1, tmax=1.0)
    for name in ("t", "x", "y", "vx", "vy"):
        assert np.array_equal(getattr(read, name), getattr(own, name)), name
    assert np.array_equal(simulate(ARM, read, 1.0).q1, simulate(ARM, own, 1.0).q1)


def test_a_coarser_signal_is_read_between_its_samples() -> None:
    signal, speed = tables(0.02)
    read = Reference.from_workspace(signal, speed, 0.01)
    assert len(read) == 101 and read.h == 0.01 and read.t[-1] == 1.0
    # At the signal's own times: its samples and their forward differences, as they are.
    assert np.array_equal(read.x[::2], signal[:, 1]) and np.array_equal(read.vx[::2], speed[:, 1])
    # At each midpoint: the mean of the neighbours, for x* and for ẋ* (not the forward difference of x*).
    np.testing.assert_allclose(read.x[1::2], (signal[:-1, 1] + signal[1:, 1]) / 2, rtol=0, atol=1e-16)
    np.testing.assert_allclose(read.vx[1::2], (speed[:-1, 1] + speed[1:, 1]) / 2, rtol=0, atol=1e-14)
    assert not np.allclose(read.vx[1:-1:2], np.diff(read.x)[1::2] / 0.01, rtol=0, atol=1e-6)


def test_the_speed_table_is_extrapolated_linearly_past_its_end() -> None:
    signal = [[0.0, 1.0, 0.0], [0.1, 1.1, 0.0], [0.2, 1.2, 0.0]]
    speed = [[0.0, 1.0, 0.0], [0.1, 2.0, 0.5]]  # a shorter table of its own: read past its last row
    read = Reference.from_workspace(signal, speed, 0.05)
    np.testing.assert_allclose(read.vx, [1.0, 1.5, 2.0, 2.5, 3.0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(read.vy, [0.0, 0.25, 0.5, 0.75, 1.0], rtol=0, atol=1e-12)


def test_the_given_feed_forward_is_what_the_speed_check_judges() -> None:
    signal, speed = tables(0.02)
    speed[10, 1] = 5.0  # over vmax at t = 0.2 s only in the table, not in the signal
    read = Reference.from_workspace(signal, speed, 0.01)
    violation = read.check(ARM, 1.0)
    assert violation is not None and violation.code == "MAX_SPEED_EXCEEDED_ERROR" and violation.t == pytest.approx(0.19)


def test_one_row_is_one_sample() -> None:
    read = Reference.from_workspace([[0.5, 0.6, 0.0]], [[0.5, 0.0, 0.0]], 0.01)
    assert (read.t.tolist(), read.vx.tolist()) == ([0.5], [0.0])


@pytest.mark.parametrize(
    ("signal", "speed", "error", "phrase"),
    [
        ([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0]], [[0.0, 0.0, 0.0]], ArgError, "times of xstar must increase"),
        ([[0.0, 1.0]], [[0.0, 0.0, 0.0]], InvalidInputSizeError, "shape \\(n, 3\\)"),
        ([[0.0, 1.0, 0.0]], [[0.0, np.nan, 0.0]], InfiniteSignalError, "xstardot column 1 is not finite"),
        ([[0.0, 1.0, 0.0]], "fast", ArgError, "xstardot must be numbers"),
    ],
)
def test_bad_tables_are_refused(signal: object, speed: object, error: type[Exception], phrase: str) -> None:
    with pytest.raises(error, match=phrase):
        Reference.from_workspace(signal, speed, 0.01)


def test_a_feed_forward_needs_one_finite_speed_per_sample() -> None:
    t, x = np.array([0.0, 0.1]), np.array([1.0, 1.1])
    assert Reference(t=t, x=x, y=0 * x, h=0.1, feed_forward=([3.0, 4.0], [0.0, 0.0])).vx.tolist() == [3.0, 4.0]
    with pytest.raises(InvalidInputSizeError, match="one speed per sample"):
        Reference(t=t, x=x, y=0 * x, h=0.1, feed_forward=([3.0], [0.0]))
    with pytest.raises(InfiniteSignalError, match="vx is not finite"):
        Reference(t=t, x=x, y=0 * x, h=0.1, feed_forward=([3.0, np.inf], [0.0, 0.0]))
    with pytest.raises(ArgError, match="two arrays"):
        Reference(t=t, x=x, y=0 * x, h=0.1, feed_forward=[1.0, 2.0, 3.0])  # type: ignore[arg-type]
