"""A study as a session keeps it: a base run, one or two parameters with their values, and each run's summary.

:class:`Study` says which runs a study makes (the base :class:`core.records.RunRecord` with each
value, or each pair of values of a grid); :class:`StudyRecord` is a study with the summaries of
its first runs. :mod:`core.study` runs them; :mod:`core.session` writes them to files, and names
both too (``from core.session import Study``), as it did before they had a module of their own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from core.checks import shown
from core.errors import SimulationError
from core.fields import InvalidField
from core.inputs import SamplesInput
from core.law import DampedLeastSquares, JacobianTranspose, Law
from core.records import RunParameters, RunRecord
from core.start import StartPose
from core.summary import RunSummary, same_summary, settling_tolerance
from core.vocabulary import Mode

#: The parameters a study can vary (dx0, dy0: the components of the start offset; damping, alpha: the law's λ, α).
STUDIED = ("gain", "vmax", "h", "l1", "l2", "dx0", "dy0", "damping", "alpha")
#: A study has at most this many runs (a grid: its cells).
MAX_STUDY_RUNS = 10_000
#: The parameters that belong to a law, with the law each needs the base run to have and that law's words.
LAW_PARAMETERS: dict[str, tuple[type[Law], str]] = {
    "damping": (DampedLeastSquares, "λ of damped least squares"),
    "alpha": (JacobianTranspose, "α of the Jacobian transpose law"),
}
_MODE_NAMES = {Mode.GIVEN: "Given signal", Mode.DRAWN: "Draw, then simulate", Mode.LIVE: "Live follow"}


def parameter_problem(base: RunRecord, parameter: object) -> str | None:
    """Why ``base`` cannot be studied over ``parameter`` (``None``: it can), as the end of a sentence."""
    if parameter not in STUDIED:
        return f"must be one of {', '.join(STUDIED)}; found {shown(parameter)}."
    parameters = base.parameters
    if parameter in ("dx0", "dy0") and parameters.start is not None and parameters.start.q is not None:
        return (
            f"{parameter} is a component of the start offset, but this run starts from joint angles "
            "(q1, q2): choose the start 'offset by (dx0, dy0)' or 'on the path' to study it."
        )
    if parameter == "h" and isinstance(base.input, SamplesInput):
        return "h of a loaded reference CSV is the file's own time step: study h with a formula (a preset or Custom)."
    if parameter in LAW_PARAMETERS:
        law, words = LAW_PARAMETERS[str(parameter)]
        if not isinstance(parameters.law, law):
            return (
                f"{parameter} is {words}, but this run's law is {parameters.law.spec}: choose that law in the "
                f"panel to study its {parameter}."
            )
    return None


def with_value(parameters: RunParameters, parameter: str, value: float) -> RunParameters:
    """``parameters`` with ``value`` for ``parameter`` (one of :data:`STUDIED`); raises what the record's checks raise."""
    if parameter in ("dx0", "dy0"):
        offset = (0.0, 0.0) if parameters.start is None or parameters.start.offset is None else parameters.start.offset
        pair = (value, offset[1]) if parameter == "dx0" else (offset[0], value)
        return replace(parameters, start=StartPose(offset=pair))
    if parameter == "vmax" and parameters.retime_vmax is not None:
        # "Retime to vmax": the reference is retimed to the speed limit being studied.
        return replace(parameters, vmax=value, retime_vmax=value)
    if parameter in LAW_PARAMETERS:
        law, _ = LAW_PARAMETERS[parameter]
        return replace(parameters, law=law(value))  # type: ignore[call-arg]  # both laws take their one number
    return replace(parameters, **{parameter: value})  # type: ignore[arg-type]  # a float field


def _numbers(values: object, name: str) -> tuple[float, ...]:
    """``values`` as a tuple of finite floats; InvalidField naming ``name[index]`` for the first that is not."""
    if isinstance(values, str | bytes) or not isinstance(values, Sequence | np.ndarray):
        raise InvalidField(name, f"must be a list of numbers, found {shown(values)}.")
    found = tuple(values)
    if not 1 <= len(found) <= MAX_STUDY_RUNS:
        raise InvalidField(name, f"must hold 1 to {MAX_STUDY_RUNS:,} numbers, found {len(found):,}.")
    for index, value in enumerate(found):
        if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
            raise InvalidField(f"{name}[{index}]", f"must be a number, found {shown(value)}.")
        try:
            finite = math.isfinite(value)
        except OverflowError:  # an integer beyond the floats, as a hand-edited file may hold
            raise InvalidField(
                f"{name}[{index}]", f"is too large to be a number, found {shown(value)}: give a value below 1e308."
            ) from None
        if not finite:
            raise InvalidField(f"{name}[{index}]", f"must be finite, found {value!r}.")
    return tuple(float(value) for value in found)


def _span(parameter: str, values: tuple[float, ...]) -> str:
    return f"{parameter} from {min(values):g} to {max(values):g}"


@dataclass(frozen=True, eq=False)
class Study:
    """``base`` run again for each of ``values`` of ``parameter`` (one of :data:`STUDIED`), or over a grid.

    ``base`` is a Given-signal record (formulas or a loaded CSV); every value is checked by
    building its run's record, so a bad one raises ARG_ERROR naming it (``values[3]``).
    ``tolerance`` (m) is the settling band of its summaries (``None``: the band of
    :mod:`core.summary`). With ``second_parameter`` and ``second_values`` the study is a grid:
    run ``index`` has ``values[index // len(second_values)]`` and
    ``second_values[index % len(second_values)]`` (each value of the first, every value of the
    second), at most :data:`MAX_STUDY_RUNS` runs in all.
    """

    base: RunRecord
    parameter: str
    values: tuple[float, ...]
    tolerance: float | None = None
    second_parameter: str | None = None
    second_values: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.base, RunRecord) or self.base.mode is not Mode.GIVEN:
            found = (
                f"a {self.base.mode} ({_MODE_NAMES[self.base.mode]}) run"
                if isinstance(self.base, RunRecord)
                else shown(self.base)
            )
            raise InvalidField("base", f"must be a Given-signal run record, found {found}: switch to Given signal.")
        self._check_parameter("parameter", self.parameter)
        object.__setattr__(self, "values", _numbers(self.values, "values"))
        try:
            object.__setattr__(self, "tolerance", settling_tolerance(self.tolerance))
        except SimulationError as error:
            raise InvalidField("tolerance", f"is not a settling tolerance: {error.message}") from None
        if self.second_parameter is None:
            if len(self.second_values):
                raise InvalidField("second_values", "are given without a second_parameter: name it, or give none.")
        else:
            self._check_parameter("second_parameter", self.second_parameter)
            if self.second_parameter == self.parameter:
                raise InvalidField("second_parameter", f"is {self.parameter} again: a grid varies two parameters.")
            object.__setattr__(self, "second_values", _numbers(self.second_values, "second_values"))
            cells = len(self.values) * len(self.second_values)
            if cells > MAX_STUDY_RUNS:
                raise InvalidField(
                    "second_values",
                    f"make a grid of {len(self.values):,} × {len(self.second_values):,} = {cells:,} runs, more than "
                    f"a study's {MAX_STUDY_RUNS:,}: give fewer values.",
                )
        for name, parameter, values in self.axes_named():
            for index, value in enumerate(values):
                try:
                    parameters = with_value(self.base.parameters, parameter, value)
                    if parameter == "h":  # the one parameter a record checks against its input (the run's length)
                        self._record_of(parameters)
                except SimulationError as error:
                    raise InvalidField(
                        f"{name}[{index}]", f"({value!r}) is not a valid {parameter}: {error.message}"
                    ) from None

    def _check_parameter(self, name: str, parameter: object) -> None:
        problem = parameter_problem(self.base, parameter)
        if problem is not None:
            raise InvalidField(name, problem)

    def axes_named(self) -> list[tuple[str, str, tuple[float, ...]]]:
        """``(field, parameter, values)`` of each studied parameter: one, or two for a grid."""
        axes = [("values", self.parameter, self.values)]
        if self.second_parameter is not None:
            axes.append(("second_values", self.second_parameter, self.second_values))
        return axes

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Study):
            return NotImplemented
        return self._key() == other._key()

    def _key(self) -> tuple[object, ...]:
        return (self.base, self.parameter, self.values, self.tolerance, self.second_parameter, self.second_values)

    __hash__ = None  # type: ignore[assignment]

    def __len__(self) -> int:
        return len(self.values) * (len(self.second_values) if self.is_grid else 1)

    @property
    def is_grid(self) -> bool:
        """True for a study of two parameters (a map)."""
        return self.second_parameter is not None

    @property
    def shape(self) -> tuple[int, int]:
        """``(len(values), len(second_values))``; ``(len(values), 1)`` for a study of one parameter."""
        return len(self.values), len(self.second_values) if self.is_grid else 1

    def cell(self, index: int) -> tuple[int, int]:
        """Run ``index``'s place in the grid: ``(i, j)``, its value ``values[i]`` and ``second_values[j]`` (j = 0 alone)."""
        if not 0 <= index < len(self):
            raise IndexError(f"run {index} of a study of {len(self)} runs")
        return divmod(index, self.shape[1])

    def settings(self, index: int) -> tuple[tuple[str, float], ...]:
        """The studied parameters of run ``index`` with their values: ``(("gain", 10.0),)`` or two pairs."""
        i, j = self.cell(index)
        pairs = [(self.parameter, self.values[i])]
        if self.second_parameter is not None:
            pairs.append((self.second_parameter, self.second_values[j]))
        return tuple(pairs)

    def record(self, index: int) -> RunRecord:
        """The record of run ``index``: the base with its value(s) for the parameter(s) (no summary, no number)."""
        changed = self.base.parameters
        for parameter, value in self.settings(index):
            changed = with_value(changed, parameter, value)
        return self._record_of(changed)

    def _record_of(self, parameters: RunParameters) -> RunRecord:
        """The base with ``parameters``: a record of its own (the checks of a record made)."""
        return replace(self.base, parameters=parameters, summary=None, stopped_after=None, number=None)

    def describe(self) -> str:
        """The study in a few words, e.g. ``50 runs of gain from 1 to 100``."""
        runs = f"{len(self)} run{'s' if len(self) != 1 else ''}"
        if self.second_parameter is None:
            return f"{runs} of {_span(self.parameter, self.values)}"
        first, second = _span(self.parameter, self.values), _span(self.second_parameter, self.second_values)
        return f"{runs}: {first} × {second}"


@dataclass(frozen=True, eq=False)
class StudyRecord:
    """A study as a session keeps it: the :class:`Study` and the summaries of its first runs, in order.

    ``summaries`` may be fewer than the study's runs (a cancelled study keeps the runs done).
    """

    study: Study
    summaries: tuple[RunSummary, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.study, Study):
            raise InvalidField("study", f"must be a Study, found {shown(self.study)}.")
        object.__setattr__(self, "summaries", tuple(self.summaries))
        if len(self.summaries) > len(self.study):
            raise InvalidField(
                "summaries",
                f"holds {len(self.summaries)} runs, more than the study's {len(self.study)} values.",
            )
        for index, summary in enumerate(self.summaries):
            if not isinstance(summary, RunSummary):
                raise InvalidField(f"summaries[{index}]", f"must be a core.summary.RunSummary, found {shown(summary)}.")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, StudyRecord):
            return NotImplemented
        return (
            self.study == other.study
            and len(self.summaries) == len(other.summaries)
            and all(same_summary(a, b) for a, b in zip(self.summaries, other.summaries, strict=True))
        )

    __hash__ = None  # type: ignore[assignment]

    @property
    def complete(self) -> bool:
        """True when every value of the study has its summary (it was not cancelled)."""
        return len(self.summaries) == len(self.study)
