"""The window's studies (Simulation → Study…) without Qt: the study of the panel's run, the values typed, what is plotted.

:class:`StudyShelf` keeps the window's studies (each new one is added; the dialog plots
the latest) and says when they change; the functions turn the dialog's text into a
:class:`core.study.Study` with messages that name the field to fix.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

from app.model import session_mapping
from app.model.events import Event
from core import ArgError, SimulationError
from core.session import RunRecord
from core.study import MAX_STUDY_RUNS, Study, StudyRecord, linear_values
from core.summary import RunSummary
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
)
LABELS = dict(STUDY_CHOICES)
#: Each step of a study computes about this many samples over its runs, then the slice checks its budget. A batch
#: has a cost per sample whatever its width (numpy's per-call overhead), so narrow steps waste it; wide ones keep the
#: window from painting. `python benchmarks/bench_study.py` measures the trade-off this value makes.
SAMPLES_PER_STEP = 200_000
#: A zero max |δ| (a run that never left its path) is drawn this far below the smallest non-zero one (a decade).
FLOOR_DECADES = 1.0
#: With no non-zero max |δ| at all, the axis floor.
FLOOR_ALONE = 1e-16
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
    """The window's studies, oldest first; ``changed`` fires when one is added or all are replaced (a session opened)."""

    def __init__(self) -> None:
        self.studies: list[StudyRecord] = []
        self.changed: Event[()] = Event()

    @property
    def latest(self) -> StudyRecord | None:
        """The study the dialog shows: the last one made or opened."""
        return self.studies[-1] if self.studies else None

    def add(self, record: StudyRecord) -> None:
        """A study finished (or was cancelled, keeping the runs done)."""
        self.studies.append(record)
        self.changed.emit()

    def replace_all(self, records: Iterable[StudyRecord]) -> None:
        """The studies of an opened session in place of the window's."""
        self.studies = list(records)
        self.changed.emit()


def _number(text: str, field: str) -> float:
    try:
        value = float(text.strip().replace("−", "-"))
    except ValueError:
        raise ArgError(f"{field}: {text.strip()!r} is not a number; type one such as 2 or 0.5 or 1e-3.") from None
    if not math.isfinite(value):
        raise ArgError(f"{field}: {text.strip()!r} is not a finite number; type one such as 2 or 0.5.")
    return value


def study_values(start: str, stop: str, count: str, listed: str = "") -> tuple[float, ...]:
    """The values the dialog asks for: ``listed`` (``1, 2, 5``) when given, else ``count`` values from ``start`` to ``stop``.

    Example:
        >>> study_values("1", "2", "3"), study_values("", "", "", "0.5, 4")
        ((1.0, 1.5, 2.0), (0.5, 4.0))
    """
    if listed.strip():
        parts = [part for part in listed.replace(";", ",").split(",") if part.strip()]
        if len(parts) > MAX_STUDY_RUNS:
            raise ArgError(f"Values: {len(parts):,} values are more than a study's {MAX_STUDY_RUNS:,}; list fewer.")
        return tuple(_number(part, f"Values (number {index})") for index, part in enumerate(parts, start=1))
    first, last = _number(start, "From"), _number(stop, "To")
    try:
        runs = int(count.strip())
    except ValueError:
        runs = 0
    if not 1 <= runs <= MAX_STUDY_RUNS:
        raise ArgError(f"Count: {count.strip()!r} must be a whole number of runs from 1 to {MAX_STUDY_RUNS:,}.")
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


def make_study(model: WindowModel, parameter: str, values: Sequence[float]) -> Study:
    """The study of the panel's Given signal over ``values`` of ``parameter``; ARG_ERROR with what to fix."""
    base = study_base(model)
    try:
        return Study(base, parameter, tuple(values))
    except SimulationError as error:
        raise ArgError(f"Cannot study {LABELS.get(parameter, parameter)}: {error.message}") from None


def runs_per_step(samples_per_run: int) -> int:
    """How many runs one step of a study takes, so that a step computes about :data:`SAMPLES_PER_STEP` samples."""
    return max(1, SAMPLES_PER_STEP // max(1, samples_per_run))


def axis_floor(summaries: Sequence[RunSummary]) -> float:
    """Where a zero (or missing) max |δ| is drawn on the log axis: a decade below the smallest positive one."""
    positive = [line.max_error for line in summaries if line.max_error > 0 and math.isfinite(line.max_error)]
    return min(positive) / 10**FLOOR_DECADES if positive else FLOOR_ALONE


def plotted_error(line: RunSummary, floor: float) -> float:
    """The max |δ| a point is drawn at: its own, or the floor for a zero one or a run without samples."""
    value = line.max_error
    return value if value > 0 and math.isfinite(value) else floor


def point_tip(parameter: str, value: float, line: RunSummary) -> str:
    """What hovering a point says: the value, the status and the max |δ| (a zero one drawn at the axis floor)."""
    if line.samples == 0 or math.isnan(line.max_error):
        error = "no samples (drawn at the axis floor)"
    elif line.max_error == 0:
        error = "0 m (drawn at the axis floor)"
    else:
        error = f"{line.max_error:.4g} m"
    return f"{parameter} = {value:g}\nstatus: {line.status}\nmax |δ| = {error}\nclick: open this run in the runs table"


def status_colour(status: RunStatus) -> str:
    """The colour of a status's points."""
    return STATUS_COLOURS.get(status, OTHER_COLOUR)
