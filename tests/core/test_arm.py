"""Kinematics of core.Arm: hand-computed values, strict reachability, and properties checked by hypothesis."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core import ArgError, Arm, PointNotReachableError

FAST = settings(max_examples=200, deadline=None, database=None)


def test_forward_hand_computed() -> None:
    arm = Arm(1.0, 0.8)
    assert arm.forward(0.0, 0.0) == (1.8, 0.0)
    # q1 = 90°, q2 = -90°: link 1 points up to (0, 1), link 2 points along +x.
    x, y = arm.forward(math.pi / 2, -math.pi / 2)
    assert x == pytest.approx(0.8, abs=1e-15) and y == pytest.approx(1.0, abs=1e-15)
    # q1 = 0, q2 = 90°: elbow at (1, 0), tip 0.8 above it.
    x, y = arm.forward(0.0, math.pi / 2)
    assert x == pytest.approx(1.0, abs=1e-15) and y == pytest.approx(0.8, abs=1e-15)
    # Folded back: q2 = 180° puts the tip at l1 - l2 along link 1.
    x, y = arm.forward(math.pi / 2, math.pi)
    assert x == pytest.approx(0.0, abs=1e-15) and y == pytest.approx(0.2, abs=1e-15)


def test_forward_arrays_match_scalars() -> None:
    arm = Arm(1.0, 0.8)
    q1 = np.array([0.0, 0.3, -1.2, 2.5])
    q2 = np.array([0.0, -0.7, 1.1, 3.0])
    x, y = arm.forward(q1, q2)
    assert isinstance(x, np.ndarray) and x.shape == (4,)
    for k in range(4):
        xs, ys = arm.forward(float(q1[k]), float(q2[k]))
        assert x[k] == pytest.approx(xs, abs=1e-15) and y[k] == pytest.approx(ys, abs=1e-15)


def test_jacobian_hand_computed() -> None:
    arm = Arm(1.0, 0.8)
    np.testing.assert_allclose(arm.jacobian(0.0, 0.0), [[0.0, 0.0], [1.8, 0.8]], atol=1e-15)
    np.testing.assert_allclose(arm.jacobian(0.0, math.pi / 2), [[-0.8, -0.8], [1.0, 0.0]], atol=1e-15)
    np.testing.assert_allclose(arm.jacobian(math.pi / 2, -math.pi / 2), [[-1.0, 0.0], [0.8, 0.8]], atol=1e-15)
    # det J = l1 l2 sin q2.
    assert np.linalg.det(arm.jacobian(0.4, 1.1)) == pytest.approx(0.8 * math.sin(1.1), rel=1e-12)


def test_inverse_hand_computed_both_elbows() -> None:
    arm = Arm(1.0, 1.0)
    q1, q2 = arm.inverse(1.0, 1.0, elbow="up")
    assert (q1, q2) == pytest.approx((math.pi / 2, -math.pi / 2), abs=1e-12)
    q1, q2 = arm.inverse(1.0, 1.0, elbow="down")
    assert (q1, q2) == pytest.approx((0.0, math.pi / 2), abs=1e-12)
    # Report's arm, target (1, 0.8): "down" is q1 = 0, q2 = 90°; "up" mirrors it about the base-tip line.
    arm = Arm(1.0, 0.8)
    assert arm.inverse(1.0, 0.8, elbow="down") == pytest.approx((0.0, math.pi / 2), abs=1e-12)
    assert arm.inverse(1.0, 0.8, elbow="up") == pytest.approx((2 * math.atan2(0.8, 1.0), -math.pi / 2), abs=1e-12)


def test_inverse_default_is_the_original_branch() -> None:
    arm = Arm(1.0, 0.8)
    q1, q2 = arm.inverse(1.2, 0.0)
    assert q2 < 0.0
    elbow_x, elbow_y = arm.elbow_position(q1)
    assert elbow_y > 0.0  # target on +x: the elbow lies above the base-tip line


def test_reachable_is_strict() -> None:
    arm = Arm(1.0, 0.5)
    assert arm.reachable(1.0, 0.0)
    assert arm.reachable(0.0, -1.4999)
    assert arm.reachable(0.5001, 0.0)
    assert not arm.reachable(1.5, 0.0)  # outer circle
    assert not arm.reachable(0.0, 0.5)  # inner circle
    assert not arm.reachable(0.0, 0.0)
    assert not arm.reachable(3.0, 0.0)
    assert not arm.reachable(math.nan, 0.0)
    assert not arm.reachable(math.inf, 0.0)
    np.testing.assert_array_equal(
        arm.reachable_mask(np.array([1.0, 1.5, 0.5, 0.2]), np.zeros(4)), [True, False, False, False]
    )


def test_inverse_unreachable_raises_point_not_reachable() -> None:
    arm = Arm(1.0, 0.8)
    for x, y in ((1.8, 0.0), (2.5, 1.0), (0.0, 0.1), (0.0, 0.0)):
        with pytest.raises(PointNotReachableError, match="outside the reachable ring 0.20 < r < 1.80"):
            arm.inverse(x, y)


@pytest.mark.parametrize(
    "l1, l2", [(0.0, 1.0), (1.0, -0.5), (math.nan, 1.0), (1.0, math.inf), ("long", 1.0), (None, 1.0)]
)
def test_bad_lengths_are_arg_error(l1: object, l2: object) -> None:
    with pytest.raises(ArgError):
        Arm(l1, l2)  # type: ignore[arg-type]


def test_bad_elbow_and_point_are_arg_error() -> None:
    arm = Arm(1.0, 0.8)
    with pytest.raises(ArgError, match="elbow"):
        arm.inverse(1.0, 0.0, elbow="left")  # type: ignore[arg-type]
    with pytest.raises(ArgError):
        arm.inverse("one", 0.0)  # type: ignore[arg-type]


def test_arm_is_immutable() -> None:
    arm = Arm(1.0, 0.8)
    with pytest.raises(dataclasses.FrozenInstanceError):
        arm.l1 = 2.0  # type: ignore[misc]


def test_conditioning() -> None:
    arm = Arm(1.0, 0.8)
    assert arm.conditioning(math.pi / 2) == 1.0
    assert arm.conditioning(0.0) == 0.0
    assert arm.conditioning(-math.pi / 6) == pytest.approx(0.5)
    np.testing.assert_allclose(arm.conditioning(np.array([0.0, -math.pi / 2])), [0.0, 1.0], atol=1e-15)
    assert arm.describe_ring() == "0.20 < r < 1.80"


lengths = st.floats(min_value=0.1, max_value=2.0)
fractions = st.floats(min_value=1e-4, max_value=1.0 - 1e-4)
angles = st.floats(min_value=-math.pi, max_value=math.pi)


@FAST
@given(l1=lengths, l2=lengths, fraction=fractions, theta=angles, elbow=st.sampled_from(["up", "down"]))
def test_inverse_then_forward_returns_the_point(
    l1: float, l2: float, fraction: float, theta: float, elbow: str
) -> None:
    arm = Arm(l1, l2)
    r = arm.inner_radius + fraction * (arm.outer_radius - arm.inner_radius)
    x, y = r * math.cos(theta), r * math.sin(theta)
    q1, q2 = arm.inverse(x, y, elbow=elbow)
    assert (q2 <= 0.0) if elbow == "up" else (q2 >= 0.0)
    assert -math.pi < q1 <= math.pi  # as the original's atan2, wherever the target is
    x_back, y_back = arm.forward(q1, q2)
    assert math.hypot(x_back - x, y_back - y) <= 1e-12 * arm.outer_radius * 10


@FAST
@given(l1=lengths, l2=lengths, q1=angles, q2=angles)
def test_jacobian_matches_central_differences(l1: float, l2: float, q1: float, q2: float) -> None:
    arm = Arm(l1, l2)
    eps = 1e-6
    numeric = np.empty((2, 2))
    for column, (d1, d2) in enumerate(((eps, 0.0), (0.0, eps))):
        plus = np.array(arm.forward(q1 + d1, q2 + d2))
        minus = np.array(arm.forward(q1 - d1, q2 - d2))
        numeric[:, column] = (plus - minus) / (2 * eps)
    np.testing.assert_allclose(arm.jacobian(q1, q2), numeric, atol=1e-8)


@pytest.mark.parametrize(
    ("y", "elbow", "q1_expected"), [(0.05, "up", -2.461091666693819), (-0.05, "down", 2.461091666693819)]
)
def test_a_target_left_of_the_base_starts_within_pi_not_2_pi_off(y: float, elbow: str, q1_expected: float) -> None:
    # Left of the base, the difference of the two atan2 passes ±pi (twolink 0.1 gave ±3.822).
    arm = Arm(1.0, 0.8)
    q1, q2 = arm.inverse(-1.2, y, elbow=elbow)
    assert q1 == pytest.approx(q1_expected, abs=1e-12)
    # Independently: the law of cosines for q2, then the angle of the elbow point for q1.
    c2 = (1.2**2 + y**2 - 1.0 - 0.8**2) / (2 * 1.0 * 0.8)
    assert abs(q2) == pytest.approx(math.acos(c2), abs=1e-12)
    elbow_x, elbow_y = math.cos(q1), math.sin(q1)
    assert math.hypot(-1.2 - elbow_x, y - elbow_y) == pytest.approx(0.8, abs=1e-12)
    assert arm.forward(q1, q2) == pytest.approx((-1.2, y), abs=1e-12)


# Regressions found by the fuzz tests (tests/fuzz): each was a traceback, not a documented error.
@pytest.mark.parametrize(
    "call",
    [
        lambda arm: arm.forward([[1.0, 2.0], 3.0], 0.0),  # ragged lists: ValueError from numpy
        lambda arm: arm.forward(np.zeros(2), np.zeros(3)),  # shapes that do not broadcast
        lambda arm: arm.elbow_position([1.0, None, "a"]),
        lambda arm: arm.conditioning(np.array([1j])),  # ComplexWarning, the imaginary part dropped
        lambda arm: arm.conditioning(math.inf),  # math domain error
        lambda arm: arm.conditioning("x"),
        lambda arm: arm.reachable(b"", 0.0),  # TypeError
        lambda arm: arm.reachable_mask("rk4", 1.0),
    ],
)
def test_kinematics_refuse_what_is_not_numbers_as_arg_error(call: Callable[[Arm], object]) -> None:
    with pytest.raises(ArgError):
        call(Arm(1.0, 0.8))


def test_angles_whose_sum_overflows_still_give_a_pose() -> None:
    arm = Arm(1.0, 0.8)
    huge = 1.7976931348623157e308  # q1 + q2 is inf: math.cos raised "math domain error"
    x, y = arm.forward(huge, huge)
    assert math.isfinite(x) and math.isfinite(y) and math.hypot(x, y) <= 1.8 + 1e-12
    assert np.all(np.isfinite(arm.jacobian(huge, huge)))
    xs, ys = arm.forward(np.array([huge]), np.array([huge]))
    assert (xs[0], ys[0]) == (x, y)


def test_points_beyond_the_floats_are_silently_unreachable() -> None:
    arm = Arm(1.0, 0.8)
    # np.hypot overflowed with a RuntimeWarning.
    assert not arm.reachable_mask(np.array([1.7e308]), np.array([1.7e308]))[0]
    assert not arm.reachable(1.7e308, 1.7e308)
