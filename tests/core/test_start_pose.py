"""Starting off the path (``start_offset``, ``start_q``): δ0 is the offset, then δ dies out as the law says.

The law makes the error obey δ' = −K δ. RK4 follows the continuous solution |δ0| e^(−K t);
forward Euler is the discrete law, δ_n = δ0 (1 − K h)^n up to the curvature of the kinematics
(a second-order term in the step Δq, so its share shrinks with |δ0|).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from core import (
    COLUMNS,
    ArgError,
    FirstPointNotReachableError,
    LiveSimulator,
    Reference,
    RunResult,
    Simulator,
    SingularConfigurationError,
    StartPose,
    simulate,
)
from tests.common import ARM

H = 1e-3
VMAX = 100.0  # far above every speed here: no speed limit ever applies
OFFSET = 0.05
#: RK4 against |δ0| e^(−K t) over the whole run; measured worst 2.9e-8, at t = 1 s on the line with K = 10,
#: where |δ| is down to e^(−10) |δ0| = 2.3e-6 m and the difference 6.6e-14 m (the first half: 6.1e-10).
RK4_TOLERANCE = 1e-7
#: Euler against δ0 (1 − K h)^n with |δ0| = 0.05 m; measured worst 1.7e-4 (the kinematics' curvature).
EULER_TOLERANCE = 1e-3


def constant_reference() -> Reference:
    """x* = (0.6, 0.5) for one second."""
    return Reference.from_expression("0.6 + 0*t", "0.5 + 0*t", 0.0, 1.0, H)


def line_reference() -> Reference:
    """A straight line at 0.22 m/s for one second."""
    return Reference.from_expression("0.6 + 0.1*t", "0.5 - 0.2*t", 0.0, 1.0, H)


def directions(count: int = 8) -> list[tuple[float, float]]:
    """Offsets of |δ0| = 0.05 m all around."""
    return [
        (OFFSET * math.cos(a), OFFSET * math.sin(a)) for a in np.linspace(0.0, 2.0 * math.pi, count, endpoint=False)
    ]


def relative_error(measured: np.ndarray, ideal: np.ndarray) -> float:
    """The worst of |measured − ideal| / ideal."""
    return float(np.max(np.abs(measured - ideal) / ideal))


def rk4_worst(reference: Reference, gain: float) -> float:
    """Worst relative error of |δ| against |δ0| e^(−K t) over :func:`directions`."""
    worst = 0.0
    for offset in directions():
        run = simulate(ARM, reference, VMAX, gain, "rk4", start_offset=offset)
        assert run.ok and len(run) == len(reference)
        ideal = math.hypot(*offset) * np.exp(-gain * (run.t - run.t[0]))
        worst = max(worst, relative_error(run.error_norm, ideal))
    return worst


# --------------------------------------------------------------------------- closed forms
@pytest.mark.parametrize("reference", [constant_reference(), line_reference()], ids=["constant", "line"])
@pytest.mark.parametrize("gain", [5.0, 10.0])
def test_rk4_error_follows_the_exponential(reference: Reference, gain: float) -> None:
    assert rk4_worst(reference, gain) < RK4_TOLERANCE


def test_rk4_error_keeps_its_direction_and_more_gain_is_faster() -> None:
    offset = (0.03, -0.04)
    slow = simulate(ARM, line_reference(), VMAX, 5.0, start_offset=offset)
    fast = simulate(ARM, line_reference(), VMAX, 20.0, start_offset=offset)
    # δ' = −K δ scales the vector: its direction stays that of the offset.
    np.testing.assert_allclose(slow.dx * offset[1] - slow.dy * offset[0], 0.0, atol=1e-12)
    half_way = len(slow) // 2
    assert fast.error_norm[half_way] < slow.error_norm[half_way] * math.exp(-7.0)


@pytest.mark.parametrize("offset", directions())
def test_euler_error_is_the_discrete_law(offset: tuple[float, float]) -> None:
    gain = 10.0
    run = simulate(ARM, constant_reference(), VMAX, gain, "euler", start_offset=offset)
    factor = (1.0 - gain * H) ** np.arange(len(run))
    assert relative_error(run.error_norm, math.hypot(*offset) * factor) < EULER_TOLERANCE
    np.testing.assert_allclose(run.dx, offset[0] * factor, rtol=0, atol=EULER_TOLERANCE * OFFSET)
    np.testing.assert_allclose(run.dy, offset[1] * factor, rtol=0, atol=EULER_TOLERANCE * OFFSET)


def test_euler_leaves_the_discrete_law_only_by_the_curvature() -> None:
    # The departure is second order in the joint step, so ten times smaller an offset, ten times smaller a share.
    gain = 10.0
    shares = []
    for scale in (1.0, 0.1):
        offset = (0.0, OFFSET * scale)
        run = simulate(ARM, constant_reference(), VMAX, gain, "euler", start_offset=offset)
        shares.append(relative_error(run.error_norm, offset[1] * (1.0 - gain * H) ** np.arange(len(run))))
    assert shares[1] < shares[0] / 5.0


# --------------------------------------------------------------------------- the first sample
def test_the_first_sample_has_the_offset_as_its_error() -> None:
    run = simulate(ARM, line_reference(), VMAX, start_offset=(0.05, -0.02))
    assert run.dx[0] == pytest.approx(0.05, abs=1e-12) and run.dy[0] == pytest.approx(-0.02, abs=1e-12)
    assert (run.x_ref[0], run.y_ref[0]) == pytest.approx((0.6, 0.5), abs=1e-12)
    q1, q2 = ARM.inverse(0.65, 0.48, "up")
    assert (run.q1[0], run.q2[0]) == (q1, q2)


def test_start_q_gives_the_error_of_its_forward_kinematics() -> None:
    q = (0.2, -1.9)
    run = simulate(ARM, line_reference(), VMAX, start_q=q)
    x, y = ARM.forward(*q)
    assert (run.q1[0], run.q2[0]) == q
    # The run computes its tips with numpy, forward() with math: the same to the last bit or two.
    assert (run.dx[0], run.dy[0]) == pytest.approx((x - 0.6, y - 0.5), rel=0, abs=1e-15)
    assert (run.x_ref[0], run.y_ref[0]) == pytest.approx((0.6, 0.5), rel=0, abs=1e-15)
    assert run.ok and run.error_norm[-1] < 1e-4 * run.error_norm[0]


def test_start_q_decays_as_the_exponential_too() -> None:
    q1, q2 = ARM.inverse(0.6, 0.5, "down")
    run = simulate(ARM, constant_reference(), VMAX, 10.0, start_q=(q1 + 0.03, q2 - 0.02))
    ideal = run.error_norm[0] * np.exp(-10.0 * run.t)
    assert relative_error(run.error_norm, ideal) < RK4_TOLERANCE


def test_the_elbow_choice_applies_to_the_offset_start() -> None:
    up = simulate(ARM, constant_reference(), VMAX, start_offset=(0.05, 0.0), elbow="up")
    down = simulate(ARM, constant_reference(), VMAX, start_offset=(0.05, 0.0), elbow="down")
    assert up.q2[0] < 0.0 < down.q2[0]
    assert up.dx[0] == pytest.approx(down.dx[0], abs=1e-12)


def test_a_zero_offset_is_the_default_run_bit_for_bit() -> None:
    default = simulate(ARM, line_reference(), VMAX)
    zero = simulate(ARM, line_reference(), VMAX, start_offset=(0.0, 0.0))
    assert_identical(zero, default)


def test_the_simulator_in_pieces_gives_the_same_run() -> None:
    whole = Simulator(ARM, line_reference(), VMAX, start_offset=(0.02, 0.03)).run()
    pieces = Simulator(ARM, line_reference(), VMAX, start_offset=(0.02, 0.03))
    assert pieces.start_pose == StartPose(offset=(0.02, 0.03))
    while not pieces.finished:
        pieces.advance(97)
    assert_identical(pieces.result(), whole)


def assert_identical(run: RunResult, other: RunResult) -> None:
    """The seven columns bit for bit and the status."""
    assert run.same_as(other)
    for name in COLUMNS:
        assert getattr(run, name).tobytes() == getattr(other, name).tobytes(), name


# --------------------------------------------------------------------------- refused starts
def test_both_keywords_are_an_arg_error() -> None:
    with pytest.raises(ArgError, match="start_offset or start_q, not both"):
        simulate(ARM, line_reference(), VMAX, start_offset=(0.01, 0.0), start_q=(0.1, -1.0))
    with pytest.raises(ArgError, match="not both"):
        LiveSimulator(ARM, VMAX, H, start_offset=(0.01, 0.0), start_q=(0.1, -1.0))


@pytest.mark.parametrize(
    ("keywords", "message"),
    [
        ({"start_offset": (math.nan, 0.0)}, "start_offset dx0 must be a finite number, found nan"),
        ({"start_offset": (0.0, math.inf)}, "start_offset dy0 must be a finite number, found inf"),
        ({"start_q": (-math.inf, 1.0)}, "start_q q1 must be a finite number, found -inf"),
        ({"start_q": (0.1, "1")}, "start_q q2 must be a number, found the text '1'"),
        ({"start_q": (0.1, True)}, "start_q q2 must be a number, found true"),
        ({"start_offset": (0.1,)}, r"start_offset must be a pair of numbers \(dx0, dy0\)"),
        ({"start_offset": 0.1}, "start_offset must be a pair of numbers"),
        ({"start_q": np.zeros((2, 1))}, "start_q must be a pair of numbers"),
    ],
)
def test_bad_numbers_are_an_arg_error(keywords: dict[str, object], message: str) -> None:
    with pytest.raises(ArgError, match=message):
        Simulator(ARM, line_reference(), VMAX, **keywords)  # type: ignore[arg-type]
    with pytest.raises(ArgError, match=message):
        LiveSimulator(ARM, VMAX, H, **keywords)  # type: ignore[arg-type]


def test_a_vector_and_a_list_are_pairs_too() -> None:
    assert StartPose.of(start_q=np.array([0.1, -1.0])) == StartPose.of(start_q=[0.1, -1]) == StartPose(q=(0.1, -1.0))
    assert StartPose.of() is None
    with pytest.raises(ArgError, match="exactly one"):
        StartPose()


def test_an_offset_start_outside_the_ring_is_not_reachable() -> None:
    """FIRST_POINT_NOT_REACHABLE_ERROR naming the start point, with an empty partial run."""
    with pytest.raises(
        FirstPointNotReachableError, match=r"start point \(1.6, 1.3\).*outside the reachable ring"
    ) as caught:
        simulate(ARM, line_reference(), VMAX, start_offset=(1.0, 0.8))
    partial = caught.value.partial
    assert partial is not None and len(partial) == 0 and partial.status == "FIRST_POINT_NOT_REACHABLE_ERROR"


def test_an_unreachable_first_point_comes_before_the_start_pose() -> None:
    reference = Reference.from_samples([2.0, 2.0], [0.0, 0.0], h=0.1)
    with pytest.raises(FirstPointNotReachableError, match="First point"):
        simulate(ARM, reference, VMAX, start_q=(0.1, -1.0))


@pytest.mark.parametrize(
    "keywords",
    [
        {"start_q": (0.3, 0.0)},  # stretched: the outer circle
        {"start_q": (0.3, math.pi)},  # folded flat: the inner circle
        {"start_q": (0.3, 2.0 * math.pi + 1e-12)},
        # 0.25 - 0.05 is 0.2, just inside the inner circle 0.19999999999999996 in floating point: q2 = -pi there.
        {"start_offset": (-0.05, 0.0)},
    ],
)
def test_a_singular_start_pose_is_singular_configuration(keywords: dict[str, tuple[float, float]]) -> None:
    reference = Reference.from_samples([0.25, 0.3, 0.35], [0.0, 0.0, 0.0], h=0.1)
    with pytest.raises(SingularConfigurationError, match="start pose.*is singular") as caught:
        simulate(ARM, reference, VMAX, **keywords)  # type: ignore[arg-type]
    partial = caught.value.partial
    assert partial is not None and len(partial) == 1 and partial.status == "SINGULAR_CONFIGURATION_ERROR"
    assert np.isfinite(partial.columns()).all()


# --------------------------------------------------------------------------- live runs
def live_run(gain: float = 10.0, duration: float = 1.0, **keywords: object) -> RunResult:
    """A cursor held at (0.6, 0.5) for ``duration`` seconds, pushed every frame."""
    live = LiveSimulator(ARM, VMAX, H, gain, **keywords)  # type: ignore[arg-type]
    live.start(0.0, 0.6, 0.5)
    for frame in range(1, int(round(duration * 60.0)) + 1):
        live.push(frame / 60.0, 0.6, 0.5)
        live.advance_to(frame / 60.0)
    return live.finish()


def test_a_live_run_from_an_offset_follows_the_exponential() -> None:
    run = live_run(start_offset=(0.03, 0.04))
    assert run.ok and len(run) == 1001
    assert (run.dx[0], run.dy[0]) == pytest.approx((0.03, 0.04), abs=1e-12)
    ideal = OFFSET * np.exp(-10.0 * (run.t - run.t[0]))
    assert relative_error(run.error_norm, ideal) < RK4_TOLERANCE


def test_a_live_run_from_joint_angles() -> None:
    q = (0.5, -1.5)
    run = live_run(start_q=q)
    x, y = ARM.forward(*q)
    assert (run.q1[0], run.q2[0]) == q and (run.dx[0], run.dy[0]) == (x - 0.6, y - 0.5)
    assert run.error_norm[-1] < 1e-4 * run.error_norm[0]


def test_a_live_start_off_the_ring_or_singular_is_refused() -> None:
    live = LiveSimulator(ARM, VMAX, H, start_offset=(1.5, 0.0))
    with pytest.raises(FirstPointNotReachableError, match="start point") as caught:
        live.start(0.0, 0.6, 0.5)
    assert caught.value.partial is not None and len(caught.value.partial) == 0 and not live.started
    live = LiveSimulator(ARM, VMAX, H, start_q=(0.3, 0.0))
    with pytest.raises(SingularConfigurationError, match="start pose") as singular:
        live.start(0.0, 0.6, 0.5)
    partial = singular.value.partial
    assert partial is not None and len(partial) == 1 and partial.status == "SINGULAR_CONFIGURATION_ERROR"
    assert live.finish().status == "SINGULAR_CONFIGURATION_ERROR"
