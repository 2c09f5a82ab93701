"""The control laws, specified once in plain numpy: the joint rate each law asks for, and one step of each solver.

Every law starts from the same command, the tip velocity the controller wants::

    u = xdot*(t) - K (x(q) - x*(t)),      K = gain * I

and turns it into joint rates in its own way:

- :class:`ResolvedRate`: ``qdot = J(q)^-1 u``, the original's law (the default). Then
  ``J qdot = u`` exactly, so the error ``δ = x(q) - x*`` obeys ``δ' = -K δ``; undefined where
  ``det J = 0`` (the arm stretched out or folded).
- :class:`DampedLeastSquares`: ``qdot = J^T (J J^T + λ² I)^-1 u``, defined at every pose: near a
  singular pose it trades a small tracking error for bounded joint rates (λ = 0 is resolved rate).
- :class:`JacobianTranspose`: ``qdot = α J^T u``, no inverse at all: ``δ · J qdot >= 0`` moves the
  tip along ``u`` in the mean, and the error dies out slowly.

This module is the specification, written to be read: the integration loops of the simulator
(scalar, batch, live) are optimisations of it and are tested against it (``tests/core/test_law.py``),
not copied from it. Example: at the elbow-up right angle, turning the elbow alone at 1 rad/s moves the
tip at (-0.8, 0) m/s, so that is the rate asked for that tip velocity (no error)::

    >>> import math
    >>> from core.arm import Arm
    >>> arm, q = Arm(1.0, 0.8), np.array([0.0, math.pi / 2])
    >>> rate = ResolvedRate().rate(arm, q, x_ref=arm_tip(arm, q), v_ref=np.array([-0.8, 0.0]), gain=10.0)
    >>> bool(np.allclose(rate, [0.0, 1.0], rtol=0.0, atol=1e-12))
    True
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, TypeGuard, runtime_checkable

import numpy as np

from core.arm_model import ArmModel  # the one arm protocol; a law reads its forward, jacobian and conditioning
from core.checks import checked_number, shown
from core.errors import ArgError
from core.vocabulary import FloatArray, Solver

Vector = FloatArray
"""A vector of joint angles (or rates), or a point (or velocity) of the plane: shape ``(2,)``."""
Matrix = np.ndarray[Any, np.dtype[np.float64]]
#: |sin q2| below this counts as singular for resolved rate: the joint rates would be ~1e9 times the tip speed.
SINGULAR_TOLERANCE = 1e-9


def arm_tip(arm: ArmModel, q: Vector) -> Vector:
    """The tip ``x(q)`` as a vector."""
    return np.array(arm.forward(float(q[0]), float(q[1])))


def arm_jacobian(arm: ArmModel, q: Vector) -> Matrix:
    """The Jacobian ``J(q)`` as a 2x2 matrix."""
    return arm.jacobian(float(q[0]), float(q[1]))


def command(arm: ArmModel, q: Vector, x_ref: Vector, v_ref: Vector, gain: float) -> Vector:
    """``u = xdot* - K (x(q) - x*)``: the tip velocity every law asks for."""
    return v_ref - gain * (arm_tip(arm, q) - x_ref)


@runtime_checkable
class Law(Protocol):
    """A control law: the joint rate at ``q`` for reference point ``x_ref``, its velocity ``v_ref`` and ``gain``."""

    def rate(self, arm: ArmModel, q: Vector, x_ref: Vector, v_ref: Vector, gain: float) -> Vector:
        """``qdot``; NaN where the law is not defined (see :meth:`defined_at`)."""
        ...

    def defined_at(self, arm: ArmModel, q: Vector) -> bool:
        """Whether :meth:`rate` is defined at ``q`` (a run stops with SINGULAR_CONFIGURATION_ERROR where not)."""
        ...

    @property
    def spec(self) -> str:
        """The law as text, as a CLI option or a session file writes it (``"dls:0.05"``)."""
        ...


@dataclass(frozen=True)
class ResolvedRate:
    """``qdot = J^-1 (xdot* - K δ)``: the tip error obeys ``δ' = -K δ``; undefined at singular poses."""

    def rate(self, arm: ArmModel, q: Vector, x_ref: Vector, v_ref: Vector, gain: float) -> Vector:
        """``J(q)^-1 u``; NaN at a singular pose."""
        if not self.defined_at(arm, q):
            return np.full(2, np.nan)
        rate: Vector = np.linalg.solve(arm_jacobian(arm, q), command(arm, q, x_ref, v_ref, gain)).astype(np.float64)
        return rate

    def defined_at(self, arm: ArmModel, q: Vector) -> bool:
        """Away from the singular poses, ``|sin q2| >`` :data:`SINGULAR_TOLERANCE`, at finite angles."""
        return bool(np.all(np.isfinite(q))) and arm.conditioning(float(q[1])) > SINGULAR_TOLERANCE

    @property
    def spec(self) -> str:
        """``"resolved-rate"``."""
        return "resolved-rate"


@dataclass(frozen=True)
class DampedLeastSquares:
    """``qdot = J^T (J J^T + λ² I)^-1 (xdot* - K δ)``, with the damping λ in metres; defined at every pose if λ > 0."""

    damping: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "damping", checked_number("the damping λ", self.damping, at_least=0.0, unit="m"))

    def rate(self, arm: ArmModel, q: Vector, x_ref: Vector, v_ref: Vector, gain: float) -> Vector:
        """``J^T (J J^T + λ² I)^-1 u``; NaN at a singular pose when λ = 0."""
        if not self.defined_at(arm, q):
            return np.full(2, np.nan)
        jacobian = arm_jacobian(arm, q)
        damped = jacobian @ jacobian.T + self.damping**2 * np.eye(2)
        rate: Vector = jacobian.T @ np.linalg.solve(damped, command(arm, q, x_ref, v_ref, gain))
        return rate

    def defined_at(self, arm: ArmModel, q: Vector) -> bool:
        """Everywhere when λ > 0; where resolved rate is when λ = 0."""
        return self.damping > 0.0 or ResolvedRate().defined_at(arm, q)

    @property
    def spec(self) -> str:
        """``"dls:λ"``."""
        return f"dls:{self.damping:g}"


@dataclass(frozen=True)
class JacobianTranspose:
    """``qdot = α J^T (xdot* - K δ)``, with the gain α in rad/(m²): no inverse, defined at every pose."""

    alpha: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "alpha", checked_number("the transpose gain α", self.alpha, positive=True))

    def rate(self, arm: ArmModel, q: Vector, x_ref: Vector, v_ref: Vector, gain: float) -> Vector:
        """``α J^T u``."""
        rate: Vector = self.alpha * (arm_jacobian(arm, q).T @ command(arm, q, x_ref, v_ref, gain))
        return rate

    def defined_at(self, arm: ArmModel, q: Vector) -> bool:
        """Everywhere."""
        return True

    @property
    def spec(self) -> str:
        """``"transpose:α"``."""
        return f"transpose:{self.alpha:g}"


_NAMED: dict[str, Callable[[float], Law]] = {"dls": DampedLeastSquares, "transpose": JacobianTranspose}
_BUILT_IN = (ResolvedRate, DampedLeastSquares, JacobianTranspose)


def is_law(value: object) -> TypeGuard[Law]:
    """Whether ``value`` is a law: a built-in one, or any object with the :class:`Law` protocol's members.

    The built-in classes are looked for first: ``isinstance`` against a runtime protocol inspects
    every member and is a thousand times slower, and every run and result asks.
    """
    return isinstance(value, _BUILT_IN) or (not isinstance(value, str) and isinstance(value, Law))


LAW_FORMS = ("resolved-rate", "dls:λ", "transpose:α")


def parse_law(value: Law | str | None) -> Law:
    """A law from its text form (``"resolved-rate"``, ``"dls:0.05"``, ``"transpose:20"``); a law as it is; None: resolved rate.

    Example:
        >>> parse_law("dls:0.05"), parse_law(None)
        (DampedLeastSquares(damping=0.05), ResolvedRate())
    """
    if value is None:
        return ResolvedRate()
    if is_law(value):
        return value
    if not isinstance(value, str):
        raise ArgError(f"law must be one of {', '.join(LAW_FORMS)}, found {shown(value)}.")
    name, _, parameter = value.strip().lower().partition(":")
    if name.strip() == "resolved-rate" and not parameter:
        return ResolvedRate()
    if name.strip() not in _NAMED or not parameter.strip():
        raise ArgError(f"law must be one of {', '.join(LAW_FORMS)} (λ and α numbers), found {shown(value)}.")
    try:
        number = float(parameter)
    except ValueError:
        raise ArgError(
            f"the parameter of law {name.strip()!r} must be a number, found {shown(parameter.strip())}."
        ) from None
    return _NAMED[name.strip()](number)


def euler_step(law: Law, arm: ArmModel, q: Vector, h: float, x_ref: Vector, v_ref: Vector, gain: float) -> Vector:
    """One step of the discrete law: ``q + h qdot(q, x*[j], v*[j])``."""
    stepped: Vector = q + h * law.rate(arm, q, x_ref, v_ref, gain)
    return stepped


def rk4_step(
    law: Law, arm: ArmModel, q: Vector, h: float, x_start: Vector, x_end: Vector, v_ref: Vector, gain: float
) -> Vector:
    """One classical RK4 step of the continuous law, with ``x*`` the straight line from ``x_start`` to ``x_end``.

    The feed-forward velocity ``v_ref`` is the step's own (the reference's forward difference),
    the same at all four stages.
    """
    x_mid = 0.5 * (x_start + x_end)
    k1 = law.rate(arm, q, x_start, v_ref, gain)
    k2 = law.rate(arm, q + 0.5 * h * k1, x_mid, v_ref, gain)
    k3 = law.rate(arm, q + 0.5 * h * k2, x_mid, v_ref, gain)
    k4 = law.rate(arm, q + h * k3, x_end, v_ref, gain)
    stepped: Vector = q + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
    return stepped


def follow(
    law: Law,
    arm: ArmModel,
    q_start: Vector,
    points: Matrix,
    velocities: Matrix,
    h: float,
    gain: float,
    solver: Solver | str = Solver.RK4,
) -> Matrix:
    """The joint angles of a whole run: ``q_start``, then one step per reference sample, ``(n, 2)``.

    ``points`` are the reference samples ``x*`` (``(n, 2)``), ``velocities`` the feed-forward
    ``xdot*`` of each step (``(n - 1, 2)``). A law's rate is NaN where it is not defined, so a
    step from (or, with RK4, through a stage at) such a pose is not finite: the run ends with
    the last finite pose, as the simulator's runs end with SINGULAR_CONFIGURATION_ERROR there.
    """
    chosen = Solver(solver)
    q = np.asarray(q_start, dtype=float)
    angles = [q]
    with np.errstate(all="ignore"):  # NaN and overflow end the run below, they are not a warning
        for j in range(len(points) - 1):
            if chosen is Solver.EULER:
                q = euler_step(law, arm, q, h, points[j], velocities[j], gain)
            else:
                q = rk4_step(law, arm, q, h, points[j], points[j + 1], velocities[j], gain)
            if not bool(np.all(np.isfinite(q))):
                break
            angles.append(q)
    return np.array(angles)
