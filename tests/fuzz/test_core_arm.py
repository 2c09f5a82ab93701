"""Fuzz core.Arm: the constructor and every kinematics method with hostile scalars and arrays."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from core import Arm
from tests.fuzz.contract import assert_finite, outcome, refused
from tests.fuzz.strategies import arguments, arms, bad_values, elbows, fuzz_settings, lengths, ring_point

FUZZ = fuzz_settings(50)
angles = st.floats(-10.0, 10.0)
#: Angles as a scalar, or arrays of them of any shape (finite values only: garbage goes through bad_values).
angle_inputs = st.one_of(angles, st.lists(angles, max_size=5).map(np.array), bad_values)


def must_be_finite(*inputs: Any) -> bool:
    """Whether a result must be finite: always for scalar inputs (the scalar path refuses NaN and inf); for arrays
    only when every input value is finite (the array path is not documented to check its values, NaN may pass)."""
    if all(np.ndim(value) == 0 for value in inputs):
        return True
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return all(bool(np.all(np.isfinite(np.asarray(value, dtype=float)))) for value in inputs)
    except (TypeError, ValueError, OverflowError):
        return False


@FUZZ
@given(arguments({"l1": lengths, "l2": lengths}))
def test_constructor(args: dict[str, Any]) -> None:
    arm = outcome(Arm, **args)
    if not refused(arm):
        assert_finite(arm.l1, arm.l2, arm.inner_radius, arm.outer_radius)
        assert arm.l1 > 0 and arm.l2 > 0
        assert isinstance(arm.describe_ring(), str)


@FUZZ
@given(arms, arguments({"q1": angle_inputs, "q2": angle_inputs}))
def test_forward(arm: Arm, args: dict[str, Any]) -> None:
    tip = outcome(arm.forward, args["q1"], args["q2"])
    if not refused(tip) and must_be_finite(args["q1"], args["q2"]):
        x, y = tip
        assert_finite(x, y)
        assert np.all(np.hypot(x, y) <= arm.outer_radius * (1 + 1e-12))


@FUZZ
@given(arms, angle_inputs)
def test_elbow_position(arm: Arm, q1: Any) -> None:
    elbow = outcome(arm.elbow_position, q1)
    if not refused(elbow) and must_be_finite(q1):
        assert_finite(*elbow)


@FUZZ
@given(arms, arguments({"q1": angle_inputs, "q2": angle_inputs}))
def test_joint_positions(arm: Arm, args: dict[str, Any]) -> None:
    positions = outcome(arm.joint_positions, args["q1"], args["q2"])
    if not refused(positions) and must_be_finite(args["q1"], args["q2"]):
        assert positions.shape[-2:] == (3, 2)
        assert_finite(positions)
        assert np.all(np.hypot(positions[..., 0], positions[..., 1]) <= arm.outer_radius * (1 + 1e-12))


@FUZZ
@given(arms, arguments({"q1": angles, "q2": angles}))
def test_jacobian(arm: Arm, args: dict[str, Any]) -> None:
    jacobian = outcome(arm.jacobian, args["q1"], args["q2"])
    if not refused(jacobian):
        assert jacobian.shape == (2, 2)
        assert_finite(jacobian)


@FUZZ
@given(arms, angle_inputs)
def test_conditioning(arm: Arm, q2: Any) -> None:
    conditioning = outcome(arm.conditioning, q2)
    if not refused(conditioning) and must_be_finite(q2):
        assert_finite(conditioning)
        assert np.all((np.asarray(conditioning) >= 0) & (np.asarray(conditioning) <= 1))


@FUZZ
@given(arms, arguments({"x": st.floats(-3, 3), "y": st.floats(-3, 3)}))
def test_reachable(arm: Arm, args: dict[str, Any]) -> None:
    inside = outcome(arm.reachable, args["x"], args["y"])
    if not refused(inside):
        assert isinstance(inside, bool)


@FUZZ
@given(arms, arguments({"x": st.lists(st.floats(-3, 3), max_size=4), "y": st.floats(-3, 3)}))
def test_reachable_mask(arm: Arm, args: dict[str, Any]) -> None:
    mask = outcome(arm.reachable_mask, args["x"], args["y"])
    if not refused(mask):
        assert np.asarray(mask).dtype == np.bool_


@st.composite
def inverse_arguments(draw: st.DrawFn) -> tuple[Arm, dict[str, Any]]:
    arm = draw(arms)
    x, y = ring_point(arm, draw(st.floats(-0.2, 1.2)), draw(st.floats(-math.pi, math.pi)))
    return arm, draw(arguments({"x": st.just(x), "y": st.just(y), "elbow": elbows}))


@FUZZ
@given(inverse_arguments())
def test_inverse(case: tuple[Arm, dict[str, Any]]) -> None:
    arm, args = case
    pose = outcome(arm.inverse, args["x"], args["y"], args["elbow"])
    if not refused(pose):
        q1, q2 = pose
        assert_finite(q1, q2)
        assert -math.pi < q1 <= math.pi and -math.pi <= q2 <= math.pi
        x, y = arm.forward(q1, q2)
        assert math.hypot(x - float(args["x"]), y - float(args["y"])) < 1e-6 * arm.outer_radius
