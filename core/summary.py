"""One line per run for studies: status, stop time, max, RMS and final tracking error, settling time, largest joint rate.

Settling time, precisely: the error |δ| of a run settles at the first sample after which it
stays below its band for every later sample of the run; the settling time is that sample's
time minus the run's first time. The band is a tolerance in metres when one is given (a study's
or ``twolink sweep --tolerance``), else ``max(SETTLING_SHARE · |δ0|, SETTLING_FLOOR)`` (|δ0|:
the error of the first sample). 0 when |δ| is inside the band from the start (a run on its
path), NaN when it ends outside it or the run did not finish (any status but ok).

The largest joint rate is the largest of |q̇1| and |q̇2| over the run, each rate the backward
difference of one step (:func:`core.derived.rates`: exactly the law's rate for Euler, the step's
average for RK4); NaN for a run of fewer than two samples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from core.checks import checked_number, shown
from core.derived import rates
from core.errors import ArgError
from core.results import RunResult
from core.vocabulary import RunStatus

#: The settling band without a tolerance is this share of the first sample's error (the usual 2 % band) ...
SETTLING_SHARE = 0.02
#: ... and never narrower than this (m): a run started on its path has |δ0| of a few 1e-16 m.
SETTLING_FLOOR = 1e-6
#: The summary CSV's columns after the swept parameters' (see :meth:`RunSummary.row`); new ones go at the end.
SUMMARY_COLUMNS = (
    "status",
    "samples",
    "stop_time",
    "max_error",
    "rms_error",
    "settling_time",
    "final_error",
    "max_joint_rate",
)
#: The figures a study can plot, by their field names.
METRICS = ("max_error", "rms_error", "final_error", "settling_time", "max_joint_rate")
#: The figures a summary may lack (``None``): a study saved before they existed (a version 3 session) has none.
LATER_FIGURES = ("final_error", "max_joint_rate")


@dataclass(frozen=True)
class RunSummary:
    """What a study shows of one run: ``status``, ``samples``, ``stop_time`` (s, the last sample's t), ``max_error``
    and ``rms_error`` (m, of |δ| over the samples), ``settling_time`` (s, see the module; NaN: not settled),
    ``final_error`` (m, |δ| of the last sample) and ``max_joint_rate`` (rad/s, see the module).

    NaN for the times and errors of a run without samples; ``None`` for a figure of
    :data:`LATER_FIGURES` that the file the summary was read from did not hold.
    """

    status: RunStatus
    samples: int
    stop_time: float
    max_error: float
    rms_error: float
    settling_time: float
    final_error: float | None = None
    max_joint_rate: float | None = None

    def row(self) -> list[str]:
        """The values of :data:`SUMMARY_COLUMNS` as CSV text, floats at full precision (``repr``; empty: not held)."""
        numbers = (self.stop_time, self.max_error, self.rms_error, self.settling_time, *self.later())
        return [
            str(self.status),
            str(self.samples),
            *("" if value is None else repr(float(value)) for value in numbers),
        ]

    def later(self) -> tuple[float | None, ...]:
        """The figures of :data:`LATER_FIGURES`, in order."""
        return tuple(getattr(self, name) for name in LATER_FIGURES)

    def metric(self, name: str) -> float | None:
        """The figure ``name`` (one of :data:`METRICS`)."""
        if name not in METRICS:
            raise ArgError(f"A study's metric is one of {', '.join(METRICS)}, not {shown(name)}.")
        value: float | None = getattr(self, name)
        return value


def same_summary(first: RunSummary, second: RunSummary) -> bool:
    """True when two summaries hold the same values, NaN (not settled, no samples) equal to NaN.

    A figure one of them does not hold (``None``, from an older file) is not compared.
    """
    for entry in fields(RunSummary):
        a, b = getattr(first, entry.name), getattr(second, entry.name)
        if a is None or b is None:
            continue
        if a != b and not (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)):
            return False
    return True


def settling_tolerance(tolerance: float | None) -> float | None:
    """``tolerance`` checked (a positive number of metres), or ``None`` for the band of the first sample's error."""
    if tolerance is None:
        return None
    return checked_number("the settling tolerance", tolerance, positive=True, unit="m")


def settling_time(t: np.ndarray, error: np.ndarray, tolerance: float | None = None) -> float:
    """Time from ``t[0]`` to the first sample after which ``error`` stays inside the settling band (NaN: never).

    The band is ``tolerance`` (m) when given, else the module's band of the first sample's error.

    Example:
        >>> settling_time(np.arange(4.0), np.array([0.5, 0.2, 0.05, 0.01]), tolerance=0.1)
        2.0
    """
    if error.size == 0:
        return math.nan
    band = max(SETTLING_SHARE * float(error[0]), SETTLING_FLOOR) if tolerance is None else tolerance
    outside = np.flatnonzero(~(error < band))
    if outside.size == 0:
        return 0.0
    settled = int(outside[-1]) + 1
    return float(t[settled] - t[0]) if settled < error.size else math.nan


def largest_joint_rate(run: RunResult) -> float:
    """The largest |q̇| of either joint over ``run`` (rad/s), from the backward differences; NaN below two samples."""
    joint_rates = rates(run)
    if not len(joint_rates):
        return math.nan
    with np.errstate(invalid="ignore"):
        return float(max(np.max(np.abs(joint_rates.q1_rate)), np.max(np.abs(joint_rates.q2_rate))))


def summarize(run: RunResult, tolerance: float | None = None) -> RunSummary:
    """The :class:`RunSummary` of ``run``; ``tolerance`` (m) is the settling band (``None``: see the module).

    Example:
        >>> from core import Arm, Reference, simulate
        >>> ref = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0, 1, 0.001)
        >>> line = summarize(simulate(Arm(1.0, 0.8), ref, vmax=1.0, gain=10.0, start_offset=(0.05, 0.0)))
        >>> line.status, line.samples, line.stop_time, round(line.max_error, 6), round(line.settling_time, 3)
        (<RunStatus.OK: 'ok'>, 1001, 1.0, 0.05, 0.392)
        >>> round(summarize(simulate(Arm(1.0, 0.8), ref, 1.0, 10.0, start_offset=(0.05, 0.0)), 0.001).settling_time, 3)
        0.392
    """
    if not isinstance(run, RunResult):
        raise ArgError(f"summarize needs a run (RunResult), got {shown(run)}.")
    band = settling_tolerance(tolerance)
    if len(run) == 0:
        return RunSummary(run.status, 0, math.nan, math.nan, math.nan, math.nan, math.nan, math.nan)
    error = run.error_norm
    with np.errstate(over="ignore"):  # |δ| near the float range's end: an infinite RMS, never a warning
        rms = float(np.sqrt(np.mean(np.square(error))))
    settled = settling_time(run.t, error, band) if run.ok else math.nan
    return RunSummary(
        run.status,
        len(run),
        float(run.t[-1]),
        float(np.max(error)),
        rms,
        settled,
        float(error[-1]),
        largest_joint_rate(run),
    )
