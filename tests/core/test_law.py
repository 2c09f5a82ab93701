"""The laws' specification (core/law.py) against closed forms, and the simulator's fast loops held to it."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import core.batch as batch_module
from core import Arm, LiveSimulator, Reference, RunStatus, SimulationError, simulate, simulate_batch
from core.errors import ArgError, SingularConfigurationError, UnstableIntegrationError
from core.kernel_path import KERNEL_VARIABLE
from core.law import (
    DampedLeastSquares,
    JacobianTranspose,
    ResolvedRate,
    arm_jacobian,
    arm_tip,
    command,
    euler_step,
    follow,
    parse_law,
    rk4_step,
)
from tests.common import ARM
from tests.core.helpers import HalfResolvedRate

angles = st.floats(-math.pi, math.pi, allow_nan=False)
# Poses whose |sin q2| is at least 1e-3: resolved rate is defined there and its rates stay below ~1e4 rad/s.
regular_q2 = st.one_of(st.floats(-math.pi + 1e-3, -1e-3), st.floats(1e-3, math.pi - 1e-3))
points = st.floats(-2.0, 2.0, allow_nan=False)
speeds = st.floats(-3.0, 3.0, allow_nan=False)
gains = st.floats(0.0, 100.0, allow_nan=False)


def inverse_by_hand(arm: Arm, q1: float, q2: float) -> np.ndarray:
    """J^-1 of the two-link arm written out: (1 / (l1 l2 sin q2)) [[l2 c12, l2 s12], [-(l1 c1 + l2 c12), -(l1 s1 + l2 s12)]]."""
    l1, l2 = arm.l1, arm.l2
    c1, s1, c12, s12 = math.cos(q1), math.sin(q1), math.cos(q1 + q2), math.sin(q1 + q2)
    return np.array([[l2 * c12, l2 * s12], [-(l1 * c1 + l2 * c12), -(l1 * s1 + l2 * s12)]]) / (l1 * l2 * math.sin(q2))


@settings(max_examples=200)
@given(angles, regular_q2, points, points, speeds, speeds, gains)
def test_resolved_rate_is_the_inverse_times_the_command(q1, q2, xr, yr, vx, vy, gain) -> None:
    """q̇ = J⁻¹ u written out by hand, so the tip moves exactly as commanded: J q̇ = u."""
    q, x_ref, v_ref = np.array([q1, q2]), np.array([xr, yr]), np.array([vx, vy])
    u = v_ref - gain * (np.array(ARM.forward(q1, q2)) - x_ref)
    rate = ResolvedRate().rate(ARM, q, x_ref, v_ref, gain)
    expected = inverse_by_hand(ARM, q1, q2) @ u
    assert np.allclose(rate, expected, rtol=1e-9, atol=1e-9 * (1e-9 + np.abs(expected).max()))
    # So the tip moves exactly as commanded: J qdot = u, and the error obeys δ' = -K δ.
    assert np.allclose(arm_jacobian(ARM, q) @ rate, u, rtol=1e-9, atol=1e-9 * (1.0 + np.abs(u).max()))


@pytest.mark.parametrize("q2", [0.0, math.pi, -math.pi, 1e-12])
def test_resolved_rate_is_undefined_and_nan_at_a_singular_pose(q2: float) -> None:
    q = np.array([0.3, q2])
    law = ResolvedRate()
    assert not law.defined_at(ARM, q)
    assert np.isnan(law.rate(ARM, q, np.array([1.0, 0.5]), np.array([0.1, 0.0]), 10.0)).all()


@settings(max_examples=200)
@given(angles, regular_q2, points, points, speeds, speeds, gains)
def test_damped_least_squares_without_damping_is_resolved_rate(q1, q2, xr, yr, vx, vy, gain) -> None:
    q, x_ref, v_ref = np.array([q1, q2]), np.array([xr, yr]), np.array([vx, vy])
    resolved = ResolvedRate().rate(ARM, q, x_ref, v_ref, gain)
    damped = DampedLeastSquares(0.0).rate(ARM, q, x_ref, v_ref, gain)
    assert np.allclose(damped, resolved, rtol=1e-7, atol=1e-7 * (1e-9 + np.abs(resolved).max()))


@settings(max_examples=200)
@given(angles, angles, points, points, speeds, speeds, gains, st.floats(1e-3, 1.0))
def test_damped_least_squares_minimises_and_stays_bounded(q1, q2, xr, yr, vx, vy, gain, damping) -> None:
    """The normal equations' solution, the minimiser of |J q̇ − u|² + λ²|q̇|², with |q̇| ≤ |u| / 2λ at every pose."""
    q, x_ref, v_ref = np.array([q1, q2]), np.array([xr, yr]), np.array([vx, vy])
    law = DampedLeastSquares(damping)
    assert law.defined_at(ARM, q)
    rate = law.rate(ARM, q, x_ref, v_ref, gain)
    jacobian, u = ARM.jacobian(q1, q2), command(ARM, q, x_ref, v_ref, gain)
    # The other way to write it: the minimiser of |J qdot - u|² + λ² |qdot|².
    normal = np.linalg.solve(jacobian.T @ jacobian + damping**2 * np.eye(2), jacobian.T @ u)
    # Both solve systems whose condition number grows as 1/λ²: the rounding allowed grows with it.
    assert np.allclose(rate, normal, rtol=0.0, atol=1e-12 * (1.0 + np.linalg.norm(u) / damping**2))
    # |J^T (J J^T + λ² I)^-1| <= 1 / (2 λ) at every pose, the singular ones included: bounded joint rates.
    assert np.linalg.norm(rate) <= np.linalg.norm(u) / (2.0 * damping) * (1 + 1e-9)


def test_damped_least_squares_goes_on_where_resolved_rate_stops() -> None:
    stretched = np.array([0.2, 0.0])
    u_ref = np.array([1.5, 0.4])
    assert np.isfinite(DampedLeastSquares(0.05).rate(ARM, stretched, u_ref, np.zeros(2), 10.0)).all()
    assert np.isnan(DampedLeastSquares(0.0).rate(ARM, stretched, u_ref, np.zeros(2), 10.0)).all()


@settings(max_examples=200)
@given(angles, angles, points, points, gains, st.floats(1e-3, 100.0))
def test_transpose_law_never_moves_the_tip_away_from_its_goal(q1, q2, xr, yr, gain, alpha) -> None:
    """Towards a fixed reference point the rate is α Jᵀ(−Kδ), and d/dt |δ|²/2 = −α K |Jᵀδ|² ≤ 0."""
    q, x_ref = np.array([q1, q2]), np.array([xr, yr])
    law = JacobianTranspose(alpha)
    rate = law.rate(ARM, q, x_ref, np.zeros(2), gain)
    error = arm_tip(ARM, q) - x_ref
    # Rounding is relative to the terms' size: α K |J| |δ| for the rate, α K |J|² |δ|² for the product below.
    size = alpha * gain * ARM.outer_radius * float(np.linalg.norm(error))
    assert np.allclose(rate, alpha * ARM.jacobian(q1, q2).T @ (-gain * error), rtol=0.0, atol=1e-12 * (1.0 + size))
    # d/dt |δ|²/2 = δ · J qdot = -α K |J^T δ|² <= 0.
    assert error @ (ARM.jacobian(q1, q2) @ rate) <= 1e-12 * (
        1.0 + size * ARM.outer_radius * float(np.linalg.norm(error))
    )


@pytest.mark.parametrize(
    ("text", "law"),
    [
        ("resolved-rate", ResolvedRate()),
        (" Resolved-Rate ", ResolvedRate()),
        ("dls:0.05", DampedLeastSquares(0.05)),
        ("dls:0", DampedLeastSquares(0.0)),
        ("transpose:20", JacobianTranspose(20.0)),
        (None, ResolvedRate()),
        (DampedLeastSquares(0.1), DampedLeastSquares(0.1)),
    ],
)
def test_a_law_read_from_its_text_is_written_back_the_same(text, law) -> None:
    assert parse_law(text) == law
    assert parse_law(parse_law(text).spec) == law


@pytest.mark.parametrize(
    ("text", "said"),
    [
        ("dls", "law must be one of resolved-rate, dls:λ, transpose:α"),
        ("dls:", "law must be one of"),
        ("newton", "found the text 'newton'"),
        ("resolved-rate:3", "law must be one of"),
        ("dls:abc", "the parameter of law 'dls' must be a number, found the text 'abc'"),
        ("dls:-1", "the damping λ must be at least 0 m, found -1"),
        ("dls:inf", "the damping λ must be a finite number, found inf"),
        ("transpose:0", "the transpose gain α must be greater than 0"),
        ("transpose:1e999", "the transpose gain α must be a finite number"),
        (3, "found 3"),
    ],
)
def test_a_law_that_cannot_be_read_is_arg_error_naming_it(text, said: str) -> None:
    with pytest.raises(ArgError) as raised:
        parse_law(text)
    assert said in str(raised.value)


def test_one_euler_step_is_the_rate_times_h() -> None:
    q, x_ref, v_ref = np.array([0.4, 1.2]), np.array([1.0, 0.6]), np.array([0.2, -0.1])
    for law in (ResolvedRate(), DampedLeastSquares(0.05), JacobianTranspose(5.0)):
        expected = q + 1e-3 * law.rate(ARM, q, x_ref, v_ref, 10.0)
        assert np.array_equal(euler_step(law, ARM, q, 1e-3, x_ref, v_ref, 10.0), expected)


def test_rk4_resolved_rate_decays_an_offset_as_e_to_the_minus_kt() -> None:
    # A fixed reference point and a start 5 cm off it: the continuous law makes δ(t) = δ0 e^(-K t) exactly.
    gain, h, target = 10.0, 1e-3, np.array([1.1, 0.5])
    offset = np.array([0.03, -0.04])
    q = np.array(ARM.inverse(*(target + offset)))
    for step in range(1, 501):
        q = rk4_step(ResolvedRate(), ARM, q, h, target, target, np.zeros(2), gain)
        if step % 100 == 0:
            expected = offset * math.exp(-gain * h * step)
            assert np.allclose(arm_tip(ARM, q) - target, expected, rtol=0.0, atol=1e-9)


def circle_reference(tmax: float = 0.6, h: float = 1e-3, centre_y: float = 0.01) -> Reference:
    return Reference.from_expression("0.7*cos(10*t)", f"0.7*sin(10*t)+{centre_y}", 0.0, tmax, h)


def specified_angles(law, reference: Reference, q_start, gain: float, solver: str, arm: Arm = ARM) -> np.ndarray:
    points = np.column_stack((reference.x, reference.y))
    velocities = np.column_stack((reference.vx, reference.vy))[: len(reference) - 1]
    return follow(law, arm, np.asarray(q_start, dtype=float), points, velocities, reference.h, gain, solver)


# The fast loops write J^-1 out by hand and group the arithmetic their own way, where the specification solves
# with LAPACK: the angles agree to rounding, accumulated over the run's steps (a few 1e-16 rad were seen).
ANGLE_BOUND = 1e-13


@pytest.mark.parametrize("solver", ["euler", "rk4"])
@pytest.mark.parametrize("start_offset", [None, (0.05, -0.03)])
def test_simulate_follows_the_specified_resolved_rate_law(solver: str, start_offset) -> None:
    reference = circle_reference()
    run = simulate(ARM, reference, 100.0, 10.0, solver, start_offset=start_offset)
    assert run.status is RunStatus.OK
    expected = specified_angles(ResolvedRate(), reference, (run.q1[0], run.q2[0]), 10.0, solver)
    assert expected.shape == (len(run), 2)
    assert np.abs(np.column_stack((run.q1, run.q2)) - expected).max() < ANGLE_BOUND


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_at_a_singular_pose_simulate_stops_where_the_law_does(solver: str) -> None:
    """The partial run's angles are the specified law's, up to the sample where it stops."""
    # Into the origin of an equal-link arm, and held there: folded flat (singular) in the middle of the run.
    equal_links = Arm(1.0, 1.0)
    inward = np.linspace(0.5, 1e-12, 100)
    reference = Reference.from_samples(np.r_[inward, np.full(50, 1e-12)], np.zeros(150), h=0.01)
    with pytest.raises(SingularConfigurationError) as raised:
        simulate(equal_links, reference, 100.0, 150.0, solver)
    run = raised.value.partial
    assert run is not None and 1 < len(run) < len(reference)
    expected = specified_angles(ResolvedRate(), reference, (run.q1[0], run.q2[0]), 150.0, solver, equal_links)
    assert expected.shape == (len(run), 2)
    assert np.abs(np.column_stack((run.q1, run.q2)) - expected).max() < ANGLE_BOUND


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_a_vectorised_batch_follows_the_specified_law(monkeypatch: pytest.MonkeyPatch, solver: str) -> None:
    monkeypatch.setattr(batch_module, "STEPPED_TOGETHER_FROM", dict.fromkeys(batch_module.STEPPED_TOGETHER_FROM, 1))
    monkeypatch.setenv(KERNEL_VARIABLE, "python")  # the vectorised loop is the Python path's
    reference = circle_reference(tmax=0.3)
    gains = [1.0, 10.0, 50.0]
    runs = simulate_batch(ARM, reference, 100.0, gains, solver, start_offset=(0.02, 0.01))
    for gain, run in zip(gains, runs, strict=True):
        assert run.status is RunStatus.OK
        expected = specified_angles(ResolvedRate(), reference, (run.q1[0], run.q2[0]), gain, solver)
        assert np.abs(np.column_stack((run.q1, run.q2)) - expected).max() < ANGLE_BOUND


LAWS = [DampedLeastSquares(0.05), DampedLeastSquares(0.0), JacobianTranspose(20.0)]


@pytest.mark.parametrize("law", LAWS, ids=lambda law: law.spec)
@pytest.mark.parametrize("solver", ["euler", "rk4"])
@pytest.mark.parametrize("start_offset", [None, (0.05, -0.03)])
def test_simulate_runs_every_law_as_the_specification_does(law, solver: str, start_offset) -> None:
    reference = circle_reference()
    run = simulate(ARM, reference, 100.0, 10.0, solver, start_offset=start_offset, law=law.spec)
    assert run.status is RunStatus.OK and run.law == law
    expected = specified_angles(law, reference, (run.q1[0], run.q2[0]), 10.0, solver)
    assert expected.shape == (len(run), 2)
    assert np.abs(np.column_stack((run.q1, run.q2)) - expected).max() < ANGLE_BOUND


def folded_into_the_origin() -> tuple[Arm, Reference]:
    """Into the origin of an equal-link arm, and held there: the arm folds flat, a singular pose, mid-run."""
    inward = np.linspace(0.5, 1e-12, 100)
    return Arm(1.0, 1.0), Reference.from_samples(np.r_[inward, np.full(50, 1e-12)], np.zeros(150), h=0.01)


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_at_a_singular_pose_resolved_rate_stops_and_dls_goes_on(solver: str) -> None:
    """Resolved rate raises SingularConfigurationError; damped least squares goes to the end, joint rates bounded."""
    arm, reference = folded_into_the_origin()
    with pytest.raises(SingularConfigurationError) as raised:
        simulate(arm, reference, 100.0, 150.0, solver)
    assert raised.value.partial is not None and raised.value.partial.law == ResolvedRate()
    damped = simulate(arm, reference, 100.0, 150.0, solver, law="dls:0.05")
    assert damped.status is RunStatus.OK and len(damped) == len(reference)
    # Bounded joint rates all the way: |qdot| <= |u| / (2 λ), here a few rad/s, where J^-1 grows without bound.
    rates = np.hypot(np.diff(damped.q1), np.diff(damped.q2)) / reference.h
    assert rates.max() < 50.0
    assert damped.max_error < 1e-3  # the error it trades for that stays small


def test_an_unstable_transpose_law_is_told_in_its_own_terms() -> None:
    """Beyond RK4's stability limit the message gives α K |J|² × h and says to lower α, the gain or h."""
    arm, reference = folded_into_the_origin()
    with pytest.raises(UnstableIntegrationError) as raised:
        simulate(arm, reference, 100.0, 150.0, "rk4", law="transpose:20")
    assert "the transpose law's α K |J|² × h = 150 is beyond RK4's stability limit" in raised.value.message
    assert "Lower α, the gain or h" in raised.value.message


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_a_batch_of_any_law_gives_the_runs_simulate_gives(monkeypatch: pytest.MonkeyPatch, solver: str) -> None:
    monkeypatch.setattr(batch_module, "STEPPED_TOGETHER_FROM", dict.fromkeys(batch_module.STEPPED_TOGETHER_FROM, 1))
    reference = circle_reference(tmax=0.2)
    gains = [1.0, 10.0, 50.0]
    runs = simulate_batch(ARM, reference, 100.0, gains, solver, start_offset=(0.02, 0.01), law="dls:0.05")
    for gain, run in zip(gains, runs, strict=True):
        alone = simulate(ARM, reference, 100.0, gain, solver, start_offset=(0.02, 0.01), law="dls:0.05")
        assert run.same_as(alone) and run.law == DampedLeastSquares(0.05)


def test_a_run_result_takes_a_law_as_text_and_refuses_bad_text() -> None:
    run = simulate(ARM, circle_reference(tmax=0.01), 100.0, law=JacobianTranspose(5.0))
    assert replace_law(run, "dls:0.1").law == DampedLeastSquares(0.1)
    with pytest.raises(ArgError, match="law must be one of"):
        replace_law(run, "newton")


def replace_law(run, law):
    return replace(run, law=law)


@pytest.mark.parametrize("law", ["transpose:1e300", "dls:1e-300"])
@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_overflowing_angles_end_the_run_keeping_finite_samples(law: str, solver: str) -> None:
    """A gain of 1e300 under any law ends in an error whose partial run holds finite samples only."""
    reference = circle_reference(tmax=0.05)
    try:
        run = simulate(ARM, reference, 100.0, 1e300, solver, start_offset=(0.1, 0.0), law=law)
    except (SingularConfigurationError, UnstableIntegrationError) as error:
        run = error.partial
    assert run is not None and run.failed and 1 <= len(run) < len(reference)
    assert all(np.isfinite(getattr(run, name)).all() for name in ("q1", "q2", "x", "y", "dx", "dy"))


def live_run(arm: Arm, reference: Reference, gain: float, solver: str, law, edge: str = "stop"):
    """A live run pushed the reference's samples one by one, to the end (or to its error's partial run)."""
    live = LiveSimulator(arm, vmax=100.0, h=reference.h, gain=gain, solver=solver, edge=edge, law=law)
    try:
        live.start(float(reference.t[0]), float(reference.x[0]), float(reference.y[0]))
        for t, x, y in zip(reference.t[1:], reference.x[1:], reference.y[1:], strict=True):
            live.push(float(t), float(x), float(y))
        return live.finish()
    except SimulationError as error:
        return error.partial


@pytest.mark.parametrize("law", [ResolvedRate(), *LAWS], ids=lambda law: law.spec)
@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_a_live_run_of_every_law_follows_the_specification(law, solver: str) -> None:
    reference = circle_reference(tmax=0.3)
    run = live_run(ARM, reference, 10.0, solver, law.spec)
    assert run.status is RunStatus.OK and run.law == law and len(run) == len(reference)
    # The live feed-forward is the cursor's forward difference, as the reference's (vmax is far above it).
    expected = specified_angles(law, reference, (run.q1[0], run.q2[0]), 10.0, solver)
    assert np.abs(np.column_stack((run.q1, run.q2)) - expected).max() < ANGLE_BOUND


@pytest.mark.parametrize("edge", ["stop", "follow"])
def test_live_at_a_singular_pose_resolved_rate_stops_dls_goes_on(edge: str) -> None:
    """Live, damped least squares runs to the end; resolved rate stops there under the stop edge policy."""
    arm, reference = folded_into_the_origin()
    stopped = live_run(arm, reference, 150.0, "rk4", "resolved-rate", edge)
    damped = live_run(arm, reference, 150.0, "rk4", "dls:0.05", edge)
    assert damped.status is RunStatus.OK and len(damped) == len(reference)
    if edge == "stop":
        assert stopped.status is RunStatus.SINGULAR_CONFIGURATION_ERROR and len(stopped) < len(reference)


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_a_callers_own_law_runs_by_the_specification_everywhere(solver: str) -> None:
    """A user-written Law runs as specified in simulate and a batch (bit for bit) and live (to rounding)."""
    law = HalfResolvedRate()
    reference = circle_reference(tmax=0.1)
    run = simulate(ARM, reference, 100.0, 10.0, solver, start_offset=(0.02, 0.0), law=law)
    assert run.status is RunStatus.OK and run.law is law and len(run) == len(reference)
    expected = specified_angles(law, reference, (run.q1[0], run.q2[0]), 10.0, solver)
    assert np.array_equal(np.column_stack((run.q1, run.q2)), expected)  # the very same computation
    # A live run's x* is the cursor path interpolated at t0 + k h: the reference's values to rounding.
    live = live_run(ARM, reference, 10.0, solver, law)
    from_start = specified_angles(law, reference, (live.q1[0], live.q2[0]), 10.0, solver)
    assert np.abs(np.column_stack((live.q1, live.q2)) - from_start).max() < ANGLE_BOUND
    (batched,) = simulate_batch(ARM, reference, 100.0, 10.0, solver, start_offset=(0.02, 0.0), law=law)
    assert batched.same_as(run)


def test_the_built_in_laws_are_exported_from_core() -> None:
    import core
    import core.law

    for name in ("Law", "ResolvedRate", "DampedLeastSquares", "JacobianTranspose", "parse_law"):
        assert getattr(core, name) is getattr(core.law, name) and name in core.__all__
    assert core.parse_law("dls:0.05") == core.DampedLeastSquares(damping=0.05)


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_the_edge_policy_off_the_edge_is_resolved_rate(solver: str) -> None:
    # edge="follow" steps resolved rate through the normal equations (J^T J + λ² I) q̇ = J^T u with λ = 0 away from
    # the edge: other arithmetic than J^-1 u, the same law, so the same angles within the stated bound.
    reference = circle_reference(tmax=0.3)
    run = live_run(ARM, reference, 10.0, solver, "resolved-rate", edge="follow")
    assert run.status is RunStatus.OK and len(run) == len(reference)
    assert np.abs(np.sin(run.q2)).min() > 0.1  # never near the edge: no damping anywhere
    expected = specified_angles(ResolvedRate(), reference, (run.q1[0], run.q2[0]), 10.0, solver)
    assert np.abs(np.column_stack((run.q1, run.q2)) - expected).max() < ANGLE_BOUND
