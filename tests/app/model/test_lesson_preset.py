"""The preset "Through the folded pose": with its very formulas and parameters, the three laws teach what the guide says.

Run by core alone (no window): resolved rate stops at the fold, damped least squares turns the corner with an
error bump and bounded joint rates, the transpose law lags the whole way.
"""

from __future__ import annotations

import numpy as np
import pytest

from app.model.parameters import PRESETS_BY_KEY, Parameters, with_preset
from core import Arm, Reference, RunStatus, SingularConfigurationError, simulate
from core.law import DampedLeastSquares, JacobianTranspose, ResolvedRate

PRESET = PRESETS_BY_KEY["folded"]


def lesson_run(law):
    """The preset's run under ``law``, as the window makes it (the panel's values after choosing the preset)."""
    parameters = with_preset(Parameters(), PRESET)
    reference = Reference.from_expression(
        parameters.x_expr, parameters.y_expr, parameters.tmin, parameters.tmax, parameters.h
    )
    arm = Arm(parameters.l1, parameters.l2)
    return reference, simulate(arm, reference, parameters.vmax, parameters.gain, parameters.solver, law=law)


def joint_rates(run) -> np.ndarray:
    return np.hypot(np.diff(run.q1), np.diff(run.q2)) / run.h


def test_the_preset_passes_a_hair_from_the_folded_pose() -> None:
    parameters = with_preset(Parameters(law=PRESET.law), PRESET)
    assert (parameters.l1, parameters.l2, parameters.gain, parameters.solver) == (1.0, 1.0, 10.0, "rk4")
    assert parameters.law.every_law() == (ResolvedRate(), DampedLeastSquares(0.05), JacobianTranspose(20.0))
    reference, _ = lesson_run("dls:0.05")
    closest = np.hypot(reference.x, reference.y).min()
    assert 0.0 < closest <= 1e-11  # inside the ring 0 < r < 2, where |sin q2| = r: below resolved rate's 1e-9


def test_resolved_rate_stops_at_the_fold() -> None:
    with pytest.raises(SingularConfigurationError) as raised:
        lesson_run(ResolvedRate())
    stopped = raised.value.partial
    assert stopped is not None and stopped.law == ResolvedRate()
    assert stopped.status is RunStatus.SINGULAR_CONFIGURATION_ERROR
    assert stopped.t[-1] == pytest.approx(0.999)  # the step into the corner, at t = 1 s
    assert stopped.max_error < 1e-12  # exact tracking up to there


def test_dls_turns_the_corner_with_bounded_joint_rates() -> None:
    reference, run = lesson_run(DampedLeastSquares(0.05))
    assert run.status is RunStatus.OK and len(run) == len(reference)
    error = np.hypot(run.dx, run.dy)
    before, corner, after = error[run.t < 0.95], error[(run.t > 1.0) & (run.t < 1.5)], error[run.t > 1.9]
    assert before.max() < 1e-3 and after.max() < 1e-3  # it tracks almost as resolved rate does
    assert 0.05 < corner.max() < 0.15  # the bump: the arm swings round the base instead of jumping
    rates = joint_rates(run)
    assert rates.max() < 13.0  # bounded where J⁻¹ has no bound (|q̇| ≤ |u| / 2λ)
    assert rates.max() > 5.0  # and the swing is seen in the joint-rate plot


def test_the_transpose_law_lags_the_whole_way() -> None:
    reference, run = lesson_run(JacobianTranspose(20.0))
    _, damped = lesson_run(DampedLeastSquares(0.05))
    assert run.status is RunStatus.OK and len(run) == len(reference)
    error = np.hypot(run.dx, run.dy)
    damped_error = np.hypot(damped.dx, damped.dy)
    # Once the lag has built up from the start on the path, on both legs (at the corner the path turns towards it).
    legs = ((run.t > 0.2) & (run.t < 0.95)) | (run.t > 1.1)
    assert error[legs].min() > 0.05
    # Where damped least squares tracks (before the corner and once past its bump) the transpose law is far behind.
    tracking = ((run.t > 0.2) & (run.t < 0.95)) | (run.t > 1.7)
    assert np.all(error[tracking] > 50 * damped_error[tracking])
    assert np.hypot(run.dx[-1], run.dy[-1]) > 0.03  # still behind at the end
