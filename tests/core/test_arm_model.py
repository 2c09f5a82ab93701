"""The arm protocol (core/arm_model.py): core.Arm implements it, and the laws run any arm that does."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import core
import core.law
from core import ArgError, Arm, ArmModel
from core.law import DampedLeastSquares, JacobianTranspose, ResolvedRate, euler_step
from tests.common import ARM

FAST = settings(max_examples=200, deadline=None, database=None)
lengths = st.floats(min_value=0.1, max_value=2.0)
angles = st.floats(min_value=-math.pi, max_value=math.pi)
MEMBERS = ("joints", "forward", "jacobian", "inverse", "reachable", "conditioning", "joint_positions")


class HandArm:
    """A two-link arm written from scratch for these tests, with its own link lengths: not core.Arm."""

    def __init__(self, l1: float, l2: float) -> None:
        self.l1, self.l2 = l1, l2

    @property
    def joints(self) -> int:
        return 2

    def forward(self, q1, q2):
        x = self.l1 * np.cos(q1) + self.l2 * np.cos(np.add(q1, q2))
        y = self.l1 * np.sin(q1) + self.l2 * np.sin(np.add(q1, q2))
        return (float(x), float(y)) if np.ndim(x) == 0 else (x, y)

    def jacobian(self, q1, q2):
        s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
        return np.array(
            [[-self.l1 * s1 - self.l2 * s12, -self.l2 * s12], [self.l1 * c1 + self.l2 * c12, self.l2 * c12]]
        )

    def inverse(self, x, y, elbow="up"):
        # The law of cosines for the elbow, then the base angle less the elbow's offset from the base-tip line.
        q2 = math.acos((x * x + y * y - self.l1**2 - self.l2**2) / (2 * self.l1 * self.l2))
        q2 = -q2 if elbow == "up" else q2
        q1 = math.atan2(y, x) - math.atan2(self.l2 * math.sin(q2), self.l1 + self.l2 * math.cos(q2))
        return math.remainder(q1, math.tau), q2

    def reachable(self, x, y):
        return abs(self.l1 - self.l2) < math.hypot(x, y) < self.l1 + self.l2

    def conditioning(self, q2):
        return abs(math.sin(q2)) if np.ndim(q2) == 0 else np.abs(np.sin(q2))

    def joint_positions(self, q1, q2):
        q1, q2 = np.broadcast_arrays(np.asarray(q1, dtype=float), np.asarray(q2, dtype=float))
        elbow = np.stack([self.l1 * np.cos(q1), self.l1 * np.sin(q1)], axis=-1)
        tip = elbow + np.stack([self.l2 * np.cos(q1 + q2), self.l2 * np.sin(q1 + q2)], axis=-1)
        return np.stack([np.zeros_like(tip), elbow, tip], axis=-2)


# Link 2 longer than link 1 and both unlike ARM's (1.0, 0.8): a law that read any arm but the one given fails below.
HAND = HandArm(0.5, 1.5)


def test_the_two_link_arm_is_an_arm_model_with_two_joints() -> None:
    assert isinstance(ARM, ArmModel)
    assert ARM.joints == 2
    assert len(ARM.joint_positions(0.3, 0.4)) == ARM.joints + 1


def test_one_arm_protocol_the_laws_take_and_core_exports() -> None:
    assert core.law.ArmModel is ArmModel is core.arm_model.ArmModel
    assert "ArmModel" in core.__all__


@pytest.mark.parametrize("missing", MEMBERS)
def test_an_object_missing_a_member_is_not_an_arm(missing: str) -> None:
    members = {name: value for name, value in vars(HandArm).items() if name in MEMBERS and name != missing}
    assert len(members) == len(MEMBERS) - 1
    assert not isinstance(type("Partial", (), members)(), ArmModel)


def test_joint_positions_hand_computed() -> None:
    # q1 = 90°, q2 = -90°: the elbow straight above the base, link 2 along +x.
    np.testing.assert_allclose(ARM.joint_positions(math.pi / 2, -math.pi / 2), [[0, 0], [0, 1], [0.8, 1]], atol=1e-15)
    # Folded back: the tip l1 - l2 along link 1.
    np.testing.assert_allclose(ARM.joint_positions(0.0, math.pi), [[0, 0], [1, 0], [0.2, 0]], atol=1e-15)


@FAST
@given(l1=lengths, l2=lengths, q1=angles, q2=angles)
def test_one_pose_is_the_base_the_elbow_and_the_tip(l1, l2, q1, q2) -> None:
    arm = Arm(l1, l2)
    positions = arm.joint_positions(q1, q2)
    assert positions.shape == (3, 2) and positions.dtype == np.float64
    assert positions[0].tolist() == [0.0, 0.0]
    assert tuple(positions[1]) == arm.elbow_position(q1)
    assert tuple(positions[2]) == arm.forward(q1, q2)
    assert math.hypot(*positions[1]) == pytest.approx(l1, rel=1e-12)
    assert math.hypot(*(positions[2] - positions[1])) == pytest.approx(l2, rel=1e-12)


@FAST
@given(l1=lengths, l2=lengths, q=st.lists(st.tuples(angles, angles), min_size=1, max_size=20))
def test_n_poses_are_n_polylines_of_forward_and_elbow(l1, l2, q) -> None:
    arm = Arm(l1, l2)
    q1, q2 = np.array([pose[0] for pose in q]), np.array([pose[1] for pose in q])
    positions = arm.joint_positions(q1, q2)
    assert positions.shape == (len(q), 3, 2)
    np.testing.assert_array_equal(positions[:, 0], np.zeros((len(q), 2)))
    np.testing.assert_array_equal(positions[:, 1], np.column_stack(arm.elbow_position(q1)))
    np.testing.assert_array_equal(positions[:, 2], np.column_stack(arm.forward(q1, q2)))
    np.testing.assert_allclose(np.linalg.norm(positions[:, 1], axis=1), l1, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(positions[:, 2] - positions[:, 1], axis=1), l2, rtol=1e-12)
    for k in range(len(q)):  # the array path and the scalar path draw the same arm
        np.testing.assert_allclose(positions[k], arm.joint_positions(float(q1[k]), float(q2[k])), rtol=0, atol=1e-15)


def test_joint_positions_broadcast_as_forward_does() -> None:
    q2 = np.array([0.1, 0.2, 0.3])
    assert ARM.joint_positions(0.5, q2).shape == (3, 3, 2)
    np.testing.assert_array_equal(ARM.joint_positions(0.5, q2)[:, 1], np.tile(ARM.elbow_position(0.5), (3, 1)))
    assert ARM.joint_positions(np.zeros((2, 4)), np.zeros(4)).shape == (2, 4, 3, 2)


@pytest.mark.parametrize(
    ("q1", "q2"),
    [
        ("a", 0.0),
        ("1.0", 0.0),
        (0.0, None),
        (math.inf, 0.0),
        (0.0, math.nan),
        (np.zeros(2), np.zeros(3)),
        ([1.0, None], 0.0),
    ],
)
def test_joint_positions_refuse_bad_angles_as_arg_error(q1: object, q2: object) -> None:
    with pytest.raises(ArgError):
        ARM.joint_positions(q1, q2)  # type: ignore[arg-type]


def test_an_arm_from_scratch_agrees_with_core_arm() -> None:
    assert isinstance(HAND, ArmModel)
    same = Arm(HAND.l1, HAND.l2)
    for q1, q2 in ((0.0, math.pi / 2), (0.7, -1.9), (-2.5, 0.3)):
        assert HAND.forward(q1, q2) == pytest.approx(same.forward(q1, q2), abs=1e-15)
        np.testing.assert_allclose(HAND.jacobian(q1, q2), same.jacobian(q1, q2), atol=1e-15)
        np.testing.assert_allclose(HAND.joint_positions(q1, q2), same.joint_positions(q1, q2), atol=1e-15)
        assert HAND.conditioning(q2) == pytest.approx(same.conditioning(q2), abs=1e-15)
    for x, y in ((1.2, 0.4), (-1.5, -0.2), (0.1, 1.8)):
        assert HAND.reachable(x, y) and same.reachable(x, y)
        for elbow in ("up", "down"):
            assert HAND.inverse(x, y, elbow) == pytest.approx(same.inverse(x, y, elbow), abs=1e-9)
    assert not HAND.reachable(0.5, 0.0) and not same.reachable(0.5, 0.0)  # inside the inner circle, r < 1


# At q = (0, 90°) the arm's J = [[-l2, -l2], [l1, 0]], so J^-1 u = (u_y / l1, -u_x / l2 - u_y / l1).
RIGHT_ANGLE = np.array([0.0, math.pi / 2])


@pytest.mark.parametrize(("error", "v_ref"), [((0.0, 0.0), (-0.8, 0.3)), ((0.02, -0.01), (0.0, 0.0))])
def test_resolved_rate_of_an_arm_from_scratch_is_closed_form(error, v_ref) -> None:
    gain = 10.0
    x_ref = np.array(HAND.forward(*RIGHT_ANGLE)) - np.array(error)
    u = np.array(v_ref) - gain * np.array(error)
    expected = [u[1] / HAND.l1, -u[0] / HAND.l2 - u[1] / HAND.l1]
    rate = ResolvedRate().rate(HAND, RIGHT_ANGLE, x_ref, np.array(v_ref), gain)
    np.testing.assert_allclose(rate, expected, rtol=1e-12, atol=1e-15)
    stepped = euler_step(ResolvedRate(), HAND, RIGHT_ANGLE, 1e-3, x_ref, np.array(v_ref), gain)
    np.testing.assert_allclose(stepped, RIGHT_ANGLE + 1e-3 * np.array(expected), rtol=1e-15, atol=1e-15)


def test_other_laws_of_an_arm_from_scratch_are_closed_forms() -> None:
    l1, l2 = HAND.l1, HAND.l2
    stretched, u = np.array([0.0, 0.0]), np.array([0.0, 0.6])
    # Resolved rate stops where this arm is stretched out, as it does for core.Arm.
    assert not ResolvedRate().defined_at(HAND, stretched)
    assert np.isnan(ResolvedRate().rate(HAND, stretched, np.array(HAND.forward(0.0, 0.0)), u, 10.0)).all()
    # Stretched along +x, J = [[0, 0], [l1 + l2, l2]]: J^T (J J^T + λ² I)^-1 u = (l1 + l2, l2) u_y / (|J|² + λ²).
    damping = 0.05
    rate = DampedLeastSquares(damping).rate(HAND, stretched, np.array(HAND.forward(0.0, 0.0)), u, 10.0)
    scale = u[1] / ((l1 + l2) ** 2 + l2**2 + damping**2)
    np.testing.assert_allclose(rate, [(l1 + l2) * scale, l2 * scale], rtol=1e-12)
    # At the right angle, α J^T u = α (-l2 u_x + l1 u_y, -l2 u_x).
    alpha, u = 20.0, np.array([-0.8, 0.3])
    rate = JacobianTranspose(alpha).rate(HAND, RIGHT_ANGLE, np.array(HAND.forward(*RIGHT_ANGLE)), u, 10.0)
    np.testing.assert_allclose(rate, [alpha * (-l2 * u[0] + l1 * u[1]), alpha * (-l2 * u[0])], rtol=1e-12)
