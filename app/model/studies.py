"""The window's studies (Simulation → Study…) without Qt: the study of the panel's run, the values typed, what is plotted.

:class:`StudyShelf` keeps the window's studies (each new one is added; the dialog plots
the latest) and says when they change; the functions turn the dialog's text into a
:class:`core.study.Study` with messages that name the field to fix, and a study's summaries
into the points of its plot for the metric chosen (:func:`study_points`).
"""

from __future__ import annotations

import html
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from app.model import session_mapping
from app.model.events import Event
from core import ArgError, SimulationError
from core.law import Law
from core.session import RunRecord
from core.study import MAX_STUDY_RUNS, Study, StudyRecord, linear_values
from core.study_record import LAW_PARAMETERS
from core.summary import METRICS, RunSummary, settling_tolerance
from core.vocabulary import Mode, RunStatus

if TYPE_CHECKING:
    from app.model.window import WindowModel

#: The parameters the dialog offers, with their labels (and units).
STUDY_CHOICES: tuple[tuple[str, str], ...] = (
    ("gain", "gain K (1/s)"),
    ("vmax", "vmax (m/s)"),
    ("h", "time step h (s)"),
    ("l1", "link 1 length l1 (m)"),
    ("l2", "link 2 length l2 (m)"),
    ("dx0", "start offset δx0 (m)"),
    ("dy0", "start offset δy0 (m)"),
    ("damping", "damping λ (m)"),
    ("alpha", "transpose gain α"),
)
LABELS = dict(STUDY_CHOICES)
#: The figures a study plots (:data:`core.summary.METRICS`), with their labels (and units).
METRIC_CHOICES: tuple[tuple[str, str], ...] = (
    ("max_error", "max |δ| (m)"),
    ("rms_error", "RMS |δ| (m)"),
    ("final_error", "final |δ| (m)"),
    ("settling_time", "settling time (s)"),
    ("max_joint_rate", "largest joint rate (rad/s)"),
)
METRIC_LABELS = dict(METRIC_CHOICES)
_METRIC_UNITS = {
    "max_error": "m",
    "rms_error": "m",
    "final_error": "m",
    "settling_time": "s",
    "max_joint_rate": "rad/s",
}
#: The settling tolerance the dialog starts with (m).
DEFAULT_TOLERANCE = "0.001"
#: Values (of the parameter, or of a metric) whose largest is more than this many times the smallest go on a log axis.
LOG_SPAN = 10.0
#: A step of a study computes at most about this many samples over its runs, then the slice checks its budget. A batch
#: has a cost per sample whatever its width (numpy's per-call overhead), so narrow steps waste it; wide ones keep the
#: window from painting. `python benchmarks/bench_study.py` measures the trade-off this value makes.
SAMPLES_PER_STEP = 200_000
#: The first step of a study computes about this many samples: its pace is not known yet, and its points are the
#: first on screen (a few runs one by one are done sooner than a batch's first step).
FIRST_STEP_SAMPLES = 5_000
#: Each later step takes as many runs as fit in this long at the pace of the step before (never more than
#: SAMPLES_PER_STEP's, never fewer than the batch steps together): a slow law (run by run) or a slow machine gets
#: narrower steps, so Cancel is answered soon.
STEP_SECONDS = 0.08
#: On a log axis, a zero or missing figure (a run that never left its path, or with no samples) is drawn this far
#: below the smallest positive one (a decade).
FLOOR_DECADES = 1.0
#: On a log axis with no positive figure at all, the axis floor.
FLOOR_ALONE = 1e-16
#: On a linear axis, a missing figure is drawn this share of the figures' span below the smallest.
FLOOR_SHARE = 0.1
#: The colour of each status's points; statuses not listed are grey.
STATUS_COLOURS = {
    RunStatus.OK: "#2ca02c",
    RunStatus.STOPPED: "#7f7f7f",
    RunStatus.UNSTABLE_INTEGRATION_ERROR: "#d62728",
    RunStatus.MAX_SPEED_EXCEEDED_ERROR: "#ff7f0e",
    RunStatus.SINGULAR_CONFIGURATION_ERROR: "#9467bd",
    RunStatus.POINT_NOT_REACHABLE_ERROR: "#8c564b",
    RunStatus.FIRST_POINT_NOT_REACHABLE_ERROR: "#e377c2",
}
OTHER_COLOUR = "#17becf"


class StudyShelf:
    """The window's studies, oldest first, and the one the dialog shows (``shown``, its index).

    ``changed`` fires when one is added, another is chosen, or all are replaced; ``opened``
    fires too when they are replaced (a session opened), so the dialog takes the shown study's
    values into its fields.
    """

    def __init__(self) -> None:
        self.studies: list[StudyRecord] = []
        self.shown: int | None = None
        self.changed: Event[()] = Event()
        self.opened: Event[()] = Event()

    @property
    def latest(self) -> StudyRecord | None:
        """The last study made or opened."""
        return self.studies[-1] if self.studies else None

    @property
    def current(self) -> StudyRecord | None:
        """The study the dialog shows: the last one made, or the one chosen from the list."""
        return None if self.shown is None else self.studies[self.shown]

    def add(self, record: StudyRecord) -> None:
        """A study finished (or was cancelled, keeping the runs done): it is the one shown."""
        self.studies.append(record)
        self.shown = len(self.studies) - 1
        self.changed.emit()

    def choose(self, index: int) -> None:
        """Show study ``index`` (0 is the first)."""
        if not 0 <= index < len(self.studies):
            raise ArgError(f"There is no study {index + 1}: the window has {len(self.studies)}.")
        if index != self.shown:
            self.shown = index
            self.changed.emit()

    def replace_all(self, records: Iterable[StudyRecord]) -> None:
        """The studies of an opened session in place of the window's; the last one is shown."""
        self.studies = list(records)
        self.shown = len(self.studies) - 1 if self.studies else None
        self.changed.emit()
        self.opened.emit()

    def names(self) -> list[str]:
        """What the dialog's list says of each study: its number and :meth:`core.study.Study.describe`."""
        return [
            f"{number}: {record.study.describe()}{'' if record.complete else ' (cancelled)'}"
            for number, record in enumerate(self.studies, start=1)
        ]


def _number(text: str, field: str) -> float:
    try:
        value = float(text.strip().replace("−", "-"))
    except ValueError:
        raise ArgError(f"{field}: {text.strip()!r} is not a number; type one such as 2 or 0.5 or 1e-3.") from None
    if not math.isfinite(value):
        raise ArgError(f"{field}: {text.strip()!r} is not a finite number; type one such as 2 or 0.5.")
    return value


def study_values(start: str, stop: str, count: str, listed: str = "", field: str = "") -> tuple[float, ...]:
    """The values the dialog asks for: ``listed`` (``1, 2, 5``) when given, else ``count`` values from ``start`` to ``stop``.

    ``field`` goes before the fields' names in messages (``"Across "``: the second parameter's).

    Example:
        >>> study_values("1", "2", "3"), study_values("", "", "", "0.5, 4")
        ((1.0, 1.5, 2.0), (0.5, 4.0))
    """
    if listed.strip():
        parts = [part for part in listed.replace(";", ",").split(",") if part.strip()]
        if len(parts) > MAX_STUDY_RUNS:
            raise ArgError(f"Values: {len(parts):,} values are more than a study's {MAX_STUDY_RUNS:,}; list fewer.")
        return tuple(_number(part, f"Values (number {index})") for index, part in enumerate(parts, start=1))
    first, last = _number(start, f"{field}From"), _number(stop, f"{field}To")
    try:
        runs = int(count.strip())
    except ValueError:
        runs = 0
    if not 1 <= runs <= MAX_STUDY_RUNS:
        raise ArgError(f"{field}Count: {count.strip()!r} must be a whole number of runs from 1 to {MAX_STUDY_RUNS:,}.")
    return linear_values(first, last, runs)


def study_base(model: WindowModel) -> RunRecord:
    """The record of the run Run would make now in Given signal mode: what a study varies (ARG_ERROR says why not)."""
    if model.parameters.mode is not Mode.GIVEN:
        raise ArgError("A study varies a Given-signal run: switch the mode to Given signal, then run the study.")
    validation = model.validation
    reference = validation.reference
    if not validation.ok or reference is None:
        problem = next(iter(validation.problems.values()), "the given signal cannot be built")
        raise ArgError(f"Fix the panel first: {problem}")
    # As Run makes its record: the signal as given (before a retime), named after a loaded file.
    check = validation.given_check
    given = reference if check is None else check.drawn
    loaded = model.file_in_use
    name = loaded.name if loaded is not None and loaded.reference is given else None
    return session_mapping.given_record(model.parameters, given, name)


def make_study(
    model: WindowModel,
    parameter: str,
    values: Sequence[float],
    tolerance: float | None = None,
    second_parameter: str | None = None,
    second_values: Sequence[float] = (),
) -> Study:
    """The study of the panel's Given signal over ``values`` of ``parameter`` (and, for a grid, ``second_values`` of
    ``second_parameter``); ARG_ERROR with what to fix."""
    base = study_base(model)
    try:
        return Study(base, parameter, tuple(values), tolerance, second_parameter, tuple(second_values))
    except SimulationError as error:
        studied = " × ".join(LABELS.get(name, name) for name in (parameter, second_parameter) if name is not None)
        raise ArgError(f"Cannot study {studied}: {error.message}") from None


def runs_per_step(samples_per_run: int, samples: int = SAMPLES_PER_STEP) -> int:
    """How many runs make about ``samples`` samples (:data:`SAMPLES_PER_STEP`): the most one step of a study takes."""
    return max(1, samples // max(1, samples_per_run))


class StepSizer:
    """How many runs the next step of a study takes: as many as fit :data:`STEP_SECONDS` at the pace measured.

    It starts at :data:`FIRST_STEP_SAMPLES` worth of runs, grows at most twofold a step, never
    beyond :func:`runs_per_step`'s and never below ``together`` (the fewest runs the batch steps
    together, :meth:`core.study.StudyRun.stepped_together`: fewer cost more a run, so the pace
    measured on them would keep the steps narrow for good).

    Example:
        >>> sizer = StepSizer(1_101)
        >>> sizer.runs, sizer.most
        (4, 181)
        >>> sizer.took(0.5, 4)  # 125 ms a run: the next step is one run
        >>> sizer.runs
        1
    """

    def __init__(self, samples_per_run: int, together: int = 1) -> None:
        self.most = runs_per_step(samples_per_run)
        self.least = max(1, min(self.most, together))
        self.runs = min(self.most, runs_per_step(samples_per_run, FIRST_STEP_SAMPLES))

    def took(self, seconds: float, runs: int) -> None:
        """The last step ran ``runs`` runs in ``seconds``: size the next one."""
        fitting = self.most if seconds <= 0 else int(STEP_SECONDS * runs / seconds)
        self.runs = max(self.least, min(self.most, 2 * runs, fitting))


def study_choices(law: Law) -> tuple[tuple[str, str], ...]:
    """The parameters a study of a run with ``law`` can vary: λ and α only with the law that has them."""
    return tuple(
        (name, label)
        for name, label in STUDY_CHOICES
        if name not in LAW_PARAMETERS or isinstance(law, LAW_PARAMETERS[name][0])
    )


def study_tolerance(text: str) -> float | None:
    """The Tolerance field as the study's settling band (m); blank: the band of 2 % of the first error."""
    if not text.strip():
        return None
    value = _number(text, "Tolerance")
    try:
        return settling_tolerance(value)
    except SimulationError as error:
        raise ArgError(f"Tolerance: {error.message}") from None


def metric_label(metric: str, study: Study | None = None) -> str:
    """The axis label of ``metric``: settling time says its band (the study's tolerance, or 2 % of |δ0|)."""
    if metric == "settling_time" and study is not None:
        band = "2 % of |δ0|" if study.tolerance is None else f"{study.tolerance:g} m"
        return f"settling time to |δ| < {band} (s)"
    return METRIC_LABELS[metric]


def axis_label(metric: str, study: Study | None = None) -> str:
    """The metric's axis label as pyqtgraph's HTML, in lines short enough for a small plot (settling: its band below).

    Example:
        >>> axis_label("rms_error")
        'RMS |δ| (m)'
    """
    lines = [METRIC_LABELS[metric]]
    if metric == "settling_time" and study is not None:
        lines.append(f"to |δ| < {'2 % of |δ0|' if study.tolerance is None else f'{study.tolerance:g} m'}")
    return "<br>".join(html.escape(line) for line in lines)


def decade_text(number: float) -> str:
    """A log axis's label of ``number``: plain, at 1, 2 and 5 times a power of ten only ("" between them).

    Example:
        >>> [decade_text(value) for value in (0.002, 0.003, 50.0, 100.0)]
        ['0.002', '', '50', '100']
    """
    if not number > 0 or not math.isfinite(number):
        return ""
    mantissa = round(number / 10 ** math.floor(math.log10(number) + 1e-9), 6)
    return f"{number:.3g}" if mantissa in (1.0, 2.0, 5.0) else ""


def spans_decades(values: Iterable[float]) -> bool:
    """True when ``values`` are all positive and the largest is more than :data:`LOG_SPAN` times the smallest."""
    found = [value for value in values if math.isfinite(value)]
    return bool(found) and min(found) > 0 and max(found) > LOG_SPAN * min(found)


def _finite(values: Iterable[float | None]) -> list[float]:
    """The figures there are: neither missing (``None``, NaN) nor infinite."""
    return [value for value in values if value is not None and math.isfinite(value)]


@dataclass(frozen=True)
class StudyPoints:
    """The points of a study's plot for one metric: ``x``, ``y`` in plot coordinates (log10 on a log axis).

    ``log_x``, ``log_y`` say which axes are logarithmic; ``floor`` is the metric value at
    which runs without one (or, on a log axis, with zero) are drawn; ``at_floor`` the runs drawn there.
    """

    x: tuple[float, ...]
    y: tuple[float, ...]
    log_x: bool
    log_y: bool
    floor: float
    at_floor: frozenset[int]


def axis_floor(values: Sequence[float | None], log: bool) -> float:
    """Where a figure a run lacks is drawn: a decade below the smallest positive one (log), or below the span (linear)."""
    found = _finite(values)
    if log:
        positive = [value for value in found if value > 0]
        return min(positive) / 10**FLOOR_DECADES if positive else FLOOR_ALONE
    if not found:
        return 0.0
    low, high = min(found), max(found)
    return low - FLOOR_SHARE * ((high - low) or abs(low) or 1.0)


def study_points(record: StudyRecord, metric: str) -> StudyPoints:
    """The plot of ``record``'s runs so far: each run's value of the parameter against its ``metric``."""
    study = record.study
    xs = [study.values[study.cell(index)[0]] for index in range(len(record.summaries))]
    figures = [line.metric(metric) for line in record.summaries]
    log_x = spans_decades(study.values)
    log_y = spans_decades(value for value in _finite(figures) if value > 0)
    floor = axis_floor(figures, log_y)
    ys: list[float] = []
    at_floor: set[int] = set()
    for index, value in enumerate(figures):
        if value is None or not math.isfinite(value) or (log_y and value <= 0):
            at_floor.add(index)
            value = floor
        ys.append(math.log10(value) if log_y else value)
    return StudyPoints(
        tuple(math.log10(x) if log_x else x for x in xs), tuple(ys), log_x, log_y, floor, frozenset(at_floor)
    )


def figure_text(metric: str, value: float | None) -> str:
    """One figure of a run with its unit (``0.0123 m``), or why there is none."""
    if value is None:
        return "not in this session file (replay it to compute)"
    if math.isnan(value):
        return "none (not settled)" if metric == "settling_time" else "none (no samples)"
    return f"{value:.4g} {_METRIC_UNITS[metric]}"


def point_tip(study: Study, index: int, line: RunSummary, metric: str, at_floor: bool = False) -> str:
    """What hovering a run says: its value(s), status and every figure, the one plotted first (and if at the floor)."""
    settings = ", ".join(f"{parameter} = {value:g}" for parameter, value in study.settings(index))
    shown = f"{metric_label(metric, study)}: {figure_text(metric, line.metric(metric))}"
    if at_floor:
        shown += " (drawn at the axis floor)"
    others = [
        f"{metric_label(other, study)}: {figure_text(other, line.metric(other))}"
        for other in METRICS
        if other != metric
    ]
    return "\n".join([settings, f"status: {line.status}", shown, *others, "click: open this run in the runs table"])


def status_colour(status: RunStatus) -> str:
    """The colour of a status's points."""
    return STATUS_COLOURS.get(status, OTHER_COLOUR)
