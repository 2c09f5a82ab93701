"""Unstable integration: the limits against closed forms, UNSTABLE_INTEGRATION_ERROR with the partial run, no false alarm."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.model.parameters import PRESETS, Preset
from core import (
    Arm,
    LiveSimulator,
    Reference,
    RunStatus,
    SingularConfigurationError,
    UnstableIntegrationError,
    simulate,
)
from core.simulator import DIVERGED_SHARE, STABILITY_LIMITS, growth_per_step, stability_problem
from tests.common import ARM


@pytest.fixture(scope="module")
def example_1() -> Reference:
    return Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1, 0.001)


def rk4_growth(z: float) -> float:
    """RK4 on δ' = -Kδ multiplies δ by the degree-4 Taylor polynomial of exp(-z), z = K·h."""
    return abs(sum((-z) ** k / math.factorial(k) for k in range(5)))


def test_the_limits_are_where_one_step_stops_shrinking_the_error() -> None:
    # Euler: |1 - z| = 1 at z = 2. RK4: the real root of |P4(-z)| = 1 (P4(-z) = 1 at z = 0 only).
    assert growth_per_step("euler", 2.0, 1.0) == pytest.approx(1.0, abs=1e-15)
    root = STABILITY_LIMITS["rk4"]
    assert rk4_growth(root) == pytest.approx(1.0, abs=1e-12)
    assert rk4_growth(root - 1e-6) < 1.0 < rk4_growth(root + 1e-6)
    for z in np.linspace(0.01, 5.0, 500):
        assert growth_per_step("rk4", float(z), 1.0) == pytest.approx(rk4_growth(float(z)), rel=1e-12)
        assert growth_per_step("euler", float(z), 1.0) == pytest.approx(abs(1.0 - z), rel=1e-12)


def test_euler_at_k_5000_ends_unstable_with_its_partial_run(example_1: Reference) -> None:
    """Example 1, Euler, K = 5000 (K·h = 5): the run used to scribble over the ring and say ``ok``."""
    with pytest.raises(UnstableIntegrationError) as caught:
        simulate(ARM, example_1, vmax=1.0, gain=5000.0, solver="euler")
    partial = caught.value.partial
    assert partial is not None
    assert partial.status == RunStatus.UNSTABLE_INTEGRATION_ERROR
    assert 1 < len(partial) < len(example_1)
    assert np.all(np.isfinite(partial.columns()))
    # It stops at the first sample past the threshold, which the error grows to geometrically (×4 a step).
    errors = np.hypot(partial.dx, partial.dy)
    threshold = DIVERGED_SHARE * ARM.outer_radius
    assert errors[-1] > threshold
    assert np.all(errors[:-1] <= threshold)
    assert "stability limit" in caught.value.message and "5" in caught.value.message


@pytest.mark.parametrize(("solver", "gain"), [("euler", 1999.0), ("euler", 1500.0), ("rk4", 2785.0)])
def test_just_under_the_limit_the_run_is_ok_and_converges(example_1: Reference, solver: str, gain: float) -> None:
    """Euler with K·h = 1.999 oscillates (1 - K·h = -0.999) but shrinks: it stays allowed."""
    assert stability_problem(solver, gain, 0.001) is None
    result = simulate(ARM, example_1, vmax=1.0, gain=gain, solver=solver)
    assert result.ok and len(result) == len(example_1)
    # Near the limit an error shrinks slowly (RK4 at 2.785: by 0.03% a step), yet it never grows.
    assert result.max_error < DIVERGED_SHARE * ARM.outer_radius


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_just_over_the_limit_the_run_ends_unstable(example_1: Reference, solver: str) -> None:
    gain = STABILITY_LIMITS[solver] * 1000.0 * 1.01
    assert stability_problem(solver, gain, 0.001) is not None
    with pytest.raises(UnstableIntegrationError) as caught:
        simulate(ARM, example_1, vmax=1.0, gain=gain, solver=solver)
    assert caught.value.partial is not None and len(caught.value.partial) > 1


@pytest.mark.parametrize("solver", ["euler", "rk4"])
@pytest.mark.parametrize("preset", PRESETS, ids=lambda preset: preset.key)
def test_no_preset_raises_the_alarm_at_its_defaults(preset: Preset, solver: str) -> None:
    reference = Reference.from_expression(preset.x_expr, preset.y_expr, preset.tmin, preset.tmax, preset.h)
    arm = Arm(preset.l1 or 1.0, preset.l2 or 0.8)
    try:
        result = simulate(arm, reference, vmax=preset.vmax or 1.0, gain=10.0, solver=solver)
    except SingularConfigurationError as error:  # the folded-pose preset's lesson: resolved rate stops at the fold
        assert preset.key == "folded"
        result = error.partial
    assert result.status != RunStatus.UNSTABLE_INTEGRATION_ERROR


def test_a_saturated_live_run_far_behind_is_not_called_unstable() -> None:
    """A jump far beyond vmax: |δ| stays above the threshold for a long time, but K·h is inside the limit."""
    live = LiveSimulator(ARM, vmax=0.2, h=0.001, gain=10.0)
    live.start(0.0, 1.0, 0.0)
    live.push(0.01, 0.2, 1.0)  # ~1.3 m away at once: the tip needs seconds at 0.2 m/s
    live.push(2.0, 0.2, 1.0)
    live.advance_to(2.0)
    result = live.finish()
    assert result.ok
    assert np.hypot(result.dx, result.dy).max() > 100 * DIVERGED_SHARE * ARM.outer_radius


def test_a_live_run_beyond_the_limit_ends_unstable_and_finite() -> None:
    """The error carries its partial run, and the finished run is UNSTABLE_INTEGRATION_ERROR with finite samples."""
    live = LiveSimulator(ARM, vmax=1.0, h=0.001, gain=5000.0, solver="euler")
    live.start(0.0, 1.0, 0.0)
    live.push(0.5, 1.1, 0.1)
    with pytest.raises(UnstableIntegrationError) as caught:
        live.advance_to(0.5)
    assert caught.value.partial is not None and len(caught.value.partial) > 1
    result = live.finish()
    assert result.status == RunStatus.UNSTABLE_INTEGRATION_ERROR
    assert np.all(np.isfinite(result.columns()))
