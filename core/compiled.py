"""The compiled kernels: each built-in law's loop of :mod:`core.kernels` and :func:`core.simulator.integrate`, in numba.

Imported only when numba is usable (:mod:`core.kernel_path` decides). Every line mirrors its Python
loop operation for operation, in the same order, with libm's ``sin``, ``cos`` and ``pow`` as Python's
math module calls them, no fast-math and no fused multiply-add: so a run gives the same bits on
either path (``tests/core/test_compiled.py`` compares every law, solver and kind of stop). Where
the Python loop raises (``math.sin`` of an infinite angle, a division by a zero det J) the kernel
tests for that case and stops at the same sample. Do not "improve" the arithmetic here: change the
Python loop and this one together, or the bits part.

:func:`inline_euler` and :func:`rate_loop` take the arm's link lengths, the gain and the step as
``constants = (l1, l2, K, h)`` and ``references = (x*, y*, vx, vy)``, and fill a block of six rows (q1,
q2, x, y, dx, dy) from column ``first``, where the arm is, towards column ``last``: the angles of each
pose a step reaches, and the tip and error of each pose a step starts from. The step from sample ``j``
reads ``x*[j]``, ``x*[j + 1]`` and ``vx[j]`` (and the y's). Each returns how many steps it completed,
whether the run stopped early (where the Python loop returns True: the rate undefined, an infinite
angle, or, every step taken, a last angle that is not finite), whether Python's test of every pose
may find one singular (:func:`inline_euler`), and how many poses from ``first`` have their tip.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba
import numpy as np
from numba import types as numba_types

from core.kernels import DAMPED, EDGE, EULER, RESOLVED, TRANSPOSE

Function = TypeVar("Function", bound=Callable[..., Any])

# What a rate gives: the joint rates; no rate (the law is undefined there: the Python rate's None);
# or the stop the Python loop makes where math.sin raises on an infinite angle.
_RATE, _UNDEFINED, _RAISED = 0, 1, 2
# The kernels' argument types, given so that numba compiles each once (at import, or reads it from its cache):
# the reference may be read-only or a view, the block is the run's own.
types: Any = numba_types  # its constructors are not typed
_CONSTANTS = types.UniTuple(types.float64, 4)
_REFERENCES = types.UniTuple(types.Array(types.float64, 1, "A", readonly=True), 4)
_BLOCK = types.Array(types.float64, 2, "A")
_PARAMETERS = types.UniTuple(types.float64, 3)
_STEPS = types.Tuple((types.int64, types.boolean, types.boolean, types.int64))
_SPAN = (_BLOCK, types.int64, types.int64)


def _compiled(signature: Any = None) -> Callable[[Function], Function]:
    """Compiles a function (for ``signature`` when given), cached on disk, the GIL released (it touches no Python object).

    ``error_model="numpy"``: a float division by zero gives inf as in C, where numba's default would
    test every division; the kernels test the one the Python loop can meet themselves. The cache goes
    where numba finds a folder it can write: beside this file, else the user's cache folder (a read-only
    install), or ``NUMBA_CACHE_DIR``; with none, the kernels are compiled in each process.
    """

    def compile_function(function: Function) -> Function:
        try:
            compiled = numba.njit(signature, cache=True, nogil=True, error_model="numpy")(function)
        except RuntimeError:  # numba's "cannot cache function": no folder it can write
            compiled = numba.njit(signature, nogil=True, error_model="numpy")(function)
        return cast(Function, compiled)

    return compile_function


@_compiled()
def _rate(
    kind: int,
    constants: tuple[float, float, float, float],
    parameters: tuple[float, float, float],
    a1: float,
    a2: float,
    xr: float,
    yr: float,
    vx: float,
    vy: float,
) -> tuple[int, float, float, float, float]:
    """``(what, qdot1, qdot2, x, y)``: the rate of ``kind`` at ``(a1, a2)`` and the tip there, as :mod:`core.kernels`.

    ``parameters``: resolved rate ``(tolerance, -, -)``, the tolerance ``SINGULAR_TOLERANCE * l1 * l2``;
    damped least squares ``(λ², -, -)``; transpose ``(α, -, -)``; the edge's ``(λmax², threshold, 2.0)``,
    the 2.0 an argument so that ``(1 - closeness) ** 2`` stays libm's ``pow``, as Python's ``**`` is
    (a constant exponent would be folded to a product, which rounds otherwise one time in a thousand).
    """
    l1, l2, gain, _h = constants
    a12 = a1 + a2
    if math.isinf(a1) or math.isinf(a12) or (kind == EDGE and math.isinf(a2)):
        return _RAISED, 0.0, 0.0, 0.0, 0.0  # math.sin raises on these: the loop stops
    s1 = math.sin(a1)
    s12 = math.sin(a12)
    c12 = math.cos(a12)
    j01 = -l2 * s12
    j00 = -l1 * s1 + j01
    j11 = l2 * c12
    j10 = l1 * math.cos(a1) + j11
    # Arm.forward's tip, in its own order: -j00 would differ from it in the sign of a zero.
    y = l1 * s1 + l2 * s12
    ux = vx - gain * (j10 - xr)
    uy = vy + gain * (j00 + yr)
    first = parameters[0]
    if kind == RESOLVED:
        det = j00 * j11 - j01 * j10
        if not abs(det) > first:
            return _UNDEFINED, 0.0, 0.0, j10, y
        return _RATE, (j11 * ux - j01 * uy) / det, (j00 * uy - j10 * ux) / det, j10, y
    if kind == DAMPED:
        m00 = j00 * j00 + j01 * j01 + first
        m01 = j00 * j10 + j01 * j11
        m11 = j10 * j10 + j11 * j11 + first
        det = m00 * m11 - m01 * m01
        if not det > 0.0:
            return _UNDEFINED, 0.0, 0.0, j10, y
        w0 = (m11 * ux - m01 * uy) / det
        w1 = (m00 * uy - m01 * ux) / det
        return _RATE, j00 * w0 + j10 * w1, j01 * w0 + j11 * w1, j10, y
    if kind == TRANSPOSE:
        return _RATE, first * (j00 * ux + j10 * uy), first * (j01 * ux + j11 * uy), j10, y
    closeness = abs(math.sin(a2)) / parameters[1]
    damping_sq = 0.0 if closeness >= 1.0 else first * math.pow(1.0 - closeness, parameters[2])
    a = j00 * j00 + j10 * j10 + damping_sq
    b = j00 * j01 + j10 * j11
    d = j01 * j01 + j11 * j11 + damping_sq
    r1 = j00 * ux + j10 * uy
    r2 = j01 * ux + j11 * uy
    det = a * d - b * b
    if not det > 0.0:
        return _RATE, 0.0, 0.0, j10, y
    return _RATE, (d * r1 - b * r2) / det, (a * r2 - b * r1) / det, j10, y


@_compiled()
def _tip_of_last(
    constants: tuple[float, float, float, float], references: tuple[np.ndarray, ...], columns: np.ndarray, j: int
) -> int:
    """The tip and error of the pose in column ``j`` as ``Arm.forward`` computes them: 1, or 0 where it would not here.

    ``Arm.forward`` takes ``q1 + q2`` modulo 2π where the sum of two finite angles overflows: that
    pose's tip is left to it.
    """
    l1, l2, _gain, _h = constants
    q1 = columns[0, j]
    q2 = columns[1, j]
    q12 = q1 + q2
    if math.isinf(q12) and math.isfinite(q1) and math.isfinite(q2):
        return 0
    x = l1 * math.cos(q1) + l2 * math.cos(q12)
    y = l1 * math.sin(q1) + l2 * math.sin(q12)
    columns[2, j] = x
    columns[3, j] = y
    columns[4, j] = x - references[0][j]
    columns[5, j] = y - references[1][j]
    return 1


@_compiled(_STEPS(_CONSTANTS, _REFERENCES, *_SPAN, _PARAMETERS))
def inline_euler(
    constants: tuple[float, float, float, float],
    references: tuple[np.ndarray, ...],
    columns: np.ndarray,
    first: int,
    last: int,
    guard: tuple[float, float, float],
) -> tuple[int, bool, bool, int]:
    """:func:`core.simulator.integrate`'s Euler loop (``core.simulator._integrate_into``): no test of det J in it.

    Python tests every pose it reached afterwards (:func:`core.kernels.first_singular_pose`); that
    test may find one (the third value) where a step started at a pose with ``|det J| <= guard[0]``
    or an angle not below ``guard[1]``, or the last pose has ``|sin q2| <= guard[2]`` (see
    :mod:`core.kernel_path`).
    """
    l1, l2, gain, h = constants
    x_ref, y_ref, vx_feed, vy_feed = references
    minus_l1, minus_l2 = -l1, -l2
    margin, largest, last_margin = guard
    q1 = columns[0, first]
    q2 = columns[1, first]
    suspect = False
    for j in range(first, last):
        q12 = q1 + q2
        if math.isinf(q12) or math.isinf(q1):
            return j - first, True, True, j - first  # math.sin raises on these
        s12 = math.sin(q12)
        c12 = math.cos(q12)
        s1 = math.sin(q1)
        j01 = minus_l2 * s12
        j00 = minus_l1 * s1 + j01
        j11 = l2 * c12
        j10 = l1 * math.cos(q1) + j11
        det = j00 * j11 - j01 * j10
        x_target = x_ref[j]
        y_target = y_ref[j]
        # Arm.forward's tip, in its own order: -j00 would differ from it in the sign of a zero.
        y = l1 * s1 + l2 * s12
        columns[2, j] = j10
        columns[3, j] = y
        columns[4, j] = j10 - x_target
        columns[5, j] = y - y_target
        ux = vx_feed[j] - gain * (j10 - x_target)
        uy = vy_feed[j] + gain * (j00 + y_target)
        if not (abs(det) > margin and abs(q1) < largest and abs(q2) < largest):
            suspect = True
        if det == 0.0:
            return j - first, True, True, j - first + 1  # h / det raises ZeroDivisionError
        step = h / det
        q1 += (j11 * ux - j01 * uy) * step
        q2 += (j00 * uy - j10 * ux) * step
        columns[0, j + 1] = q1
        columns[1, j + 1] = q2
    if not abs(math.sin(q2)) > last_margin:
        suspect = True
    tipped = last - first + _tip_of_last(constants, references, columns, last)
    return last - first, not (math.isfinite(q1) and math.isfinite(q2)), suspect, tipped


@_compiled()
def _rk4_stages(
    kind: int,
    constants: tuple[float, float, float, float],
    parameters: tuple[float, float, float],
    references: tuple[np.ndarray, ...],
    q: tuple[float, float],
    k1: tuple[float, float],
    j: int,
) -> tuple[bool, float, float]:
    """The rest of RK4's step ``j`` from ``q`` after its first stage ``k1``: whether every stage had a rate, and the
    angles reached."""
    h = constants[3]
    x_ref, y_ref, vx_feed, vy_feed = references
    q1, q2 = q
    k1_0, k1_1 = k1
    vx = vx_feed[j]
    vy = vy_feed[j]
    half = 0.5 * h
    x0 = x_ref[j]
    y0 = y_ref[j]
    # x* is the straight line from sample j to j+1 over this step.
    x1 = x_ref[j + 1]
    y1 = y_ref[j + 1]
    sx = (x1 - x0) / h
    sy = (y1 - y0) / h
    xm = x0 + half * sx
    ym = y0 + half * sy
    what, k2_0, k2_1, x, y = _rate(kind, constants, parameters, q1 + half * k1_0, q2 + half * k1_1, xm, ym, vx, vy)
    if what != _RATE:
        return False, q1, q2
    what, k3_0, k3_1, x, y = _rate(kind, constants, parameters, q1 + half * k2_0, q2 + half * k2_1, xm, ym, vx, vy)
    if what != _RATE:
        return False, q1, q2
    what, k4_0, k4_1, x, y = _rate(kind, constants, parameters, q1 + h * k3_0, q2 + h * k3_1, x1, y1, vx, vy)
    if what != _RATE:
        return False, q1, q2
    q1 += h / 6.0 * (k1_0 + 2.0 * (k2_0 + k3_0) + k4_0)
    q2 += h / 6.0 * (k1_1 + 2.0 * (k2_1 + k3_1) + k4_1)
    return True, q1, q2


@_compiled(_STEPS(types.int64, types.int64, _CONSTANTS, _PARAMETERS, _REFERENCES, *_SPAN))
def rate_loop(
    loop: int,
    kind: int,
    constants: tuple[float, float, float, float],
    parameters: tuple[float, float, float],
    references: tuple[np.ndarray, ...],
    columns: np.ndarray,
    first: int,
    last: int,
) -> tuple[int, bool, bool, int]:
    """:func:`core.kernels.integrate_rate`: Euler on the discrete law or RK4 on the continuous one, over rate ``kind``.

    Nothing is tested afterwards: the third value is False.
    """
    h = constants[3]
    x_ref, y_ref, vx_feed, vy_feed = references
    q1 = columns[0, first]
    q2 = columns[1, first]
    for j in range(first, last):
        x0 = x_ref[j]
        y0 = y_ref[j]
        what, k1_0, k1_1, x, y = _rate(kind, constants, parameters, q1, q2, x0, y0, vx_feed[j], vy_feed[j])
        if what == _RAISED:
            return j - first, True, False, j - first
        columns[2, j] = x
        columns[3, j] = y
        columns[4, j] = x - x0
        columns[5, j] = y - y0
        if what == _UNDEFINED:
            return j - first, True, False, j - first + 1
        if loop == EULER:
            q1 += h * k1_0
            q2 += h * k1_1
        else:
            stepped, q1, q2 = _rk4_stages(kind, constants, parameters, references, (q1, q2), (k1_0, k1_1), j)
            if not stepped:
                return j - first, True, False, j - first + 1
        columns[0, j + 1] = q1
        columns[1, j + 1] = q2
    tipped = last - first + _tip_of_last(constants, references, columns, last)
    return last - first, not (math.isfinite(q1) and math.isfinite(q2)), False, tipped
