"""One line per run for studies: status, stop time, max and RMS tracking error, settling time (:func:`summarize`).

Settling time, precisely: the error |δ| of a run settles at the first sample after which it
stays below the band ``max(SETTLING_SHARE · |δ0|, SETTLING_FLOOR)`` for every later sample
of the run (|δ0|: the error of its first sample); the settling time is that sample's time
minus the run's first time. 0 when |δ| is inside the band from the start (a run on its
path), NaN when it ends outside it or the run did not finish (any status but ok).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core.checks import shown
from core.errors import ArgError
from core.results import RunResult
from core.vocabulary import RunStatus

#: The settling band is this share of the first sample's error (the usual 2 % band) ...
SETTLING_SHARE = 0.02
#: ... and never narrower than this (m): a run started on its path has |δ0| of a few 1e-16 m.
SETTLING_FLOOR = 1e-6
#: The summary CSV's columns after the swept parameters' (see :meth:`RunSummary.row`).
SUMMARY_COLUMNS = ("status", "samples", "stop_time", "max_error", "rms_error", "settling_time")


@dataclass(frozen=True)
class RunSummary:
    """What a study shows of one run: ``status``, ``samples``, ``stop_time`` (s, the last sample's t), ``max_error``
    and ``rms_error`` (m, of |δ| over the samples), ``settling_time`` (s, see the module; NaN: not settled).

    NaN for the times and errors of a run without samples.
    """

    status: RunStatus
    samples: int
    stop_time: float
    max_error: float
    rms_error: float
    settling_time: float

    def row(self) -> list[str]:
        """The values of :data:`SUMMARY_COLUMNS` as CSV text, floats at full precision (``repr``)."""
        numbers = (self.stop_time, self.max_error, self.rms_error, self.settling_time)
        return [str(self.status), str(self.samples), *(repr(float(value)) for value in numbers)]


def settling_time(t: np.ndarray, error: np.ndarray) -> float:
    """Time from ``t[0]`` to the first sample after which ``error`` stays inside the settling band (NaN: never)."""
    if error.size == 0:
        return math.nan
    band = max(SETTLING_SHARE * float(error[0]), SETTLING_FLOOR)
    outside = np.flatnonzero(~(error < band))
    if outside.size == 0:
        return 0.0
    settled = int(outside[-1]) + 1
    return float(t[settled] - t[0]) if settled < error.size else math.nan


def summarize(run: RunResult) -> RunSummary:
    """The :class:`RunSummary` of ``run``.

    Example:
        >>> from core import Arm, Reference, simulate
        >>> ref = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0, 1, 0.001)
        >>> line = summarize(simulate(Arm(1.0, 0.8), ref, vmax=1.0, gain=10.0, start_offset=(0.05, 0.0)))
        >>> line.status, line.samples, line.stop_time, round(line.max_error, 6), round(line.settling_time, 3)
        (<RunStatus.OK: 'ok'>, 1001, 1.0, 0.05, 0.392)
    """
    if not isinstance(run, RunResult):
        raise ArgError(f"summarize needs a run (RunResult), got {shown(run)}.")
    if len(run) == 0:
        return RunSummary(run.status, 0, math.nan, math.nan, math.nan, math.nan)
    error = run.error_norm
    with np.errstate(over="ignore"):  # |δ| near the float range's end: an infinite RMS, never a warning
        rms = float(np.sqrt(np.mean(np.square(error))))
    settled = settling_time(run.t, error) if run.ok else math.nan
    return RunSummary(run.status, len(run), float(run.t[-1]), float(np.max(error)), rms, settled)
