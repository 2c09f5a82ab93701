"""Reference signals x*(t), y*(t): uniform samples with step h and their feed-forward speed (the forward difference)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import InitVar, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from core.arm import Arm
from core.bounded import read_bounded
from core.checks import file_path, finite_number, number_array, positive_number, run_size_problem, shown
from core.errors import (
    ERROR_CLASSES,
    ArgError,
    FileError,
    FileFormatError,
    FirstPointNotReachableError,
    InfiniteSignalError,
    InvalidInputSizeError,
    MaxSpeedExceededError,
    PointNotReachableError,
    SimulationError,
)
from core.expression import evaluate_expression
from core.reference_csv import reference_rows
from core.vocabulary import BoolArray, FloatArray, RunStatus

if TYPE_CHECKING:  # pragma: no cover - typing only
    from core.results import RunResult

Samples = Sequence[float] | FloatArray

#: The largest reference CSV read (bytes): 10,000,000 samples, the most a run may hold, take under 800 MB
#: at full precision. A larger file (or a device, an endless pipe) is refused before it is read whole.
MAX_REFERENCE_CSV_BYTES = 1 << 30
_REFERENCE_ADVICE = "resample the reference at a larger step, or cut it into shorter files."
# Strokes are resampled on 0, h, 2h, ...: their last sample within this (relative) of a step is kept.
_GRID_TOLERANCE = 1e-9
# Retimed strokes aim just under vmax so rounding never tips a sample over it.
RETIME_MARGIN = 0.99
# MATLAB's colon counts the end point when it is this close (relative) to a whole number of steps.
_COLON_TOLERANCE = 2.0 * np.finfo(float).eps
# A table whose times are this close (relative) to h apart is on the grid of h: read as it is.
_ON_GRID_TOLERANCE = 1e-9


def _colon_plan(tmin: float, tmax: float, h: float) -> tuple[int, float]:
    """How many samples MATLAB's ``tmin:h:tmax`` has, and the value of its last one."""
    tmin = finite_number("tmin", tmin)
    tmax = finite_number("tmax", tmax)
    h = positive_number("h", h, "s")
    if tmax <= tmin:
        raise ArgError(f"tmax ({tmax:g} s) must be greater than tmin ({tmin:g} s).")
    steps = (tmax - tmin) / h
    problem = run_size_problem(steps + 1.0)
    if problem is not None:
        raise ArgError(f"tmin:h:tmax = {tmin:g}:{h:g}:{tmax:g} describes {problem}.")
    whole = math.floor(steps + 0.5)
    end = tmin + whole * h
    if abs(end - tmax) < _COLON_TOLERANCE * max(abs(tmin), abs(tmax)):
        return whole + 1, tmax
    if end > tmax:
        return whole, tmin + (whole - 1) * h
    return whole + 1, end


def sample_count(tmin: float, tmax: float, h: float) -> int:
    """Number of samples in MATLAB's ``tmin:h:tmax``, counted as MATLAB counts them.

    Example:
        >>> sample_count(0, 0.3, 0.1), sample_count(-0.1, 1, 0.001), sample_count(0, 1 - 1e-12, 0.001)
        (4, 1101, 1000)
    """
    return _colon_plan(tmin, tmax, h)[0]


def colon(tmin: float, h: float, tmax: float) -> FloatArray:
    """MATLAB's ``tmin:h:tmax``, value for value: the first half counted up from ``tmin``, the second
    down from the last sample, which is ``tmax`` itself when ``tmax`` is on the grid.

    Example (as MATLAB: the third sample is 0.3 - 0.1, the last exactly 0.3):
        >>> colon(0.0, 0.1, 0.3).tolist()
        [0.0, 0.1, 0.19999999999999998, 0.3]
    """
    count, end = _colon_plan(tmin, tmax, h)
    start = float(tmin)
    if count == 1:
        return np.array([start])
    values = np.empty(count)
    middle = (count - 1) // 2
    rising = np.arange(middle + 1, dtype=np.float64)
    values[: middle + 1] = start + rising * h
    falling = np.arange(middle, -1, -1, dtype=np.float64)
    values[count - 1 - middle :] = end - falling * h
    if 2 * middle == count - 1:  # an odd count: the middle sample halfway between the ends
        values[middle] = (start + end) / 2.0
    return values


def _time_grid(tmin: float, n: int, h: float) -> FloatArray:
    """``tmin + k h`` for ``k < n`` (a grid that is not MATLAB's colon: strokes, samples given without tmax)."""
    problem = run_size_problem(n)
    if problem is not None:
        raise ArgError(f"The reference describes {problem}.")
    return np.asarray(tmin + np.arange(n) * h, dtype=np.float64)


def _vector(name: str, values: object) -> FloatArray:
    """``values`` as a flat float64 array; ARG_ERROR when they are not numbers."""
    return number_array(name, values).reshape(-1)


def _retimed_times(when: FloatArray, x: FloatArray, y: FloatArray, vmax: float) -> FloatArray:
    """``when`` with each segment faster than ``vmax`` on either axis stretched to just under it."""
    vmax = positive_number("vmax", vmax, "m/s")
    # A vmax near 0 (or points near the ends of the float range) stretches the times to inf: refused by the caller.
    with np.errstate(over="ignore", invalid="ignore"):
        needed = np.maximum(np.abs(np.diff(x)), np.abs(np.diff(y))) / (vmax * RETIME_MARGIN)
        stretched: FloatArray = when[0] + np.concatenate(([0.0], np.cumsum(np.maximum(np.diff(when), needed))))
    return stretched


def forward_difference(values: FloatArray, h: float) -> FloatArray:
    """The original's derivative: forward difference, backward at the last sample, 0 for one sample.

    Samples too far apart for the step (a difference beyond the float range) give an infinite speed.
    """
    speed = np.zeros_like(values)
    if values.size >= 2:
        with np.errstate(over="ignore"):
            speed[:-1] = np.diff(values) / h
        speed[-1] = speed[-2]
    return speed


def _read_like_from_workspace(times: FloatArray, values: FloatArray, at: FloatArray) -> FloatArray:
    """``values`` sampled at ``times`` (increasing), read at ``at`` as Simulink's From Workspace block reads a table
    with linear interpolation and linear extrapolation: a straight line between samples, the first or last
    segment continued beyond the ends (a single sample holds its value).

    Example:
        >>> _read_like_from_workspace(np.array([0.0, 0.2]), np.array([1.0, 2.0]), np.array([0.1, 0.3])).tolist()
        [1.5, 2.5]
    """
    if times.size == 1:
        return np.full(at.shape, float(values[0]))
    read = np.interp(at, times, values)
    before, after = at < times[0], at > times[-1]
    read[before] = values[0] + (at[before] - times[0]) * ((values[1] - values[0]) / (times[1] - times[0]))
    read[after] = values[-1] + (at[after] - times[-1]) * ((values[-1] - values[-2]) / (times[-1] - times[-2]))
    return read


def _workspace_table(name: str, table: object) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The columns ``t``, then two values, of a ``[t a b]`` table (``(n, 3)``), each finite, ``t`` increasing."""
    array = number_array(name, table)
    if array.ndim != 2 or array.shape[1] != 3 or array.shape[0] == 0:
        raise InvalidInputSizeError(f"{name} must be a table of rows [t a b], shape (n, 3); got shape {array.shape}.")
    t = _reference_column(f"{name} t", array[:, 0])
    first, second = (_reference_column(f"{name} column {k}", array[:, k], t) for k in (1, 2))
    backwards = np.flatnonzero(~(np.diff(t) > 0.0))
    if backwards.size:
        k = int(backwards[0]) + 1
        raise ArgError(f"The times of {name} must increase: t = {t[k]:g} s at row {k + 1} follows {t[k - 1]:g} s.")
    return t, first, second


def _on_grid(t: FloatArray, h: float) -> bool:
    """True when the times ``t`` are ``h`` apart (a single sample is on every grid)."""
    return bool(np.all(np.abs(np.diff(t) - h) <= _ON_GRID_TOLERANCE * h))


def _reference_column(name: str, values: object, t: FloatArray | None = None) -> FloatArray:
    """One of a reference's t, x, y: a vector of finite numbers, copied (ARG_ERROR, INFINITE_SIGNAL_ERROR).

    ``t`` (the reference's times, for x and y) names the time of a sample that is not finite.
    """
    array = np.array(number_array(name, values), dtype=np.float64)
    if array.ndim != 1:
        raise ArgError(f"{name} must be a vector of samples, found an array of shape {array.shape}.")
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        k = int(bad[0])
        when = f" (t = {t[k]:.6g} s)" if t is not None and k < t.size else ""
        raise InfiniteSignalError(
            f"{name} is not finite ({array[k]}) at sample {k + 1}{when}: every sample must be a finite number."
        )
    return array


def _checked_arm(arm: object) -> Arm:
    if not isinstance(arm, Arm):
        raise ArgError(f"arm must be an Arm, got {shown(arm)}.")
    return arm


@dataclass(frozen=True)
class Violation:
    """The first place a reference breaks a rule of the arm: where, what, and a sentence saying so."""

    code: RunStatus
    index: int
    t: float
    x: float
    y: float
    value: float
    message: str

    def to_error(self, partial: RunResult | None = None) -> SimulationError:
        """The exception a run raises for this violation."""
        return ERROR_CLASSES[self.code](self.message, partial)


def first_point_violation(arm: Arm, x: float, y: float, t: float = 0.0) -> Violation | None:
    """FIRST_POINT_NOT_REACHABLE_ERROR when a path starting at ``(x, y)`` starts outside the ring, else ``None``."""
    if arm.reachable(x, y):
        return None
    r = math.hypot(x, y)
    return Violation(
        FirstPointNotReachableError.code,
        0,
        t,
        x,
        y,
        r,
        f"First point ({shown(x, 2)}, {shown(y, 2)}) is outside the reachable ring {arm.describe_ring()} (r = {shown(r, 3)} m): "
        "move the curve inside the ring or change l1 and l2.",
    )


@dataclass(frozen=True, eq=False)
class Reference:
    """Uniform samples ``t, x, y`` (step ``h``) of a desired tip path, and its speed ``vx, vy``.

    ``source`` says where it came from (``"expression"``, ``"csv"``, ``"stroke"``,
    ``"samples"``) for the GUI and for sessions. ``vx, vy`` are the feed-forward speed the
    runs use and the speed checks judge: the forward difference of ``x, y`` at ``h``, unless
    given as ``feed_forward=(vx, vy)`` (one value per sample, as :meth:`from_workspace` gives
    them). A given feed-forward is the reference's own: :meth:`retimed` and the session's
    samples (:class:`core.inputs.SamplesInput`) keep ``t, x, y`` only, so their speed is the
    forward difference again.
    """

    t: FloatArray
    x: FloatArray
    y: FloatArray
    h: float
    source: str = "samples"
    feed_forward: InitVar[tuple[Samples, Samples] | None] = None
    vx: FloatArray = field(init=False, repr=False)
    vy: FloatArray = field(init=False, repr=False)
    # The first violation for each (l1, l2, vmax): a reference never changes, and the window
    # checks it before a run that checks it again.
    _check_cache: dict[tuple[float, float, float], Violation | None] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __post_init__(self, feed_forward: tuple[Samples, Samples] | None) -> None:
        object.__setattr__(self, "h", positive_number("h", self.h, "s"))
        if not isinstance(self.source, str):
            raise ArgError(f"source must be text, found {shown(self.source)}.")
        for name in ("t", "x", "y"):
            array = _reference_column(name, getattr(self, name), None if name == "t" else self.t)
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        if not self.t.size == self.x.size == self.y.size:
            raise InvalidInputSizeError(
                f"t, x and y must have the same length: t has {self.t.size}, x {self.x.size}, y {self.y.size}."
            )
        if self.t.size == 0:
            raise InvalidInputSizeError("The reference is empty: give at least one sample.")
        backwards = np.flatnonzero(~(np.diff(self.t) > 0.0))
        if backwards.size:
            k = int(backwards[0]) + 1
            lost = self.t[k - 1] + self.h == self.t[k - 1]
            hint = f" (at times this large a step of h = {self.h:g} s is lost to rounding)" if lost else ""
            raise ArgError(
                f"t must increase from one sample to the next: t = {self.t[k]:g} s at sample {k + 1} follows "
                f"{self.t[k - 1]:g} s{hint}."
            )
        vx, vy = self._speeds(feed_forward)
        for axis, speed in (("x", vx), ("y", vy)):
            fast = np.flatnonzero(~np.isfinite(speed))
            if fast.size:
                k = int(fast[0])
                raise InfiniteSignalError(
                    f"The speed along {axis} is not finite at sample {k + 1} (t = {self.t[k]:g} s): consecutive "
                    f"samples are too far apart for the step h = {self.h:g} s."
                )
        vx.setflags(write=False)
        vy.setflags(write=False)
        object.__setattr__(self, "vx", vx)
        object.__setattr__(self, "vy", vy)

    def _speeds(self, feed_forward: tuple[Samples, Samples] | None) -> tuple[FloatArray, FloatArray]:
        """The feed-forward speed: ``feed_forward`` checked (one finite value per sample), else the forward difference."""
        if feed_forward is None:
            return forward_difference(self.x, self.h), forward_difference(self.y, self.h)
        if not (isinstance(feed_forward, (tuple, list)) and len(feed_forward) == 2):
            raise ArgError(f"feed_forward must be two arrays (vx, vy) or None, found {shown(feed_forward)}.")
        vx, vy = _reference_column("vx", feed_forward[0], self.t), _reference_column("vy", feed_forward[1], self.t)
        if not vx.size == vy.size == self.t.size:
            raise InvalidInputSizeError(
                f"feed_forward needs one speed per sample: t has {self.t.size}, vx {vx.size}, vy {vy.size}."
            )
        return vx, vy

    def __len__(self) -> int:
        return int(self.t.size)

    @property
    def tmin(self) -> float:
        """Time of the first sample (s)."""
        return float(self.t[0])

    @property
    def tmax(self) -> float:
        """Time of the last sample (s)."""
        return float(self.t[-1])

    # ----------------------------------------------------------------- builders
    @classmethod
    def from_samples(
        cls,
        x: Samples,
        y: Samples,
        h: float,
        tmin: float = 0.0,
        tmax: float | None = None,
        source: str = "samples",
    ) -> Reference:
        """The original's mode 1: samples of x and y, ``h`` apart from ``tmin``.

        With ``tmax`` given, the length must be that of ``tmin:h:tmax``.

        Example:
            >>> Reference.from_samples([0.5, 0.6, 0.7], [0, 0, 0], h=0.1).vx.round(6).tolist()
            [1.0, 1.0, 1.0]
        """
        h = positive_number("h", h, "s")
        tmin = finite_number("tmin", tmin)
        x, y = _vector("x", x), _vector("y", y)
        if x.size != y.size:
            raise InvalidInputSizeError(f"x has {x.size} samples but y has {y.size}: give both the same length.")
        if x.size == 0:
            raise InvalidInputSizeError("The reference is empty: give at least one sample.")
        if tmax is not None:
            expected = sample_count(tmin, tmax, h)
            if x.size != expected:
                raise InvalidInputSizeError(
                    f"tmin:h:tmax = {tmin:g}:{h:g}:{float(tmax):g} has {expected} samples, "
                    f"but x and y have {x.size}: give {expected} samples or change tmin, tmax or h."
                )
        # Finite samples are the constructor's check, the one gate for every builder.
        t = colon(tmin, h, float(tmax)) if tmax is not None else _time_grid(tmin, x.size, h)
        return cls(t=t, x=x, y=y, h=h, source=source)

    @classmethod
    def from_workspace(cls, signal: object, speed: object, h: float) -> Reference:
        """The original's model reading ``xstar`` (rows ``[t x y]``) and ``xstardot`` (rows ``[t vx vy]``) every ``h``.

        Its From Workspace blocks interpolate each table linearly between its rows and extrapolate
        linearly past its ends; the runs take ``x*`` and the feed-forward ``ẋ*`` so read. The samples
        are MATLAB's ``t0:h:t_last`` from the signal's first time to the last grid time at or before
        its last one. A signal already ``h`` apart is used as it is (so is the speed table on the
        same times): a given signal at its own step runs exactly as :meth:`from_samples` makes it. A
        signal every 0.02 s read at h = 0.01 s gets, at each midpoint, the mean of its neighbours' x*
        and the mean of their two forward differences as ẋ*.

        Example:
            >>> signal = [[0.0, 0.5, 0.0], [0.2, 0.7, 0.0], [0.4, 0.7, 0.0]]
            >>> speed = [[0.0, 1.0, 0.0], [0.2, 0.0, 0.0], [0.4, 0.0, 0.0]]
            >>> ref = Reference.from_workspace(signal, speed, h=0.1)
            >>> ref.x.round(6).tolist(), ref.vx.round(6).tolist()
            ([0.5, 0.6, 0.7, 0.7, 0.7], [1.0, 0.5, 0.0, 0.0, 0.0])
        """
        h = positive_number("h", h, "s")
        t_signal, x, y = _workspace_table("xstar", signal)
        t_speed, vx, vy = _workspace_table("xstardot", speed)
        on_grid = _on_grid(t_signal, h)
        t = t_signal if on_grid else colon(float(t_signal[0]), h, float(t_signal[-1]))
        if not on_grid:
            x, y = _read_like_from_workspace(t_signal, x, t), _read_like_from_workspace(t_signal, y, t)
        if not np.array_equal(t_speed, t):
            vx, vy = _read_like_from_workspace(t_speed, vx, t), _read_like_from_workspace(t_speed, vy, t)
        return cls(t=t, x=x, y=y, h=h, source="samples", feed_forward=(vx, vy))

    @classmethod
    def from_expression(cls, x_expr: str, y_expr: str, tmin: float, tmax: float, h: float) -> Reference:
        """A curve typed as formulas in ``t``, sampled on ``tmin:h:tmax``.

        Example:
            >>> len(Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1, 0.001))
            1101
        """
        t = colon(tmin, h, tmax)
        x = evaluate_expression(x_expr, t, "x(t)")
        y = evaluate_expression(y_expr, t, "y(t)")
        return cls.from_samples(x, y, h, tmin=tmin, tmax=tmax, source="expression")

    @classmethod
    def from_csv(cls, path: str | Path) -> Reference:
        """A reference stored as CSV with header ``t,x,y`` and uniformly spaced ``t``."""
        path = file_path(path, "reference CSV")
        try:
            raw = read_bounded(path, MAX_REFERENCE_CSV_BYTES, "reference CSV", _REFERENCE_ADVICE)
            # utf-8-sig: spreadsheet programs often start "CSV UTF-8" files with a byte-order mark.
            text = raw.decode("utf-8-sig")
        except FileNotFoundError:
            raise FileError(f"Reference file {str(path)!r} does not exist.") from None
        except UnicodeDecodeError:
            raise FileFormatError(f"{str(path)!r} is not a text CSV file.") from None
        except OSError as exc:
            raise FileError(f"Cannot read reference file {str(path)!r}: {exc.strerror or exc}.") from None
        del raw  # the file's bytes: the text and its values are enough
        # The file line of each value row: blank lines are skipped, so they need not be row + 2.
        values, line_numbers = reference_rows(text, repr(str(path)))
        count = len(values)
        if count < 2:
            raise FileFormatError(f"{str(path)!r} has {count} sample(s): at least 2 are needed to know the step h.")
        t = values[:, 0]
        # Times at both ends of the float range overflow their differences to inf: refused below, not warned.
        with np.errstate(over="ignore", invalid="ignore"):
            steps = np.diff(t)
            h = (t[-1] - t[0]) / (count - 1)
        backwards = np.flatnonzero(steps <= 0)
        if backwards.size:
            k = int(backwards[0])
            raise FileFormatError(
                f"{str(path)!r} line {line_numbers[k + 1]}: t = {float(t[k + 1])!r} does not come after "
                f"the previous t = {float(t[k])!r}: t must increase from one line to the next."
            )
        # Compare with the median step, so the line blamed is the one that breaks the rhythm.
        typical = float(np.median(steps))
        with np.errstate(over="ignore", invalid="ignore"):
            off = np.flatnonzero(np.abs(steps - typical) > 1e-9 * max(typical, np.max(np.abs(t))))
        if off.size:
            k = int(off[0])
            raise FileFormatError(
                f"{str(path)!r} line {line_numbers[k + 1]}: t = {float(t[k + 1])!r} breaks the uniform step "
                f"h = {typical:.9g} s (previous t = {float(t[k])!r}); resample the file at a constant step."
            )
        if not (math.isfinite(h) and h > 0.0):
            raise FileFormatError(f"{str(path)!r}: the times span {t[0]:g} s to {t[-1]:g} s, which is no usable step.")
        try:
            return cls(t=t, x=values[:, 1], y=values[:, 2], h=float(h), source="csv")
        except SimulationError as error:  # values the file holds that no reference can (speeds beyond the floats)
            raise FileFormatError(f"{str(path)!r} is not a usable reference: {error.message}") from None

    @classmethod
    def from_stroke(
        cls,
        times: Samples,
        xs: Samples,
        ys: Samples,
        h: float,
        retime_vmax: float | None = None,
    ) -> Reference:
        """A stroke drawn with the mouse, resampled at ``h`` so it replays at the speed it was drawn.

        ``times`` are seconds, non-decreasing; points sharing a timestamp are merged (the
        last one is kept). The result starts at t = 0. With ``retime_vmax``, each segment
        drawn faster than that (on either axis) is stretched in time so that no speed
        component of the result exceeds it.

        Example:
            >>> ref = Reference.from_stroke([0.0, 0.2], [0.5, 0.7], [0.0, 0.0], h=0.1)
            >>> ref.x.round(6).tolist()
            [0.5, 0.6, 0.7]
        """
        h = positive_number("h", h, "s")
        when, x, y = _vector("times", times), _vector("xs", xs), _vector("ys", ys)
        if not (when.size == x.size == y.size):
            raise InvalidInputSizeError(
                f"A stroke needs as many timestamps as points: {when.size} times, {x.size} x, {y.size} y."
            )
        if when.size == 0:
            raise InvalidInputSizeError("The stroke is empty: draw at least one point.")
        if not (np.all(np.isfinite(when)) and np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise InfiniteSignalError("The stroke contains a value that is not finite.")
        with np.errstate(over="ignore"):  # times at both ends of the float range: an infinite duration, refused below
            gaps = np.diff(when)
            if np.any(gaps < 0):
                raise ArgError("Stroke timestamps must not decrease.")
            # Merge points that share a timestamp: keep the last, which is where the cursor ended up.
            keep = np.ones(when.size, dtype=bool)
            keep[:-1] = gaps > 0
            when, x, y = when[keep], x[keep], y[keep]
            when = when - when[0]
        if retime_vmax is not None:
            when = _retimed_times(when, x, y, retime_vmax)
        if when.size == 1:
            return cls(t=np.zeros(1), x=x, y=y, h=h, source="stroke")
        # Enough samples to reach the end of the stroke; the last one holds the final point.
        steps = float(when[-1]) / h - _GRID_TOLERANCE  # a float: a tiny h gives inf, refused just below
        problem = run_size_problem(steps + 1.0)
        if problem is not None:
            raise ArgError(f"The stroke at h = {h:g} s describes {problem}.")
        t = _time_grid(0.0, int(math.ceil(steps)) + 1, h)
        return cls(t=t, x=np.interp(t, when, x), y=np.interp(t, when, y), h=h, source="stroke")

    def retimed(self, vmax: float) -> Reference:
        """This path replayed just under ``vmax``: each segment faster on either axis is stretched in time.

        The rest keeps its pace; the start time, the step and the source stay. A reference
        that is nowhere too fast is returned as it is.

        Example:
            >>> ref = Reference.from_samples([0.5, 0.7, 0.7], [0.0, 0.0, 0.0], h=0.1)  # 2 m/s, then still
            >>> slower = ref.retimed(1.0)
            >>> len(slower), round(float(np.max(np.abs(slower.vx))), 3)
            (5, 0.99)
        """
        vmax = positive_number("vmax", vmax, "m/s")
        if len(self) < 2 or not np.any(self.too_fast_mask(vmax)[:-1]):
            return self
        when = _retimed_times(self.t, self.x, self.y, vmax)
        steps = float(when[-1] - when[0]) / self.h - _GRID_TOLERANCE
        problem = run_size_problem(steps + 1.0)
        if problem is not None:
            raise ArgError(f"Retimed to vmax = {vmax:g} m/s at h = {self.h:g} s, the reference describes {problem}.")
        t = _time_grid(self.tmin, int(math.ceil(steps)) + 1, self.h)
        return Reference(t=t, x=np.interp(t, when, self.x), y=np.interp(t, when, self.y), h=self.h, source=self.source)

    # ------------------------------------------------------------------ checks
    def unreachable_mask(self, arm: Arm) -> BoolArray:
        """True where a sample lies outside the open reachable ring."""
        return ~_checked_arm(arm).reachable_mask(self.x, self.y)

    def too_fast_mask(self, vmax: float) -> BoolArray:
        """True where either speed component exceeds ``vmax`` (the original's per-axis rule)."""
        vmax = positive_number("vmax", vmax, "m/s")
        return (np.abs(self.vx) > vmax) | (np.abs(self.vy) > vmax)

    def check(self, arm: Arm, vmax: float) -> Violation | None:
        """The first sample an offline run would stop at, or ``None`` if the whole reference is valid.

        Sample 0 outside the ring gives FIRST_POINT_NOT_REACHABLE_ERROR; later ones
        POINT_NOT_REACHABLE_ERROR; a speed component over ``vmax`` MAX_SPEED_EXCEEDED_ERROR.
        At one sample, reachability is checked before speed.
        """
        arm = _checked_arm(arm)
        vmax = positive_number("vmax", vmax, "m/s")
        cache = self._check_cache
        key = (arm.l1, arm.l2, vmax)
        if key not in cache:
            if len(cache) > 16:
                cache.clear()
            cache[key] = self._first_violation(arm, vmax)
        return cache[key]

    def _first_violation(self, arm: Arm, vmax: float) -> Violation | None:
        unreachable = self.unreachable_mask(arm)
        too_fast = self.too_fast_mask(vmax)
        bad = np.flatnonzero(unreachable | too_fast)
        if bad.size == 0:
            return None
        k = int(bad[0])
        t, x, y = float(self.t[k]), float(self.x[k]), float(self.y[k])
        r = math.hypot(x, y)
        if unreachable[k]:
            if k == 0:
                return first_point_violation(arm, x, y, t)
            return Violation(
                PointNotReachableError.code,
                k,
                t,
                x,
                y,
                r,
                f"Point ({shown(x, 3)}, {shown(y, 3)}) at t = {t:.4g} s (sample {k + 1}) is outside the "
                f"reachable ring {arm.describe_ring()} (r = {shown(r, 3)} m): keep the curve inside the ring.",
            )
        speed = max(abs(float(self.vx[k])), abs(float(self.vy[k])))
        axis = "x" if abs(float(self.vx[k])) >= abs(float(self.vy[k])) else "y"
        return Violation(
            MaxSpeedExceededError.code,
            k,
            t,
            x,
            y,
            speed,
            f"The reference moves at {speed:.4g} m/s along {axis} at t = {t:.4g} s "
            f"(sample {k + 1}), over vmax = {vmax:g} m/s: slow the curve down, raise vmax, "
            "or retime the stroke.",
        )
