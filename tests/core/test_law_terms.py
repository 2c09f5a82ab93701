"""The law's terms at a sample: closed forms of the manipulability ellipse, −Kδ, and the feed-forward the simulator used."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from core import ArgError, Arm, EdgePolicy, LiveSimulator, Reference, RunResult, Simulator, simulate
from core.law import DampedLeastSquares, JacobianTranspose, ResolvedRate
from core.law_terms import MAX_ELLIPSE_POINTS, latest_law_terms, law_terms, law_terms_at
from core.live import edge_rate, nearest_reachable
from core.reference import forward_difference

GOLDEN = (1.0 + math.sqrt(5.0)) / 2.0
CIRCLE = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 1.0, 0.001)


def test_equal_links_at_a_right_angle_give_golden_ratio_axes():
    """With equal links l at q2 = 90°, the semi-axes are l φ and l / φ, the major along (1, −1/φ)."""
    # J = l [[-1, -1], [1, 0]] at q1 = 0: J Jᵀ = l² [[2, -1], [-1, 1]], eigenvalues l² (3 ± √5) / 2.
    length = 0.7
    terms = law_terms(Arm(length, length), 0.0, math.pi / 2, 0.0, 0.0, 0.0, 0.0, gain=1.0)
    assert terms.semi_axes == pytest.approx((length * GOLDEN, length / GOLDEN), rel=1e-12)
    # The major axis is the eigenvector (1, 1 - λ/l² + 1) = (1, -1/φ), normalised.
    expected = np.array([1.0, -1.0 / GOLDEN]) / math.hypot(1.0, 1.0 / GOLDEN)
    assert terms.major_axis == pytest.approx(tuple(expected), abs=1e-12)
    assert terms.minor_axis == pytest.approx((-expected[1], expected[0]), abs=1e-12)


@given(
    l1=st.floats(0.1, 3.0),
    l2=st.floats(0.1, 3.0),
    q1=st.floats(-math.pi, math.pi),
    q2=st.floats(-math.pi, math.pi),
)
def test_the_semi_axes_are_the_singular_values_of_the_jacobian(l1, l2, q1, q2):
    """Their product is |det J|, their squares add to the trace of J Jᵀ, and the axes are orthonormal."""
    terms = law_terms(Arm(l1, l2), q1, q2, 0.0, 0.0, 0.0, 0.0, gain=1.0)
    major, minor = terms.semi_axes
    assert major >= minor >= 0.0
    assert major * minor == pytest.approx(l1 * l2 * abs(math.sin(q2)), abs=1e-12 * (l1 + l2) ** 2)
    trace = l1**2 + 2 * l2**2 + 2 * l1 * l2 * math.cos(q2)
    assert major**2 + minor**2 == pytest.approx(trace, rel=1e-12, abs=1e-12)
    assert math.hypot(*terms.major_axis) == pytest.approx(1.0)
    assert np.dot(terms.major_axis, terms.minor_axis) == pytest.approx(0.0, abs=1e-12)


def test_the_ellipse_is_where_unit_joint_speeds_take_the_tip():
    """Every drawn point is J q̇ × seconds for some |q̇| = 1 rad/s; its widest and narrowest are the semi-axes."""
    arm, q1, q2, seconds = Arm(1.0, 0.8), 0.3, 1.1, 0.2
    terms = law_terms(arm, q1, q2, 0.5, 0.5, 0.0, 0.0, gain=10.0)
    xs, ys = terms.ellipse(seconds)
    assert (xs[0], ys[0]) == pytest.approx((xs[-1], ys[-1]))  # closed
    jacobian = arm.jacobian(q1, q2)
    inverse_form = np.linalg.inv(jacobian @ jacobian.T)
    offsets = np.stack((xs - terms.tip[0], ys - terms.tip[1]))
    # Every drawn point is at "distance" seconds in the metric of (J Jᵀ)⁻¹ ...
    np.testing.assert_allclose(np.einsum("in,ij,jn->n", offsets, inverse_form, offsets), seconds**2, rtol=1e-12)
    # ... and so is every tip velocity J q̇ with |q̇| = 1 rad/s, over the same seconds.
    angle = np.linspace(0.0, 2 * math.pi, 50)
    images = seconds * jacobian @ np.stack((np.cos(angle), np.sin(angle)))
    np.testing.assert_allclose(np.einsum("in,ij,jn->n", images, inverse_form, images), seconds**2, rtol=1e-12)
    # The widest and the narrowest are the semi-axes.
    radius = np.hypot(*offsets)
    assert radius.max() == pytest.approx(seconds * terms.semi_axes[0], rel=1e-3)
    assert radius.min() == pytest.approx(seconds * terms.semi_axes[1], rel=1e-3)


@pytest.mark.parametrize("q2", [0.0, math.pi])
def test_the_ellipse_of_a_straight_or_folded_arm_is_a_segment(q2):
    """At a singular pose the minor semi-axis is 0 and the ellipse lies along the normal to the arm."""
    l1, l2, q1 = 1.0, 0.8, 0.4
    terms = law_terms(Arm(l1, l2), q1, q2, 0.0, 0.0, 0.0, 0.0, gain=1.0)
    assert terms.semi_axes[1] == pytest.approx(0.0, abs=1e-15)
    assert terms.semi_axes[0] == pytest.approx(math.sqrt(l1**2 + 2 * l2**2 + 2 * l1 * l2 * math.cos(q2)))
    # Both columns of J are along the normal to the arm: the only direction the tip can move.
    normal = (-math.sin(q1), math.cos(q1))
    assert abs(np.dot(terms.major_axis, normal)) == pytest.approx(1.0)
    xs, ys = terms.ellipse(0.5)
    along_the_arm = (xs - terms.tip[0]) * math.cos(q1) + (ys - terms.tip[1]) * math.sin(q1)
    assert np.max(np.abs(along_the_arm)) < 1e-12
    assert np.max(np.hypot(xs - terms.tip[0], ys - terms.tip[1])) == pytest.approx(0.5 * terms.semi_axes[0])


def test_the_correction_is_minus_k_times_the_error():
    """The correction is −Kδ, the feed-forward is the given speed, and the command is their sum."""
    arm, q1, q2, gain = Arm(1.0, 0.8), 0.2, -1.3, 7.5
    x, y = arm.forward(q1, q2)
    terms = law_terms(arm, q1, q2, x - 0.03, y + 0.01, 0.4, -0.25, gain)
    assert terms.tip == (x, y)
    assert terms.feed_forward == (0.4, -0.25)
    assert terms.correction == pytest.approx((-gain * 0.03, gain * 0.01), rel=1e-12)
    assert terms.command == pytest.approx((0.4 - gain * 0.03, -0.25 + gain * 0.01))


def test_a_finished_run_feeds_forward_the_speed_of_its_reference():
    """The forward difference of the run's x_ref: the simulator's reference speed, to rounding."""
    result = simulate(Arm(1.0, 0.8), CIRCLE, vmax=1.0, gain=5.0, start_offset=(0.05, -0.02))
    vx, vy = forward_difference(result.x_ref, result.h), forward_difference(result.y_ref, result.h)
    for j in (0, 1, 500, len(result) - 2, len(result) - 1):
        terms = law_terms_at(result, j)
        assert terms.feed_forward == (vx[j], vy[j])
        # The speed the simulator fed (its reference's), to the rounding of x − dx.
        assert terms.feed_forward == pytest.approx((CIRCLE.vx[j], CIRCLE.vy[j]), abs=1e-9)
        assert terms.correction == (-5.0 * result.dx[j], -5.0 * result.dy[j])
        assert terms.tip == (result.x[j], result.y[j])
    assert law_terms_at(result, -1) == law_terms_at(result, len(result) - 1)


def test_an_offsets_correction_dies_out_as_e_to_the_minus_kt():
    """|correction| is K |δ0| e^(−Kt), and the feed-forward is the line's speed."""
    # A straight line at constant speed: its forward difference is exact, so δ(t) = δ0 e^(-Kt).
    line = Reference.from_expression("0.5 + 0.2*t", "0.3 + 0*t", 0.0, 1.0, 0.001)
    result = simulate(Arm(1.0, 0.8), line, vmax=1.0, gain=5.0, start_offset=(0.05, -0.02))
    for j in (0, 200, 1000):
        terms = law_terms_at(result, j)
        expected = 5.0 * math.hypot(0.05, 0.02) * math.exp(-5.0 * result.t[j])
        assert math.hypot(*terms.correction) == pytest.approx(expected, rel=1e-6)
        assert terms.feed_forward == pytest.approx((0.2, 0.0), abs=1e-9)


def test_while_a_run_goes_its_latest_terms_are_the_finished_runs():
    """While an offline run goes, its latest terms are the finished run's at that sample."""
    simulator = Simulator(Arm(1.0, 0.8), CIRCLE, vmax=1.0, gain=5.0, start_offset=(0.05, 0.0))
    seen = []
    for _ in range(4):
        simulator.advance(137)
        seen.append((len(simulator) - 1, latest_law_terms(simulator)))
    result = simulator.run()
    for j, terms in seen:
        finished = law_terms_at(result, j)
        assert terms.feed_forward == pytest.approx(finished.feed_forward, abs=1e-9)
        assert terms.correction == finished.correction
        assert terms.semi_axes == finished.semi_axes


def _live_run(edge: EdgePolicy, path: list[tuple[float, float]]) -> tuple[LiveSimulator, RunResult]:
    simulator = LiveSimulator(Arm(1.0, 0.8), vmax=0.5, h=0.001, gain=10.0, edge=edge)
    simulator.start(0.0, *path[0])
    for k, point in enumerate(path[1:], start=1):
        simulator.push(0.01 * k, *point)
        simulator.advance_to(0.01 * k)
    return simulator, simulator.result()


def test_live_runs_feed_forward_the_cursor_speed_clipped_to_vmax():
    # 2 m/s in x, 0.2 m/s in y: x is clipped to vmax = 0.5, y is not.
    path = [(0.6 + 0.02 * k, 0.2 + 0.002 * k) for k in range(20)]
    simulator, result = _live_run(EdgePolicy.STOP, path)
    vx, vy = forward_difference(result.x_ref, result.h), forward_difference(result.y_ref, result.h)
    for j in (0, 50, len(result) - 2, len(result) - 1):
        terms = law_terms_at(result, j)
        assert terms.feed_forward == (float(np.clip(vx[j], -0.5, 0.5)), float(np.clip(vy[j], -0.5, 0.5)))
        assert terms.correction == (-10.0 * result.dx[j], -10.0 * result.dy[j])
    assert law_terms_at(result, 50).feed_forward == pytest.approx((0.5, 0.2))
    # The latest step's terms, while it goes, are the finished run's at its last sample.
    assert latest_law_terms(simulator) == law_terms_at(result, -1)


def test_following_the_edge_corrects_towards_the_nearest_point():
    """A live run following the edge corrects towards the nearest reachable point, feeding nothing forward there."""
    arm = Arm(1.0, 0.8)
    path = [(1.5 + 0.03 * k, 0.0) for k in range(20)]  # out through the outer circle at r = 1.8
    simulator, result = _live_run(EdgePolicy.FOLLOW, path)
    j = len(result) - 1
    assert math.hypot(result.x_ref[j], result.y_ref[j]) > arm.outer_radius
    goal_x, goal_y = nearest_reachable(arm, result.x_ref, result.y_ref)
    terms = law_terms_at(result, j)
    assert terms.correction == pytest.approx((-10.0 * (result.x[j] - goal_x[j]), -10.0 * (result.y[j] - goal_y[j])))
    # The goal stays on the ring while the cursor goes on: nothing is fed forward there.
    assert terms.feed_forward == pytest.approx((0.0, 0.0), abs=1e-9)
    assert latest_law_terms(simulator) == terms


def test_a_run_of_one_sample_feeds_forward_nothing():
    single = Reference.from_samples([0.5], [0.5], h=0.01)
    result = simulate(Arm(1.0, 0.8), single, vmax=1.0)
    assert len(result) == 1
    assert law_terms_at(result, 0).feed_forward == (0.0, 0.0)


def test_bad_runs_and_indices_say_what_is_wrong():
    result = simulate(Arm(1.0, 0.8), CIRCLE, vmax=1.0)
    with pytest.raises(ArgError, match=r"index must be a sample of the run, -1001 to 1000, found 1001"):
        law_terms_at(result, len(result))
    with pytest.raises(ArgError, match="index must be a whole number"):
        law_terms_at(result, 1.5)
    from_csv = RunResult.from_columns([result.t, result.q1, result.q2, result.x, result.y, result.dx, result.dy])
    with pytest.raises(ArgError, match="a results CSV keeps the samples only"):
        law_terms_at(from_csv, 0)
    with pytest.raises(ArgError, match="no samples"):
        law_terms_at(RunResult.empty(l1=1.0, l2=0.8, gain=10.0, h=0.001), 0)
    with pytest.raises(ArgError, match="gain must be"):
        law_terms(Arm(1.0, 0.8), 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, gain=-1.0)
    with pytest.raises(ArgError, match="needs a Simulator or a LiveSimulator"):
        latest_law_terms(result)  # type: ignore[arg-type]
    assert latest_law_terms(LiveSimulator(Arm(1.0, 0.8), vmax=1.0, h=0.001)) is None


@pytest.mark.parametrize(
    ("parameters", "message"),
    [
        ({"l1": "abc"}, "l1 must be a number, found the text 'abc'"),  # was TypeError in law_terms_at
        ({"l1": 10**400}, "l1 is too large to be a number"),  # was OverflowError
        ({"vmax": "x"}, "vmax must be a number"),  # was TypeError in the live clip
        ({"h": -0.001}, "h must be greater than 0 s"),
        ({"l2": 1e9}, "l2 must be at most 1e+06 m"),
        ({"gain": None}, "gain must be a number, found null"),
    ],
)
def test_a_run_takes_only_the_parameters_the_simulator_takes(parameters: dict[str, object], message: str) -> None:
    settings: dict[str, object] = {"l1": 1.0, "l2": 0.8, "vmax": 1.0, "h": 0.001, "gain": 10.0}
    settings.update(parameters)
    with pytest.raises(ArgError) as caught:
        RunResult.from_columns([np.zeros(2)] * 7, mode="ONLINE", **settings)
    assert message in caught.value.message


def test_a_live_run_without_its_vmax_has_no_law_terms() -> None:
    run = RunResult.from_columns([np.ones(2)] * 7, mode="ONLINE", l1=1.0, l2=0.8, h=0.001, gain=10.0)
    with pytest.raises(ArgError, match="and vmax, and this run does not record them all"):
        law_terms_at(run, 0)


@pytest.mark.parametrize("points", [10**12, 10**400, MAX_ELLIPSE_POINTS + 1])
def test_an_ellipse_of_too_many_points_is_refused_at_once(points: int) -> None:
    """More than MAX_ELLIPSE_POINTS is an ArgError, not an attempt to allocate terabytes."""
    terms = law_terms(Arm(1.0, 0.8), 0.0, 1.0, 1.0, 0.5, 0.0, 0.0, gain=1.0)
    with pytest.raises(ArgError, match=f"points must be at most {MAX_ELLIPSE_POINTS:,}"):
        terms.ellipse(0.2, points)  # 10**12 tried to allocate 7.28 TiB, 10**400 raised ValueError
    assert len(terms.ellipse(0.2, MAX_ELLIPSE_POINTS)[0]) == MAX_ELLIPSE_POINTS


def test_the_tip_velocity_is_each_laws_closed_form():
    arm, q1, q2 = Arm(1.0, 0.8), 0.3, 0.05  # stretched almost straight: J Jᵀ has one small singular value
    jacobian = arm.jacobian(q1, q2)
    form = jacobian @ jacobian.T
    terms = law_terms(arm, q1, q2, 1.7, 0.6, 0.2, -0.4, gain=10.0)
    command = np.array(terms.command)
    assert terms.law == ResolvedRate()
    assert np.allclose(terms.tip_velocity, command, rtol=1e-9, atol=1e-12)  # J J⁻¹ u = u: it tracks exactly
    damped = law_terms(arm, q1, q2, 1.7, 0.6, 0.2, -0.4, gain=10.0, law="dls:0.05")
    expected = form @ np.linalg.solve(form + 0.05**2 * np.eye(2), command)
    assert np.allclose(damped.tip_velocity, expected, rtol=1e-12) and damped.law == DampedLeastSquares(0.05)
    assert math.hypot(*damped.tip_velocity) < math.hypot(*command)  # the near-singular direction is given up
    transpose = law_terms(arm, q1, q2, 1.7, 0.6, 0.2, -0.4, gain=10.0, law=JacobianTranspose(2.0))
    assert np.allclose(transpose.tip_velocity, 2.0 * form @ command, rtol=1e-12)


def test_at_a_singular_pose_only_dls_has_a_tip_velocity():
    arm = Arm(1.0, 0.8)
    assert all(math.isnan(c) for c in law_terms(arm, 0.3, 0.0, 1.7, 0.6, 0.1, 0.0, gain=10.0).tip_velocity)
    assert all(math.isfinite(c) for c in law_terms(arm, 0.3, 0.0, 1.7, 0.6, 0.1, 0.0, 10.0, "dls:0.05").tip_velocity)


def test_a_runs_terms_use_its_own_law_and_edge_step():
    run = simulate(Arm(1.0, 0.8), CIRCLE, 1.0, law="transpose:5")
    terms = law_terms_at(run, 200)
    expected = law_terms(
        Arm(1.0, 0.8), run.q1[200], run.q2[200], *terms_goal(terms), *terms.feed_forward, 10.0, "transpose:5"
    )
    assert terms.law == JacobianTranspose(5.0)
    assert terms.tip_velocity == pytest.approx(expected.tip_velocity, rel=1e-12)
    live = LiveSimulator(Arm(1.0, 0.8), vmax=1.0, h=0.001, edge=EdgePolicy.FOLLOW)
    live.start(0.0, 1.7, 0.0)
    for k in range(1, 200):
        live.push(0.001 * k, 1.7 + 0.002 * k, 0.0)  # out past the ring's edge at 1.8 m: the arm stretches along it
    stretched = latest_law_terms(live)
    assert stretched is not None and stretched.law == ResolvedRate()
    # As the run stepped: resolved rate with the edge policy's damping (core.live.edge_rate), not J⁻¹.
    last = live.rows(len(live) - 1, len(live))[0]
    rate = edge_rate(live.arm, live.gain)(last[1], last[2], *terms_goal(stretched), *stretched.feed_forward)
    expected = live.arm.jacobian(last[1], last[2]) @ np.array(rate)
    assert stretched.tip_velocity == pytest.approx(tuple(expected), rel=1e-12, abs=1e-15)


def terms_goal(terms) -> tuple[float, float]:
    """The point the law steered to: the tip less δ (the correction is −K δ)."""
    return terms.tip[0] + terms.correction[0] / 10.0, terms.tip[1] + terms.correction[1] / 10.0
