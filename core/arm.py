"""Kinematics of the planar two-link arm: forward, Jacobian, inverse, reachability, conditioning, joint positions.

:class:`Arm` is the implementation of the arm protocol, :class:`core.arm_model.ArmModel`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, overload

import numpy as np

from core.checks import checked_choice, finite_number, link_length, number_array, real_number, shown
from core.errors import ArgError, PointNotReachableError
from core.vocabulary import BoolArray, Elbow, FloatArray

if TYPE_CHECKING:
    from core.arm_model import ArmModel


def _is_scalar(value: object) -> bool:
    """True for a single value (a number, or anything else that is not a list or an array)."""
    try:
        return bool(np.ndim(value) == 0)  # type: ignore[arg-type]  # any object: what is not an array has ndim 0
    except (TypeError, ValueError, OverflowError):  # ragged lists: not one value (and not numbers either)
        return False


def _number_arrays(**arrays: object) -> list[FloatArray]:
    """Each of ``arrays`` as a float64 array by the number gate, checked to broadcast together (ARG_ERROR)."""
    checked = [number_array(name, values) for name, values in arrays.items()]
    try:
        np.broadcast_shapes(*(array.shape for array in checked))
    except ValueError:
        shapes = ", ".join(f"{name} {array.shape}" for name, array in zip(arrays, checked, strict=True))
        raise ArgError(f"{' and '.join(arrays)} must have matching shapes, found {shapes}.") from None
    return checked


def _angle_sum(q1: float, q2: float) -> float:
    """``q1 + q2``; when the sum of two finite angles overflows, an angle equal to it modulo 2 pi."""
    q12 = q1 + q2
    return q12 if math.isfinite(q12) else math.fmod(q1, math.tau) + math.fmod(q2, math.tau)


def _angle_sums(q1: FloatArray, q2: FloatArray) -> FloatArray:
    """:func:`_angle_sum` element-wise (NaN or inf inputs give NaN or inf as the plain sum does)."""
    with np.errstate(over="ignore", invalid="ignore"):
        q12: FloatArray = q1 + q2
        overflowed = np.isinf(q12) & np.isfinite(q1) & np.isfinite(q2)
        if overflowed.any():
            q12 = np.where(overflowed, np.fmod(q1, math.tau) + np.fmod(q2, math.tau), q12)
    return q12


@dataclass(frozen=True)
class Arm:
    """A planar arm with two ideal links of lengths ``l1`` and ``l2`` (metres), base at the origin.

    Example:
        >>> arm = Arm(1.0, 0.8)
        >>> arm.forward(0.0, 0.0)
        (1.8, 0.0)
    """

    l1: float
    l2: float

    def __post_init__(self) -> None:
        # Bounded so the kinematics never overflow (the squares of the lengths) nor lose every digit.
        object.__setattr__(self, "l1", link_length("l1", self.l1))
        object.__setattr__(self, "l2", link_length("l2", self.l2))

    @property
    def joints(self) -> int:
        """Two: the shoulder at the base and the elbow."""
        return 2

    @property
    def outer_radius(self) -> float:
        """Radius of the outer boundary of the workspace, ``l1 + l2``."""
        return self.l1 + self.l2

    @property
    def inner_radius(self) -> float:
        """Radius of the inner boundary of the workspace, ``|l1 - l2|``."""
        return abs(self.l1 - self.l2)

    @overload
    def forward(self, q1: float, q2: float) -> tuple[float, float]: ...

    @overload
    def forward(self, q1: FloatArray, q2: FloatArray) -> tuple[FloatArray, FloatArray]: ...

    def forward(
        self, q1: float | FloatArray, q2: float | FloatArray
    ) -> tuple[float, float] | tuple[FloatArray, FloatArray]:
        """Tip position ``(x, y)`` for joint angles ``q1, q2`` (radians); scalars or arrays.

        A scalar must be a finite number; arrays must hold numbers (of shapes that
        broadcast), NaN or inf giving NaN where they are. Anything else is ARG_ERROR.

        Example:
            >>> Arm(1.0, 0.8).forward(math.pi / 2, -math.pi / 2)  # doctest: +ELLIPSIS
            (0.8..., 1.0)
        """
        if _is_scalar(q1) and _is_scalar(q2):
            q1 = finite_number("q1", q1)
            q12 = _angle_sum(q1, finite_number("q2", q2))
            return (
                self.l1 * math.cos(q1) + self.l2 * math.cos(q12),
                self.l1 * math.sin(q1) + self.l2 * math.sin(q12),
            )
        q1_array, q2_array = _number_arrays(q1=q1, q2=q2)
        q12_array = _angle_sums(q1_array, q2_array)
        with np.errstate(invalid="ignore"):  # cos(inf) is NaN: arrays are not checked value by value
            return (
                self.l1 * np.cos(q1_array) + self.l2 * np.cos(q12_array),
                self.l1 * np.sin(q1_array) + self.l2 * np.sin(q12_array),
            )

    @overload
    def elbow_position(self, q1: float) -> tuple[float, float]: ...

    @overload
    def elbow_position(self, q1: FloatArray) -> tuple[FloatArray, FloatArray]: ...

    def elbow_position(self, q1: float | FloatArray) -> tuple[float, float] | tuple[FloatArray, FloatArray]:
        """Position ``(x, y)`` of the elbow joint (the end of link 1)."""
        if _is_scalar(q1):
            angle = finite_number("q1", q1)
            return self.l1 * math.cos(angle), self.l1 * math.sin(angle)
        q1 = number_array("q1", q1)
        with np.errstate(invalid="ignore"):  # cos(inf) is NaN: arrays are not checked value by value
            return self.l1 * np.cos(q1), self.l1 * np.sin(q1)

    def joint_positions(self, q1: float | FloatArray, q2: float | FloatArray) -> FloatArray:
        """The base, the elbow and the tip, ``(x, y)`` each: ``(3, 2)`` for one pose, ``(*shape, 3, 2)`` for arrays.

        The rows are the origin, :meth:`elbow_position` and :meth:`forward`, value for value; angle
        arrays broadcast together as in :meth:`forward`.

        Example:
            >>> Arm(1.0, 0.8).joint_positions(0.0, math.pi / 2).round(6).tolist()
            [[0.0, 0.0], [1.0, 0.0], [1.0, 0.8]]
        """
        if _is_scalar(q1) and _is_scalar(q2):
            angle1, angle2 = finite_number("q1", q1), finite_number("q2", q2)
            return np.array([(0.0, 0.0), self.elbow_position(angle1), self.forward(angle1, angle2)])
        # Broadcast first: the elbow depends on q1 alone, and its rows must have the shape of the tip's.
        q1_array, q2_array = np.broadcast_arrays(*_number_arrays(q1=q1, q2=q2))
        elbow = np.stack(self.elbow_position(q1_array), axis=-1)
        tip = np.stack(self.forward(q1_array, q2_array), axis=-1)
        positions: FloatArray = np.stack([np.zeros_like(tip), elbow, tip], axis=-2)
        return positions

    def jacobian(self, q1: float, q2: float) -> np.ndarray[tuple[int, int], np.dtype[np.float64]]:
        """The 2x2 Jacobian ``d(x, y)/d(q1, q2)``.

        Example:
            >>> Arm(1.0, 0.8).jacobian(0.0, math.pi / 2).round(6).tolist()
            [[-0.8, -0.8], [1.0, 0.0]]
        """
        q1, q2 = finite_number("q1", q1), finite_number("q2", q2)
        s1, c1 = math.sin(q1), math.cos(q1)
        q12 = _angle_sum(q1, q2)
        s12, c12 = math.sin(q12), math.cos(q12)
        return np.array(
            [
                [-self.l1 * s1 - self.l2 * s12, -self.l2 * s12],
                [self.l1 * c1 + self.l2 * c12, self.l2 * c12],
            ]
        )

    @overload
    def conditioning(self, q2: float) -> float: ...

    @overload
    def conditioning(self, q2: FloatArray) -> FloatArray: ...

    def conditioning(self, q2: float | FloatArray) -> float | FloatArray:
        """How far from singular the arm is, ``|sin q2|`` in [0, 1] (0 = singular, 1 = best).

        ``det J = l1 l2 sin q2``, so this is the determinant normalised by its largest
        value; it is 0 on both boundary circles of the workspace.

        Example:
            >>> Arm(1.0, 0.8).conditioning(math.pi / 2)
            1.0
        """
        if _is_scalar(q2):
            return abs(math.sin(finite_number("q2", q2)))
        with np.errstate(invalid="ignore"):  # sin(inf) is NaN: arrays are not checked value by value
            conditioning: FloatArray = np.abs(np.sin(number_array("q2", q2)))
        return conditioning

    def reachable(self, x: float, y: float) -> bool:
        """True when ``(x, y)`` lies strictly inside the ring ``|l1 - l2| < r < l1 + l2``.

        The boundary circles are excluded: the Jacobian is singular there.

        Example:
            >>> Arm(1.0, 0.8).reachable(1.8, 0.0), Arm(1.0, 0.8).reachable(1.0, 0.0)
            (False, True)
        """
        x, y = real_number("x", x), real_number("y", y)
        if not (math.isfinite(x) and math.isfinite(y)):
            return False
        r = math.hypot(x, y)
        return self.inner_radius < r < self.outer_radius

    def reachable_mask(self, x: FloatArray, y: FloatArray) -> BoolArray:
        """Element-wise :meth:`reachable` for arrays."""
        x, y = _number_arrays(x=x, y=y)
        with np.errstate(over="ignore"):  # beyond the float range: r is inf, outside the ring
            r = np.hypot(x, y)
        inside: BoolArray = (r > self.inner_radius) & (r < self.outer_radius)
        return inside

    def describe_ring(self) -> str:
        """The reachable ring as a phrase for messages, e.g. ``0.20 < r < 1.80``."""
        return f"{shown(self.inner_radius, 2)} < r < {shown(self.outer_radius, 2)}"

    def inverse(self, x: float, y: float, elbow: Elbow | str = Elbow.UP) -> tuple[float, float]:
        """Joint angles ``(q1, q2)`` that put the tip at ``(x, y)``, closed form.

        ``elbow="up"`` is the original package's branch, ``q2 <= 0`` (for a target on the
        +x axis the elbow lies above the base-tip line); ``"down"`` gives ``q2 >= 0``.
        Raises POINT_NOT_REACHABLE_ERROR outside the open ring.

        Example:
            >>> q1, q2 = Arm(1.0, 1.0).inverse(1.0, 1.0)
            >>> round(q1, 6), round(q2, 6)
            (1.570796, -1.570796)
        """
        elbow = checked_choice("elbow", elbow, Elbow)
        x = real_number("x", x)
        y = real_number("y", y)
        if not self.reachable(x, y):
            raise PointNotReachableError(
                f"Point ({x:.4g}, {y:.4g}) at r = {math.hypot(x, y):.4g} m is outside the "
                f"reachable ring {self.describe_ring()}."
            )
        c2 = (x * x + y * y - self.l1**2 - self.l2**2) / (2.0 * self.l1 * self.l2)
        c2 = min(1.0, max(-1.0, c2))
        s2 = math.sqrt(1.0 - c2 * c2)
        if elbow is Elbow.UP:
            s2 = -s2
        q2 = math.atan2(s2, c2)
        q1 = math.atan2(y, x) - math.atan2(self.l2 * s2, self.l1 + self.l2 * c2)
        # The difference of two angles in (-pi, pi]: bring it into (-pi, pi] too, as the
        # original's single atan2 gives it (q1 is otherwise 2 pi off for targets left of the base).
        if q1 > math.pi:
            q1 -= 2.0 * math.pi
        elif q1 <= -math.pi:
            q1 += 2.0 * math.pi
        return q1, q2


if TYPE_CHECKING:
    # mypy proves here, signature by signature, that the two-link arm is the protocol's implementation.
    _ARM_IS_AN_ARM_MODEL: type[ArmModel] = Arm
