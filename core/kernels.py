"""The scalar integration loops: each law of :mod:`core.law` in plain floats, and one Euler and one RK4 loop over any.

For one arm, Python floats and the math module are several times faster than numpy on 2x2
matrices. These are optimisations of the specification in :mod:`core.law`, not a second
statement of it: ``tests/core/test_law.py`` runs both on the same inputs and bounds the
difference. Resolved rate's Euler loop, the hot loop of the report's benchmark, is
:func:`core.simulator.integrate`'s own.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from core.law import SINGULAR_TOLERANCE, DampedLeastSquares, JacobianTranspose, Law, ResolvedRate
from core.vocabulary import FloatArray, Solver

#: The loops by number, as the compiled kernels (:mod:`core.compiled`) take them: :func:`core.simulator.integrate`'s
#: own Euler (resolved rate's), and :func:`integrate_rate`'s Euler and RK4.
INLINE_EULER, EULER, RK4 = 0, 1, 2
#: The rates by number: :func:`scalar_rate`'s resolved rate, damped least squares and transpose, and the edge
#: policy's damped rate (:func:`core.live.integrate_damped`).
RESOLVED, DAMPED, TRANSPOSE, EDGE = 0, 1, 2, 3

ScalarRate = Callable[[float, float, float, float, float, float], "tuple[float, float] | None"]
"""``rate(q1, q2, x*, y*, vx*, vy*)``: the joint rates, or None where the law is not defined (the run stops)."""


def scalar_rate(law: Law, l1: float, l2: float, gain: float) -> ScalarRate:
    """``law``'s rate for an arm of links ``l1``, ``l2`` and ``gain``, in plain floats.

    The Jacobian is written ``[[j00, j01], [j10, j11]]``; the tip is ``(j10, -j00)``, so the
    command is ``u = (vx - K (j10 - x*), vy + K (j00 + y*))``.
    """
    if isinstance(law, ResolvedRate) or (isinstance(law, DampedLeastSquares) and law.damping == 0.0):
        return _resolved_rate(l1, l2, gain)
    if isinstance(law, DampedLeastSquares):
        return _damped(jacobian_and_command(l1, l2, gain), law.damping**2)
    if isinstance(law, JacobianTranspose):
        return _transpose(jacobian_and_command(l1, l2, gain), law.alpha)
    raise TypeError(f"no scalar kernel for the law {law!r}")


def _resolved_rate(l1: float, l2: float, gain: float) -> ScalarRate:
    minus_l1, minus_l2 = -l1, -l2  # negated once here, not at every call
    tolerance = SINGULAR_TOLERANCE * l1 * l2
    sin, cos = math.sin, math.cos

    def rate(a1: float, a2: float, xr: float, yr: float, vx: float, vy: float) -> tuple[float, float] | None:
        s1 = sin(a1)
        a12 = a1 + a2
        s12 = sin(a12)
        c12 = cos(a12)
        j01 = minus_l2 * s12
        j00 = minus_l1 * s1 + j01
        j11 = l2 * c12
        j10 = l1 * cos(a1) + j11
        det = j00 * j11 - j01 * j10
        if not abs(det) > tolerance:
            return None
        ux = vx - gain * (j10 - xr)
        uy = vy + gain * (j00 + yr)
        return (j11 * ux - j01 * uy) / det, (j00 * uy - j10 * ux) / det

    return rate


Six = tuple[float, float, float, float, float, float]
Terms = Callable[[float, float, float, float, float, float], Six]


def jacobian_and_command(l1: float, l2: float, gain: float) -> Terms:
    """``(j00, j01, j10, j11, ux, uy)`` at a pose: the Jacobian and the command, which every law starts from.

    Resolved rate's kernel writes the same lines inline: it is the default's hot loop, and a
    call per stage costs it about a quarter of its time.
    """
    minus_l1, minus_l2 = -l1, -l2
    sin, cos = math.sin, math.cos

    def terms(a1: float, a2: float, xr: float, yr: float, vx: float, vy: float) -> Six:
        s1 = sin(a1)
        a12 = a1 + a2
        s12 = sin(a12)
        c12 = cos(a12)
        j01 = minus_l2 * s12
        j00 = minus_l1 * s1 + j01
        j11 = l2 * c12
        j10 = l1 * cos(a1) + j11
        return j00, j01, j10, j11, vx - gain * (j10 - xr), vy + gain * (j00 + yr)

    return terms


def _damped(terms: Terms, damping_sq: float) -> ScalarRate:
    def rate(a1: float, a2: float, xr: float, yr: float, vx: float, vy: float) -> tuple[float, float] | None:
        j00, j01, j10, j11, ux, uy = terms(a1, a2, xr, yr, vx, vy)
        # w = (J J^T + λ² I)^-1 u by the 2x2 closed form, then qdot = J^T w.
        m00 = j00 * j00 + j01 * j01 + damping_sq
        m01 = j00 * j10 + j01 * j11
        m11 = j10 * j10 + j11 * j11 + damping_sq
        det = m00 * m11 - m01 * m01
        if not det > 0.0:  # only a non-finite pose: with λ > 0 the matrix is positive definite
            return None
        w0 = (m11 * ux - m01 * uy) / det
        w1 = (m00 * uy - m01 * ux) / det
        return j00 * w0 + j10 * w1, j01 * w0 + j11 * w1

    return rate


def _transpose(terms: Terms, alpha: float) -> ScalarRate:
    def rate(a1: float, a2: float, xr: float, yr: float, vx: float, vy: float) -> tuple[float, float] | None:
        j00, j01, j10, j11, ux, uy = terms(a1, a2, xr, yr, vx, vy)
        return alpha * (j00 * ux + j10 * uy), alpha * (j01 * ux + j11 * uy)

    return rate


def integrate_rate(
    rate: ScalarRate,
    solver: Solver | str,
    h: float,
    q1: float,
    q2: float,
    x_ref: list[float],
    y_ref: list[float],
    vx_feed: list[float],
    vy_feed: list[float],
) -> tuple[list[float], list[float], bool]:
    """``len(x_ref) - 1`` steps of ``rate`` from ``(q1, q2)``: the angles reached, and whether the run stopped early.

    Step ``j`` goes from reference sample ``j`` to ``j + 1`` with feed-forward ``vx_feed[j], vy_feed[j]``.
    Euler is the discrete law ``q += h rate(q, x*[j], v*[j])``; RK4 integrates the continuous law with
    ``x*`` linear from sample ``j`` to ``j + 1``. A run stops (True) where the rate is not defined (at
    any RK4 stage) or an angle is infinite; True too when the last angle is not finite (NaN may have
    run on to the end): the caller keeps the angles up to the first that is not finite.
    """
    q1_out: list[float] = []
    q2_out: list[float] = []
    add1, add2 = q1_out.append, q2_out.append
    try:
        if Solver(solver) is Solver.EULER:
            for j in range(len(x_ref) - 1):
                k1 = rate(q1, q2, x_ref[j], y_ref[j], vx_feed[j], vy_feed[j])
                if k1 is None:
                    return q1_out, q2_out, True
                q1 += h * k1[0]
                q2 += h * k1[1]
                add1(q1)
                add2(q2)
            return q1_out, q2_out, not (math.isfinite(q1) and math.isfinite(q2))
        half = 0.5 * h
        for j in range(len(x_ref) - 1):
            x0 = x_ref[j]
            y0 = y_ref[j]
            # x* is the straight line from sample j to j+1 over this step.
            sx = (x_ref[j + 1] - x0) / h
            sy = (y_ref[j + 1] - y0) / h
            vx = vx_feed[j]
            vy = vy_feed[j]
            xm = x0 + half * sx
            ym = y0 + half * sy
            k1 = rate(q1, q2, x0, y0, vx, vy)
            if k1 is None:
                return q1_out, q2_out, True
            k2 = rate(q1 + half * k1[0], q2 + half * k1[1], xm, ym, vx, vy)
            if k2 is None:
                return q1_out, q2_out, True
            k3 = rate(q1 + half * k2[0], q2 + half * k2[1], xm, ym, vx, vy)
            if k3 is None:
                return q1_out, q2_out, True
            k4 = rate(q1 + h * k3[0], q2 + h * k3[1], x_ref[j + 1], y_ref[j + 1], vx, vy)
            if k4 is None:
                return q1_out, q2_out, True
            q1 += h / 6.0 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0])
            q2 += h / 6.0 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1])
            add1(q1)
            add2(q2)
    except (ValueError, ZeroDivisionError):
        # math.sin/cos raise on an infinite angle (a step that overflowed): stop as at a pose where the law is
        # undefined. The caller keeps the finite angles only.
        return q1_out, q2_out, True
    return q1_out, q2_out, not (math.isfinite(q1) and math.isfinite(q2))


def first_singular_pose(q2: FloatArray) -> int | None:
    """The index of the first pose at ``|sin q2| <=`` :data:`SINGULAR_TOLERANCE` (or not finite), or None.

    Resolved rate's Euler loop leaves out a per-step singularity test (it would cost a tenth of its
    time): every reached pose is checked with this afterwards, and the run cut after the first
    singular one, exactly where the test in the loop would have stopped it.
    """
    with np.errstate(invalid="ignore"):  # sin(inf) is NaN, which the test flags
        conditioning = np.abs(np.sin(q2))
    singular_poses = np.flatnonzero(~(conditioning > SINGULAR_TOLERANCE))
    return int(singular_poses[0]) if singular_poses.size else None
