"""core.envelope: the ideal decay |δ0|·e^(−K(t−t0)) of a run started off its path, against the closed form and runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from core import Reference, RunResult, simulate
from core.envelope import CURVE_POINTS, ON_PATH_TOLERANCE, envelope_at, envelope_curve, ideal_envelope, starts_off_path
from tests.common import ARM

CIRCLE = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 1.5, 0.001)


def test_the_envelope_is_the_closed_form_from_the_first_sample() -> None:
    t = np.array([2.0, 2.5, 3.0, 4.0])
    run = RunResult(t=t, q1=t, q2=t, x=t, y=t, dx=np.array([0.3, 9, 9, 9]), dy=np.array([-0.4, 9, 9, 9]))
    np.testing.assert_array_equal(ideal_envelope(run, 2.0), 0.5 * np.exp(-2.0 * (t - 2.0)))
    assert ideal_envelope(run, 2.0)[2] == pytest.approx(0.5 * math.exp(-2.0), rel=1e-15)
    np.testing.assert_array_equal(envelope_at(t, 2.0, 0.5, 2.0), ideal_envelope(run, 2.0))
    empty = RunResult(t=[], q1=[], q2=[], x=[], y=[], dx=[], dy=[])
    assert ideal_envelope(empty, 2.0).size == 0


def test_on_the_path_means_within_rounding() -> None:
    assert not starts_off_path(0.0, 0.0) and not starts_off_path(ON_PATH_TOLERANCE, 0.0)
    assert starts_off_path(0.0, 2 * ON_PATH_TOLERANCE)
    assert not starts_off_path(*(lambda r: (r.dx[0], r.dy[0]))(simulate(ARM, CIRCLE, 1.0)))


@pytest.mark.parametrize("gain", [2.0, 5.0, 20.0])
def test_rk4_follows_the_envelope_and_coarse_euler_parts_from_it(gain: float) -> None:
    """RK4 within 1e-9 of |δ0|; Euler at K·h = 0.2 visibly parts from it."""
    rk4 = simulate(ARM, CIRCLE, 1.0, gain, "rk4", start_offset=(0.05, -0.03))
    envelope = ideal_envelope(rk4, gain)
    assert envelope[0] == pytest.approx(math.hypot(0.05, 0.03), abs=1e-15)
    assert np.max(np.abs(rk4.error_norm - envelope)) < 1e-9 * envelope[0]
    # Euler at K·h = 0.2 (its error per step O(h²) as well): the measured |δ| visibly parts from the envelope.
    coarse = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 1.5, 0.2 / gain)
    euler = simulate(ARM, coarse, 1.0, gain, "euler", start_offset=(0.05, -0.03))
    ideal = ideal_envelope(euler, gain)
    assert ideal[0] == envelope[0] and abs(euler.error_norm[5] - ideal[5]) > 0.05 * ideal[5]


def test_the_curve_to_draw_spans_the_run_in_a_few_hundred_points() -> None:
    """CURVE_POINTS points of the closed form, and one for a run of one sample."""
    t, values = envelope_curve(0.5, 3.5, 0.2, 4.0)
    assert len(t) == CURVE_POINTS and (t[0], t[-1]) == (0.5, 3.5)
    np.testing.assert_allclose(values, 0.2 * np.exp(-4.0 * (t - 0.5)), rtol=1e-15)
    assert envelope_curve(1.0, 1.0, 0.2, 4.0)[1].tolist() == [0.2]  # a run of one sample
