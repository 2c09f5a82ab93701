"""Run results: t, q1, q2, x, y, dx, dy per run, with the parameters and the status that ended it."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any

import numpy as np

from core.checks import checked_choice, link_length, number_array, positive_number, real_number, shown
from core.errors import ArgError, ArgValueError
from core.law import Law, is_law, parse_law
from core.vocabulary import EdgePolicy, Elbow, FloatArray, Mode, RunStatus, Solver

COLUMNS: tuple[str, ...] = ("t", "q1", "q2", "x", "y", "dx", "dy")
#: The O(samples) summaries of a run: each is computed on first use and kept with the run.
SUMMARIES: tuple[str, ...] = ("max_error", "max_abs_dx", "max_abs_dy")
_CHOICES = (("mode", Mode), ("status", RunStatus), ("solver", Solver), ("elbow", Elbow), ("edge", EdgePolicy))
#: The parameters a run records, with their units: each NaN (not recorded: a results CSV) or the simulator's value.
_PARAMETER_UNITS = (("l1", "m"), ("l2", "m"), ("vmax", "m/s"), ("h", "s"), ("gain", "1/s"))


def recorded_parameter(name: str, value: object, unit: str) -> float:
    """A parameter as a run records it: NaN when not recorded, else what the simulator accepts (ARG_ERROR otherwise).

    Example:
        >>> recorded_parameter("l1", 1, "m"), recorded_parameter("h", math.nan, "s")
        (1.0, nan)
    """
    number = real_number(name, value)  # text, None, a bool, an integer beyond the floats: ARG_ERROR
    if math.isnan(number):
        return math.nan
    return link_length(name, number) if unit == "m" else positive_number(name, number, unit)


_FLOAT64 = np.dtype(np.float64)  # numpy's own float64 arrays share it: an identity test, before comparing


def frozen_column(values: object, name: str = "column") -> FloatArray:
    """``values`` as a read-only float64 vector; one that already is one is shared, anything else copied.

    Copying means a caller's own array is never made read-only behind its back. ARG_ERROR when they are not numbers.
    """
    if (
        isinstance(values, np.ndarray)
        and (values.dtype is _FLOAT64 or values.dtype == np.float64)
        and values.ndim == 1
        and not values.flags.writeable
    ):
        return values
    array = np.array(number_array(name, values), dtype=np.float64).reshape(-1)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class _Columns:
    """The seven columns of samples (:data:`COLUMNS`), and what they say about tracking."""

    t: FloatArray
    q1: FloatArray
    q2: FloatArray
    x: FloatArray
    y: FloatArray
    dx: FloatArray
    dy: FloatArray

    def __len__(self) -> int:
        return int(self.t.size)

    @property
    def x_ref(self) -> FloatArray:
        """``x*`` at each sample, as the samples record it (``x - dx``)."""
        return self.x - self.dx

    @property
    def y_ref(self) -> FloatArray:
        """``y*`` at each sample, as the samples record it (``y - dy``)."""
        return self.y - self.dy

    @property
    def error_norm(self) -> FloatArray:
        """``|δ|`` at each sample, in metres (inf where dx, dy are near the ends of the float range)."""
        with np.errstate(over="ignore"):
            norm: FloatArray = np.hypot(self.dx, self.dy)
        return norm


@dataclass(frozen=True, eq=False)
class SampleBlock(_Columns):
    """Consecutive samples of a run (views, read-only by convention): what the frame loop hands on each frame."""

    @classmethod
    def from_rows(cls, rows: np.ndarray[Any, np.dtype[np.float64]]) -> SampleBlock:
        """From an ``(n, 7)`` array in :data:`COLUMNS` order."""
        rows = number_array("rows", rows)
        if rows.ndim != 2 or rows.shape[1] != len(COLUMNS):
            raise ArgError(f"rows must be an (n, {len(COLUMNS)}) array of samples, found shape {rows.shape}.")
        t, q1, q2, x, y, dx, dy = (rows[:, i] for i in range(len(COLUMNS)))
        return cls(t, q1, q2, x, y, dx, dy)


@dataclass(frozen=True, eq=False)
class RunResult(_Columns):
    """One run: seven float64 columns of equal length and the parameters that produced them.

    ``dx = x - x*`` and ``dy = y - y*`` are the tracking error. ``status`` is
    :attr:`RunStatus.OK`, :attr:`RunStatus.STOPPED` or the error code that ended the run,
    with ``message`` saying why. ``edge`` is the edge policy of a live run, ``law`` the control law
    (:mod:`core.law`; ``None`` where it is not recorded, as in a results CSV).
    """

    mode: Mode = Mode.GIVEN
    l1: float = math.nan
    l2: float = math.nan
    vmax: float = math.nan
    h: float = math.nan
    gain: float = math.nan
    solver: Solver | None = None
    elbow: Elbow | None = None
    status: RunStatus = RunStatus.OK
    message: str = ""
    edge: EdgePolicy | None = None
    law: Law | None = None

    def __post_init__(self) -> None:
        lengths = set()
        for name in COLUMNS:
            values = getattr(self, name)
            array = frozen_column(values, name)
            if array is not values:  # the simulator's columns are final already
                object.__setattr__(self, name, array)
            lengths.add(array.size)
        if len(lengths) > 1:
            raise ArgValueError(f"RunResult columns differ in length: {sorted(lengths)}")
        # Text from a caller becomes the vocabulary's member (the core passes members already); "" is none.
        for name, kind in _CHOICES:
            value = getattr(self, name)
            if value is not None and not isinstance(value, kind):
                empty = isinstance(value, str) and not value
                object.__setattr__(self, name, None if empty else checked_choice(name, value, kind))
        for name, unit in _PARAMETER_UNITS:
            value = getattr(self, name)
            if type(value) is not float or not math.isnan(value):  # NaN, the default, needs no check
                object.__setattr__(self, name, recorded_parameter(name, value, unit))
        if not isinstance(self.message, str):
            raise ArgError(f"message must be text, found {shown(self.message)}.")
        if self.law is not None and not is_law(self.law):  # its text form ("dls:0.05") becomes the law
            object.__setattr__(self, "law", parse_law(self.law))

    @property
    def ok(self) -> bool:
        """True when the run reached its end without an error."""
        return self.status is RunStatus.OK

    @property
    def failed(self) -> bool:
        """True when an error ended the run (not when it finished or was stopped by the user)."""
        return self.status.failed

    @property
    def duration(self) -> float:
        """Simulated time covered, in seconds (0 for fewer than two samples)."""
        return float(self.t[-1]) - float(self.t[0]) if self.t.size >= 2 else 0.0  # floats: inf, never a warning

    @cached_property
    def max_error(self) -> float:
        """Largest ``|δ|`` over the run (0 for an empty run); computed once, the columns never change."""
        return float(np.max(self.error_norm)) if self.t.size else 0.0

    @cached_property
    def max_abs_dx(self) -> float:
        """Largest ``|δx|`` over the run; computed once."""
        return float(np.max(np.abs(self.dx))) if self.t.size else 0.0

    @cached_property
    def max_abs_dy(self) -> float:
        """Largest ``|δy|`` over the run; computed once."""
        return float(np.max(np.abs(self.dy))) if self.t.size else 0.0

    def with_status(self, status: RunStatus | str, message: str) -> RunResult:
        """A copy marked as ended by ``status`` (an error code, or stopped) with ``message``."""
        copy = replace(self, status=checked_choice("status", status, RunStatus), message=message)
        # The same columns: the summaries already computed hold for the copy (cached_property keeps them here).
        for name in SUMMARIES:
            if name in self.__dict__:
                copy.__dict__[name] = self.__dict__[name]
        return copy

    def same_as(self, other: RunResult) -> bool:
        """True when ``other`` has exactly the same seven columns (bit for bit) and status: a faithful replay."""
        if not isinstance(other, RunResult):
            raise ArgError(f"same_as compares with a RunResult, got {shown(other)}.")
        return self.status == other.status and all(
            np.array_equal(getattr(self, name), getattr(other, name)) for name in COLUMNS
        )

    def columns(self) -> np.ndarray[Any, np.dtype[np.float64]]:
        """The seven columns as an ``(n, 7)`` array, in CSV order."""
        return np.column_stack([getattr(self, name) for name in COLUMNS]) if len(self) else np.empty((0, 7))

    @classmethod
    def from_columns(cls, columns: Sequence[FloatArray], **metadata: Any) -> RunResult:
        """A run from its seven columns in :data:`COLUMNS` order, and its metadata."""
        try:
            t, q1, q2, x, y, dx, dy = columns
        except (TypeError, ValueError):
            raise ArgError(
                f"from_columns needs the {len(COLUMNS)} columns {', '.join(COLUMNS)}, found {shown(columns)}."
            ) from None
        return cls(t, q1, q2, x, y, dx, dy, **metadata)

    @classmethod
    def empty(cls, **metadata: Any) -> RunResult:
        """A run with no samples (a run that failed before its first step)."""
        return cls.from_columns([np.empty(0)] * len(COLUMNS), **metadata)
