"""Signals derived from a run's samples for plotting: joint rates, tip velocity and |sin q2|, plus finding the sample at t.

Rates are backward differences over each step, ``(q[k] - q[k-1]) / (t[k] - t[k-1])``, given at
``t[k]`` for ``k >= 1``: a forward-Euler run's rate at ``t[k]`` is then exactly the law's ``q̇``
of the step that ended there (up to rounding); an RK4 run's is the step's average. The first
sample has no rate. Computed block by block while a run goes (:class:`RateTracker`) and for a
whole run at once (:func:`rates`), with the same arithmetic, so both draw the same curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core.results import RunResult, SampleBlock
from core.vocabulary import FloatArray


@dataclass(frozen=True)
class Rates:
    """Backward-difference rates at ``t`` (every sample but the first): joint rates (rad/s), tip velocity (m/s)."""

    t: FloatArray
    q1_rate: FloatArray
    q2_rate: FloatArray
    vx: FloatArray
    vy: FloatArray

    def __len__(self) -> int:
        return int(self.t.size)


def _rates(t: FloatArray, q1: FloatArray, q2: FloatArray, x: FloatArray, y: FloatArray) -> Rates:
    """Rates between consecutive samples of these columns (each one longer than the result)."""
    if t.size < 2:
        empty = np.empty(0)
        return Rates(empty, empty, empty, empty, empty)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        dt = np.diff(t)
        return Rates(t[1:], np.diff(q1) / dt, np.diff(q2) / dt, np.diff(x) / dt, np.diff(y) / dt)


def rates(run: RunResult) -> Rates:
    """The joint rates and tip velocity of a whole run.

    Example:
        >>> import numpy as np
        >>> run = RunResult.from_columns([np.array([0.0, 0.5, 1.0]), np.array([0.0, 1.0, 3.0]), *[np.zeros(3)] * 5])
        >>> rates(run).q1_rate.tolist()
        [2.0, 4.0]
    """
    return _rates(run.t, run.q1, run.q2, run.x, run.y)


class RateTracker:
    """Rates of a run that arrives in blocks: each block's rates, the step into it from the last block included."""

    def __init__(self) -> None:
        self._last: tuple[float, float, float, float, float] | None = None

    def reset(self) -> None:
        """A new run: its first sample has no rate."""
        self._last = None

    def push(self, block: SampleBlock) -> Rates:
        """The rates at every sample of ``block`` that has a sample before it."""
        columns = [block.t, block.q1, block.q2, block.x, block.y]
        if not len(block):
            return _rates(*(np.empty(0) for _ in columns))
        if self._last is not None:
            columns = [np.concatenate(([last], column)) for last, column in zip(self._last, columns, strict=True)]
        self._last = (
            float(block.t[-1]),
            float(block.q1[-1]),
            float(block.q2[-1]),
            float(block.x[-1]),
            float(block.y[-1]),
        )
        return _rates(*columns)


def sample_at(t: FloatArray, time: float) -> int:
    """The index of the last sample at or before ``time`` (the first one before the run starts).

    Example:
        >>> import numpy as np
        >>> sample_at(np.array([0.0, 0.1, 0.2]), 0.15), sample_at(np.array([0.0, 0.1, 0.2]), -1.0)
        (1, 0)
    """
    if not t.size:
        raise ValueError("a run with no samples has no sample at any time")
    if math.isnan(time):
        return 0
    index = int(np.searchsorted(t, time, side="right")) - 1
    return min(max(index, 0), int(t.size) - 1)
