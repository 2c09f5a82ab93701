"""The 2019 original's numbers without Octave or twolink: its formulas and its Simulink model's ode1 loop, in numpy.

Written from the original's code (``get_signals.m``, ``pos2angle.m``, ``invert_J.m``, the clamp in
``prepare_simulation.m``) and its model's configuration (ode1 at ``h_step``, From Workspace blocks
with linear interpolation and linear extrapolation, K = diag(10, 10)). Nothing here imports
twolink, so a test that compares ``app.api`` with it compares two independent implementations.
The run ends at the last grid time at or before the signal's last sample (twolink's choice; see
docs/python-api.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

GAIN = 10.0
MAX_H_STEP = 0.01


@dataclass(frozen=True)
class OriginalRun:
    """What the original's ``start_simulation`` returns for one run, plus the struct fields the tests look at."""

    t: np.ndarray
    q1: np.ndarray
    q2: np.ndarray
    x: np.ndarray
    y: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    xstar: np.ndarray
    xstardot: np.ndarray
    h_step: float


def get_signals(h_step: float, t: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``xstar = [t x y]`` and ``xstardot``: forward differences over ``h_step``, backward at the last, 0 for one."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    if xs.size > 1:
        xsd = np.append(np.diff(xs) / h_step, (xs[-1] - xs[-2]) / h_step)
        ysd = np.append(np.diff(ys) / h_step, (ys[-1] - ys[-2]) / h_step)
    else:
        xsd, ysd = np.zeros(1), np.zeros(1)
    return np.column_stack((t, xs, ys)), np.column_stack((t, xsd, ysd))


def pos2angle(x: float, y: float, l1: float, l2: float) -> tuple[float, float]:
    """The original's closed-form inverse kinematics, term by term (q1 = 2 atan(num/den), in [-pi, pi])."""
    square = (
        -(l1**4)
        + 2 * l1**2 * l2**2
        + 2 * l1**2 * x**2
        + 2 * l1**2 * y**2
        - l2**4
        + 2 * l2**2 * x**2
        + 2 * l2**2 * y**2
        - x**4
        - 2 * x**2 * y**2
        - y**4
    )
    num = 2 * l1 * y + math.sqrt(square)
    den = l1**2 + 2 * l1 * x - l2**2 + x**2 + y**2
    ratio = num / den if den != 0.0 else math.copysign(math.inf, num)  # MATLAB: x/0 = Inf
    inner = -(l1**2) + 2 * l1 * l2 - l2**2 + x**2 + y**2
    outer = l1**2 + 2 * l1 * l2 + l2**2 - x**2 - y**2
    return 2 * math.atan(ratio), -2 * math.atan(math.sqrt(inner * outer) / inner)


def from_workspace(table: np.ndarray, at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Columns 2 and 3 of ``table`` read at the times ``at``: linear interpolation, linear extrapolation."""
    times = table[:, 0]
    columns = []
    for k in (1, 2):
        values = table[:, k]
        if times.size == 1:
            columns.append(np.full(at.size, values[0]))
            continue
        read = np.interp(at, times, values)
        last_slope = (values[-1] - values[-2]) / (times[-1] - times[-2])
        after = at > times[-1]
        read[after] = values[-1] + (at[after] - times[-1]) * last_slope
        columns.append(read)
    return columns[0], columns[1]


def ode1(
    l1: float, l2: float, h: float, times: np.ndarray, xstar: np.ndarray, xstardot: np.ndarray, q1: float, q2: float
) -> tuple[np.ndarray, ...]:
    """The model's fixed-step forward Euler: at each time the outputs, then q += h J^-1 (x*' - K (x - x*))."""
    x_ref, y_ref = from_workspace(xstar, times)
    vx_ref, vy_ref = from_workspace(xstardot, times)
    rows = []
    for k in range(times.size):
        x = l1 * math.cos(q1) + l2 * math.cos(q1 + q2)
        y = l1 * math.sin(q1) + l2 * math.sin(q1 + q2)
        rows.append((q1, q2, x, y, x - x_ref[k], y - y_ref[k]))
        s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
        jacobian = np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
        control = np.array([vx_ref[k] - GAIN * (x - x_ref[k]), vy_ref[k] - GAIN * (y - y_ref[k])])
        q_rate = np.linalg.inv(jacobian) @ control
        q1, q2 = q1 + h * q_rate[0], q2 + h * q_rate[1]
    return tuple(np.array(column) for column in zip(*rows, strict=True))


def original_run(
    t: np.ndarray, xs: np.ndarray, ys: np.ndarray, h_step: float, l1: float = 1.0, l2: float = 0.8
) -> OriginalRun:
    """prepare_simulation('OFFLINE_GIVEN', 'NO_PLOT', ...) then start_simulation, for the signal ``xs, ys`` at times ``t``
    (``t`` is ``tmin:h_step:tmax``); the step is clamped to 0.01 s after the signal is made, as the original does."""
    xstar, xstardot = get_signals(h_step, t, xs, ys)
    q1, q2 = pos2angle(float(xs[0]), float(ys[0]), l1, l2)
    h = min(h_step, MAX_H_STEP)
    steps = math.floor((t[-1] - t[0]) / h + 1e-9)
    times = t[0] + np.arange(steps + 1) * h  # Simulink's fixed-step times
    columns = ode1(l1, l2, h, times, xstar, xstardot, q1, q2)
    return OriginalRun(times, *columns, xstar=xstar, xstardot=xstardot, h_step=h)
