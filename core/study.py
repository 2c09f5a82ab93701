"""Studies: one parameter of a Given-signal run over many values, run a slice at a time, kept as one summary per run.

A :class:`Study` is a base :class:`core.session.RunRecord` (a Given-signal run), the name
of the parameter it varies and the values; :meth:`Study.record` is the record of one run.
:class:`StudyRun` runs them through :func:`core.simulate_batch` a slice at a time and keeps
only each run's :class:`core.summary.RunSummary`, never its samples, so a study of
thousands of runs needs the memory of one slice.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields, replace

import numpy as np

from core.batch import simulate_batch
from core.checks import shown
from core.errors import ArgError, SimulationError
from core.fields import InvalidField
from core.inputs import ExpressionInput, SamplesInput
from core.reference import Reference
from core.results import RunResult
from core.session import RunRecord
from core.simulator import simulate
from core.start import StartPose
from core.summary import RunSummary, summarize
from core.vocabulary import Mode, RunStatus

#: The parameters a study can vary (dx0, dy0: the components of the start offset).
STUDIED = ("gain", "vmax", "h", "l1", "l2", "dx0", "dy0")
#: A study has at most this many runs.
MAX_STUDY_RUNS = 10_000
_MODE_NAMES = {Mode.GIVEN: "Given signal", Mode.DRAWN: "Draw, then simulate", Mode.LIVE: "Live follow"}


def linear_values(start: float, stop: float, count: int) -> tuple[float, ...]:
    """``count`` values evenly spaced from ``start`` to ``stop`` (both included), as ``numpy.linspace`` spaces them.

    Example:
        >>> linear_values(1, 2, 3)
        (1.0, 1.5, 2.0)
    """
    for name, value in (("start", start), ("stop", stop)):
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise ArgError(f"The study's {name} must be a finite number, found {shown(value)}.")
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= MAX_STUDY_RUNS:
        raise ArgError(f"The study's count must be a whole number from 1 to {MAX_STUDY_RUNS:,}, found {shown(count)}.")
    return tuple(float(value) for value in np.linspace(float(start), float(stop), count))


def same_summary(first: RunSummary, second: RunSummary) -> bool:
    """True when two summaries hold the same values, NaN (not settled, no samples) equal to NaN."""
    for entry in fields(RunSummary):
        a, b = getattr(first, entry.name), getattr(second, entry.name)
        if a != b and not (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)):
            return False
    return True


def failed_summary(status: RunStatus) -> RunSummary:
    """The summary of a run that failed before its first sample (its reference could not be built)."""
    return RunSummary(status, 0, math.nan, math.nan, math.nan, math.nan)


@dataclass(frozen=True, eq=False)
class Study:
    """``base`` run again for each of ``values`` of ``parameter`` (one of :data:`STUDIED`).

    ``base`` is a Given-signal record (formulas or a loaded CSV); every value is checked by
    building its run's record, so a bad one raises ARG_ERROR naming it (``values[3]``).
    """

    base: RunRecord
    parameter: str
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        if not isinstance(self.base, RunRecord) or self.base.mode is not Mode.GIVEN:
            found = (
                f"a {self.base.mode} ({_MODE_NAMES[self.base.mode]}) run"
                if isinstance(self.base, RunRecord)
                else shown(self.base)
            )
            raise InvalidField("base", f"must be a Given-signal run record, found {found}: switch to Given signal.")
        if self.parameter not in STUDIED:
            raise InvalidField("parameter", f"must be one of {', '.join(STUDIED)}; found {shown(self.parameter)}.")
        start = self.base.parameters.start
        if self.parameter in ("dx0", "dy0") and start is not None and start.q is not None:
            raise InvalidField(
                "parameter",
                f"{self.parameter} is a component of the start offset, but this run starts from joint angles "
                "(q1, q2): choose the start 'offset by (dx0, dy0)' or 'on the path' to study it.",
            )
        if self.parameter == "h" and isinstance(self.base.input, SamplesInput):
            raise InvalidField(
                "parameter",
                "h of a loaded reference CSV is the file's own time step: study h with a formula (a preset or Custom).",
            )
        if isinstance(self.values, str | bytes) or not isinstance(self.values, Sequence | np.ndarray):
            raise InvalidField("values", f"must be a list of numbers, found {shown(self.values)}.")
        values = tuple(self.values)
        if not 1 <= len(values) <= MAX_STUDY_RUNS:
            raise InvalidField("values", f"must hold 1 to {MAX_STUDY_RUNS:,} numbers, found {len(values):,}.")
        for index, value in enumerate(values):
            if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
                raise InvalidField(f"values[{index}]", f"must be a number, found {shown(value)}.")
            if not math.isfinite(value):
                raise InvalidField(f"values[{index}]", f"must be finite, found {value!r}.")
        object.__setattr__(self, "values", tuple(float(value) for value in values))
        for index in range(len(values)):
            try:
                self.record(index)
            except SimulationError as error:
                raise InvalidField(
                    f"values[{index}]", f"({values[index]!r}) is not a valid {self.parameter}: {error.message}"
                ) from None

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Study):
            return NotImplemented
        return (self.base, self.parameter, self.values) == (other.base, other.parameter, other.values)

    __hash__ = None  # type: ignore[assignment]

    def __len__(self) -> int:
        return len(self.values)

    def record(self, index: int) -> RunRecord:
        """The record of run ``index``: the base with ``values[index]`` for the parameter (no summary, no number)."""
        value = self.values[index]
        parameters = self.base.parameters
        if self.parameter in ("dx0", "dy0"):
            offset = (
                (0.0, 0.0) if parameters.start is None or parameters.start.offset is None else parameters.start.offset
            )
            pair = (value, offset[1]) if self.parameter == "dx0" else (offset[0], value)
            changed = replace(parameters, start=StartPose(offset=pair))
        elif self.parameter == "vmax" and parameters.retime_vmax is not None:
            # "Retime to vmax": the reference is retimed to the speed limit being studied.
            changed = replace(parameters, vmax=value, retime_vmax=value)
        else:
            changed = replace(parameters, **{self.parameter: value})  # type: ignore[arg-type]  # a float field
        return replace(self.base, parameters=changed, summary=None, stopped_after=None, number=None)

    def describe(self) -> str:
        """The study in a few words, e.g. ``50 runs of gain from 1 to 100``."""
        values = self.values
        runs = f"{len(values)} run{'s' if len(values) != 1 else ''}"
        return f"{runs} of {self.parameter} from {min(values):g} to {max(values):g}"


class StudyRun:
    """Runs a :class:`Study` a slice at a time: :meth:`step` runs the next runs, ``summaries`` holds one per run done.

    Runs that share a reference (same h and retime) share one :class:`Reference`, built once;
    a slice goes through :func:`core.simulate_batch` as one batch, except a base that starts
    at joint angles (which the batch does not take): its runs go through :func:`core.simulate`
    one by one. A run whose reference cannot be built gets a summary with its error's code.
    """

    def __init__(self, study: Study) -> None:
        if not isinstance(study, Study):
            raise ArgError(f"StudyRun needs a Study, got {shown(study)}.")
        self.study = study
        self.summaries: list[RunSummary] = []
        self._references: dict[tuple[float, float | None], Reference | SimulationError] = {}

    @property
    def done(self) -> bool:
        """True once every run has its summary."""
        return len(self.summaries) >= len(self.study)

    @property
    def fraction(self) -> float:
        """Share of the runs done (0..1)."""
        return len(self.summaries) / len(self.study)

    def samples_per_run(self) -> int:
        """About how many samples each run computes (the base's), for sizing slices."""
        run_input = self.study.base.input
        if isinstance(run_input, SamplesInput):
            return int(run_input.t.size)
        assert isinstance(run_input, ExpressionInput)
        shortest = min(self.study.values) if self.study.parameter == "h" else self.study.base.parameters.h
        return int((run_input.tmax - run_input.tmin) / shortest) + 1

    def step(self, runs: int) -> bool:
        """Run the next ``runs`` runs (fewer at the end); True once the study is done."""
        if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
            raise ArgError(f"StudyRun.step needs a whole number of runs of at least 1, got {shown(runs)}.")
        first = len(self.summaries)
        indices = range(first, min(len(self.study), first + runs))
        records = [self.study.record(index) for index in indices]
        references = [self._reference(record) for record in records]
        summaries: list[RunSummary | None] = [
            failed_summary(RunStatus(reference.code)) if isinstance(reference, SimulationError) else None
            for reference in references
        ]
        todo = [k for k, summary in enumerate(summaries) if summary is None]
        for k, result in zip(
            todo, self._results([records[k] for k in todo], [references[k] for k in todo]), strict=True
        ):
            summaries[k] = summarize(result)
        self.summaries.extend(summary for summary in summaries if summary is not None)
        return self.done

    def _reference(self, record: RunRecord) -> Reference | SimulationError:
        parameters = record.parameters
        key = (parameters.h, parameters.retime_vmax)
        if key not in self._references:
            try:
                self._references[key] = record.reference()
            except SimulationError as error:
                self._references[key] = error
        return self._references[key]

    def _results(self, records: list[RunRecord], references: list[object]) -> list[RunResult]:
        if not records:
            return []
        built = [reference for reference in references if isinstance(reference, Reference)]
        start = self.study.base.parameters.start
        if start is not None and start.q is not None:
            return [_simulated(record, reference) for record, reference in zip(records, built, strict=True)]
        settings = [record.parameters for record in records]
        try:
            return simulate_batch(
                [parameters.arm() for parameters in settings],
                built,
                [parameters.vmax for parameters in settings],
                [parameters.gain for parameters in settings],
                settings[0].solver,
                settings[0].elbow,
                [None if parameters.start is None else parameters.start.offset for parameters in settings],
            )
        except SimulationError:
            # A value the batch refuses outright: run by run, each run gets its own code instead.
            return [_simulated(record, reference) for record, reference in zip(records, built, strict=True)]


def _simulated(record: RunRecord, reference: Reference) -> RunResult:
    """``core.simulate`` of one record's run: its result, or the partial run its error carries."""
    parameters = record.parameters
    try:
        return simulate(
            parameters.arm(),
            reference,
            parameters.vmax,
            parameters.gain,
            parameters.solver,
            parameters.elbow,
            record.mode,
            **parameters.start_keywords(),
        )
    except SimulationError as error:
        if isinstance(error.partial, RunResult):
            return error.partial
        return RunResult.empty(
            mode=record.mode,
            l1=parameters.l1,
            l2=parameters.l2,
            vmax=parameters.vmax,
            h=parameters.h,
            gain=parameters.gain,
            solver=parameters.solver,
            elbow=parameters.elbow,
            status=error.code,
            message=error.message,
        )
