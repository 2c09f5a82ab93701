"""What an arm is to the rest of twolink: the one arm protocol, :class:`ArmModel`, that :class:`core.Arm` implements.

The laws (``core/law.py``) read only an arm's tip, Jacobian and conditioning; a drawing reads its
joint positions; the simulator also asks for the inverse and the reachable workspace. Every arm is
planar with its base at the origin and is posed by the two joint angles ``q1, q2`` (radians), the
shape of the original's API; :attr:`ArmModel.joints` says how many joints the arm has, so a drawing
knows how many points a pose has without assuming three.

Any object with these members is an arm (``isinstance(arm, ArmModel)`` checks that they are there,
mypy checks their signatures)::

    >>> from core.arm import Arm
    >>> isinstance(Arm(1.0, 0.8), ArmModel), Arm(1.0, 0.8).joints
    (True, 2)
"""

from __future__ import annotations

from typing import Protocol, overload, runtime_checkable

import numpy as np

from core.vocabulary import Elbow, FloatArray

Jacobian = np.ndarray[tuple[int, int], np.dtype[np.float64]]
"""The Jacobian ``d(x, y)/d(q1, q2)`` of an arm at one pose: a 2x2 matrix."""


@runtime_checkable
class ArmModel(Protocol):
    """A planar arm posed by ``q1, q2``: its joints, tip, Jacobian, inverse, workspace, conditioning and joint positions."""

    @property
    def joints(self) -> int:
        """How many joints the arm has (2 for :class:`core.Arm`): a pose has ``joints + 1`` joint positions."""
        ...

    @overload
    def forward(self, q1: float, q2: float) -> tuple[float, float]:
        """The tip ``(x, y)`` at ``(q1, q2)``; for angle arrays, ``(x, y)`` arrays of their shape."""

    @overload
    def forward(self, q1: FloatArray, q2: FloatArray) -> tuple[FloatArray, FloatArray]: ...

    def jacobian(self, q1: float, q2: float) -> Jacobian:
        """``d(x, y)/d(q1, q2)`` at ``(q1, q2)``."""
        ...

    def inverse(self, x: float, y: float, elbow: Elbow | str = Elbow.UP) -> tuple[float, float]:
        """Joint angles that put the tip at ``(x, y)``, on the ``elbow`` branch ("up": ``q2 <= 0``, the original's)."""
        ...

    def reachable(self, x: float, y: float) -> bool:
        """Whether :meth:`inverse` has a regular pose for ``(x, y)`` (the workspace's boundary excluded)."""
        ...

    @overload
    def conditioning(self, q2: float) -> float:
        """``|det J|`` normalised to [0, 1] (0: singular); element-wise for an array."""

    @overload
    def conditioning(self, q2: FloatArray) -> FloatArray: ...

    def joint_positions(self, q1: float | FloatArray, q2: float | FloatArray) -> FloatArray:
        """The base (the first joint, at the origin), each joint after it, the tip: ``(*angles' shape, joints + 1, 2)``.

        For one pose (scalar angles) that is ``(joints + 1, 2)``, the polyline that draws the arm;
        for angle arrays of length ``n`` it is ``(n, joints + 1, 2)``, one polyline per pose.
        """
        ...
