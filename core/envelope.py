"""The ideal decay of the tracking error for a run started off its path: |δ(t)| = |δ0|·e^(−K(t−t0)).

With ẋ = J q̇ = ẋ* − Kδ the error obeys δ̇ = −Kδ exactly, so the continuous law (RK4) follows
this envelope to its integration error; Euler (large K·h) and the speed limit part from it.
"""

from __future__ import annotations

import math

import numpy as np

from core.results import _Columns
from core.vocabulary import FloatArray

#: A first error at most this large (m) is a start on the path: the rounding of the inverse kinematics.
ON_PATH_TOLERANCE = 1e-9
#: The envelope is smooth: this many points draw it to the pixel on any plot, however long the run.
CURVE_POINTS = 512


def starts_off_path(dx0: float, dy0: float) -> bool:
    """True when the first error ``(dx0, dy0)`` is more than rounding: the run started off its path."""
    return math.hypot(dx0, dy0) > ON_PATH_TOLERANCE


def envelope_at(t: FloatArray, t0: float, delta0: float, gain: float) -> FloatArray:
    """``delta0·e^(−gain·(t − t0))`` at the times ``t`` (s), for a first error ``delta0`` (m) at ``t0``."""
    values: FloatArray = delta0 * np.exp(-gain * (np.asarray(t, dtype=np.float64) - t0))
    return values


def envelope_curve(t_start: float, t_end: float, delta0: float, gain: float) -> tuple[FloatArray, FloatArray]:
    """The envelope from ``t_start`` to ``t_end`` at :data:`CURVE_POINTS` evenly spaced times, for drawing: ``(t, values)``."""
    t = np.linspace(t_start, t_end, CURVE_POINTS) if t_end > t_start else np.array([t_start])
    return t, envelope_at(t, t_start, delta0, gain)


def ideal_envelope(result: _Columns, gain: float) -> FloatArray:
    """|δ0|·e^(−K(t−t0)) at each sample of ``result`` (a run or a block starting at its first sample), K = ``gain``.

    Empty for an empty run. Example:
        >>> from core import RunResult
        >>> run = RunResult(t=[0.0, 0.1], q1=[0, 0], q2=[1, 1], x=[1, 1], y=[0, 0], dx=[0.03, 0], dy=[0.04, 0])
        >>> ideal_envelope(run, 10.0).round(6).tolist()
        [0.05, 0.018394]
    """
    if not len(result):
        return np.empty(0)
    delta0 = math.hypot(float(result.dx[0]), float(result.dy[0]))
    return envelope_at(result.t, float(result.t[0]), delta0, gain)
