"""The original's ``sim_struct`` as a description of runs: its fields, their checks, and the references it holds (no Qt)."""

from __future__ import annotations

import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from core import (
    DEFAULT_GAIN,
    ArgError,
    Arm,
    EdgePolicy,
    Elbow,
    InfiniteSignalError,
    InvalidInputSizeError,
    InvalidStructError,
    Mode,
    ModeError,
    PlotMode,
    PlotModeError,
    Reference,
    Solver,
    StartPose,
)
from core.checks import checked_choice, positive_number, shown
from core.law import Law, ResolvedRate, is_law, parse_law
from core.start import StartKeywords
from core.vocabulary import FloatArray

#: The original's ``plot_mode_num``: 0, 1, 2.
PLOT_MODE_NUMBERS: tuple[PlotMode, ...] = (PlotMode.NONE, PlotMode.TRACE, PlotMode.TRACE_AND_LINKS)
#: The original's switching parameter ``sw``: 1 for mode 1, 2 for mode 2, -1 for mode 3.
SWITCH_BY_MODE: dict[Mode, int] = {Mode.GIVEN: 1, Mode.DRAWN: 2, Mode.LIVE: -1}
MODE_BY_SWITCH: dict[int, Mode] = {switch: mode for mode, switch in SWITCH_BY_MODE.items()}
#: Fields every description has: the original's struct's names (``plot_mode_number``, this project's
#: earlier name, is accepted for ``plot_mode_num`` too).
REQUIRED_FIELDS: tuple[str, ...] = ("h_step", "l1", "l2", "vmax", "sw", "plot_mode_num")
FIELD_ALIASES: dict[str, str] = {"plot_mode_number": "plot_mode_num"}
#: Fields a Given-signal description also needs (one entry per run in each).
OFFLINE_FIELDS: tuple[str, ...] = ("n", "tmin", "tmax", "q1_initial", "q2_initial", "xstar", "xstardot")
_STRUCT_MESSAGE = "The argument sim_struct lacks at least one requested field"


def _is_number(value: object) -> bool:
    # A type check only (the struct's fields must be numbers); their values go through core.checks.
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def plot_mode_num_of(plot_mode: object) -> int:
    """The original's ``plot_mode_str2int``: 0, 1, 2 for NO_PLOT, PLOT_NO_LINKS, PLOT_WITH_LINKS."""
    if isinstance(plot_mode, str) and plot_mode in set(PlotMode):
        return PLOT_MODE_NUMBERS.index(PlotMode(plot_mode))
    allowed = ", ".join(PLOT_MODE_NUMBERS)
    raise PlotModeError(f"Given plot mode is not valid: {shown(plot_mode)}. Use one of {allowed}.")


def checked_mode(mode: object) -> Mode:
    """The original's mode names, MODE_ERROR for anything else."""
    if isinstance(mode, str) and mode in set(Mode):
        return Mode(mode)
    raise ModeError(f"Given mode is not valid: {shown(mode)}. Use one of {', '.join(Mode)}.")


def check_mode_pair(mode: Mode, plot_mode_num: int) -> None:
    """MODE_ERROR for Live follow without a plot, as the original."""
    if mode is Mode.LIVE and plot_mode_num == 0:
        raise ModeError(
            "Mode and plot mode are not compatible: ONLINE draws the arm as you move the cursor, "
            "so it needs PLOT_NO_LINKS or PLOT_WITH_LINKS, not NO_PLOT."
        )


def row_vector(name: str, values: object) -> FloatArray:
    """``xs`` or ``ys`` as a flat float array: a list, a 1-D array or one row (1×N); a column or a matrix is refused.

    The original refuses a column (N×1) with INVALID_INPUT_SIZE_ERROR, as here. It reads a 2×N
    ``xs`` as x and y (its second row taken for y, ``ys`` for a third column nobody reads):
    refused here too, so a signal is never half-read.
    """
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ArgError(f"{name} must be a row vector of numbers.") from None
    if array.ndim > 2 or (array.ndim == 2 and array.shape[0] > 1):
        kind = "a column" if array.ndim == 2 and array.shape[1] == 1 else "an array"
        raise InvalidInputSizeError(
            f"{name} must be a row vector, got {kind} of shape {array.shape}. "
            "Each component must be a row vector with floor((tmax-tmin)/h)+1 columns."
        )
    return array.reshape(-1)


def read_only(array: np.ndarray[Any, Any]) -> np.ndarray[Any, np.dtype[np.float64]]:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class SimulationDescription:
    """What ``prepare_simulation`` returns: the original's ``sim_struct`` fields, plus this project's settings.

    ``tmin``, ``tmax``, ``q1_initial``, ``q2_initial`` have one entry per run (``tmax`` as
    given, which may lie past the last sample) and ``xstar[i]`` / ``xstardot[i]`` are
    ``(samples, 3)`` arrays ``[t x y]`` and ``[t xdot ydot]`` on the signal's own grid (coarser
    than ``h_step`` when a larger step was clamped; :meth:`references` reads them at ``h_step``)
    (filled for OFFLINE_GIVEN only: in the other modes the curves are drawn in the window
    that :func:`start_simulation` opens, so ``n`` is 0). ``gain``, ``solver``, ``elbow``,
    ``edge``, ``start_offset``, ``start_q`` and ``law`` are this project's additions, with the
    original's behaviour as default (``q1_initial``, ``q2_initial`` then hold the start pose
    they give, for OFFLINE_GIVEN; the window starts every run of every mode there). ``law``
    is a :mod:`core.law` law (a dict may give its text form, ``"dls:0.05"``).
    """

    h_step: float
    l1: float
    l2: float
    vmax: float
    sw: int
    plot_mode_num: int
    n: int = 0
    tmin: tuple[float, ...] = ()
    tmax: tuple[float, ...] = ()
    q1_initial: tuple[float, ...] = ()
    q2_initial: tuple[float, ...] = ()
    xstar: tuple[np.ndarray[Any, np.dtype[np.float64]], ...] = field(default=(), repr=False)
    xstardot: tuple[np.ndarray[Any, np.dtype[np.float64]], ...] = field(default=(), repr=False)
    gain: float = DEFAULT_GAIN
    solver: Solver = Solver.EULER
    elbow: Elbow = Elbow.UP
    edge: EdgePolicy = EdgePolicy.STOP
    start_offset: tuple[float, float] | None = None
    start_q: tuple[float, float] | None = None
    law: Law = ResolvedRate()  # noqa: RUF009  # a frozen dataclass: one shared value is what is wanted

    @property
    def mode(self) -> Mode:
        """``OFFLINE_GIVEN``, ``OFFLINE_MANUAL`` or ``ONLINE`` (from ``sw``)."""
        return MODE_BY_SWITCH[self.sw]

    @property
    def plot_mode(self) -> PlotMode:
        """``NO_PLOT``, ``PLOT_NO_LINKS`` or ``PLOT_WITH_LINKS`` (from ``plot_mode_num``)."""
        return PLOT_MODE_NUMBERS[self.plot_mode_num]

    @property
    def headless(self) -> bool:
        """True for OFFLINE_GIVEN with NO_PLOT: the runs need no window."""
        return self.sw == 1 and self.plot_mode_num == 0

    def arm(self) -> Arm:
        """The arm of the description."""
        return Arm(self.l1, self.l2)

    @property
    def start(self) -> StartPose | None:
        """Where each run starts off its path (``start_offset`` or ``start_q``); ``None``: on it."""
        return StartPose.of(self.start_offset, self.start_q)

    def references(self) -> list[Reference]:
        """The given reference signals (OFFLINE_GIVEN), one per run, at step ``h_step``.

        ``xstar[i]`` and ``xstardot[i]`` are read as the original's model reads them
        (:meth:`core.Reference.from_workspace`): as they are when their times are ``h_step``
        apart, else interpolated linearly between their rows (an ``h_step`` clamped to 0.01 s).
        """
        return [
            Reference.from_workspace(signal, speed, self.h_step)
            for signal, speed in zip(self.xstar, self.xstardot, strict=True)
        ]

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict, which :func:`start_simulation` also accepts."""
        return {name: getattr(self, name) for name in self.__dataclass_fields__}

    @classmethod
    def from_struct(cls, sim: SimulationDescription | Mapping[str, Any]) -> SimulationDescription:
        """A description from itself or a dict of its fields; INVALID_STRUCT_ERROR if fields lack or have wrong types."""
        if isinstance(sim, SimulationDescription):
            return sim
        if not isinstance(sim, Mapping):
            raise InvalidStructError(
                f"{_STRUCT_MESSAGE}: start_simulation needs what prepare_simulation returned (or a dict "
                f"of its fields), not {type(sim).__name__}."
            )
        sim = {FIELD_ALIASES.get(str(name), name): value for name, value in sim.items()}
        missing = [name for name in REQUIRED_FIELDS if name not in sim]
        if _reads_offline_fields(sim.get("sw")):
            missing += [name for name in OFFLINE_FIELDS if name not in sim]
        if missing:
            raise InvalidStructError(f"{_STRUCT_MESSAGE}: missing {', '.join(repr(name) for name in missing)}.")
        values: dict[str, Any] = {}
        for name, unit in (("h_step", "s"), ("l1", "m"), ("l2", "m"), ("vmax", "m/s")):
            if not _is_number(sim[name]):
                raise InvalidStructError(f"Field {name!r} of sim_struct must be a number, got {shown(sim[name])}.")
            values[name] = positive_number(name, sim[name], unit)
        switch, plot_number = sim["sw"], sim["plot_mode_num"]
        for name, value in (("sw", switch), ("plot_mode_num", plot_number)):
            if not isinstance(value, (int, np.integer)) or isinstance(value, (bool, np.bool_)):
                raise InvalidStructError(f"Field {name!r} of sim_struct must be a whole number, got {shown(value)}.")
        if switch not in MODE_BY_SWITCH:
            # The original's start_simulation: ARG_ERROR, in one check with l1, l2 and h_step.
            raise ArgError(f"At least one invalid simulation parameter: sw = {shown(switch)} (use 1, 2 or -1).")
        if plot_number not in (0, 1, 2):
            raise PlotModeError(f"Given plot mode is not valid: plot_mode_num = {shown(plot_number)} (use 0, 1 or 2).")
        check_mode_pair(MODE_BY_SWITCH[int(switch)], int(plot_number))
        extras = _struct_extras(sim)
        offline: dict[str, Any] = {}
        if switch == 1:
            offline = _struct_runs(sim)
        return cls(**values, sw=int(switch), plot_mode_num=int(plot_number), **offline, **extras)


def _reads_offline_fields(switch: object) -> bool:
    """True for an ``sw`` whose description must have the Given-signal fields: 1, and, as the original reads them for
    every ``sw > 0``, any other positive number but 2 (twolink draws mode 2's strokes in the window, so it has none)."""
    return _is_number(switch) and switch > 0 and switch != 2  # type: ignore[operator]  # a real number


def _struct_extras(sim: Mapping[str, Any]) -> dict[str, Any]:
    extras: dict[str, Any] = {}
    if "gain" in sim:
        if not _is_number(sim["gain"]):
            raise InvalidStructError(f"Field 'gain' of sim_struct must be a number, got {shown(sim['gain'])}.")
        extras["gain"] = positive_number("gain", sim["gain"], "1/s")
    choices: tuple[tuple[str, type[Solver] | type[Elbow] | type[EdgePolicy]], ...] = (
        ("solver", Solver),
        ("elbow", Elbow),
        ("edge", EdgePolicy),
    )
    for name, kind in choices:
        if name in sim:
            if not isinstance(sim[name], str):
                raise InvalidStructError(f"Field {name!r} of sim_struct must be text, got {shown(sim[name])}.")
            extras[name] = checked_choice(name, sim[name], kind)
    for name in ("start_offset", "start_q"):
        if sim.get(name) is not None and not _is_pair(sim[name]):
            raise InvalidStructError(
                f"Field {name!r} of sim_struct must be two numbers or None, got {shown(sim[name])}."
            )
    start = StartPose.of(sim.get("start_offset"), sim.get("start_q"))
    extras.update(start_fields(start))
    if sim.get("law") is not None:
        law = sim["law"]
        if not (isinstance(law, str) or is_law(law)):
            raise InvalidStructError(f"Field 'law' of sim_struct must be a law or its text form, got {shown(law)}.")
        extras["law"] = parse_law(law)  # text that names no law is ARG_ERROR, as the keyword's
    return extras


def _is_pair(value: object) -> bool:
    if isinstance(value, np.ndarray):
        value = value.tolist() if value.ndim == 1 else None
    return isinstance(value, (list, tuple)) and len(value) == 2 and all(_is_number(item) for item in value)


def start_fields(start: StartPose | None) -> StartKeywords:
    """The description's ``start_offset`` or ``start_q`` field for ``start`` (none for a start on the path).

    Every mode takes it: headless runs pass it to core, the window shows it as its start pose.
    """
    return {} if start is None else start.keywords()


def _per_run_numbers(sim: Mapping[str, Any], name: str, runs: int) -> tuple[float, ...]:
    value = sim[name]
    # A MATLAB scalar is a 1x1 array: accept a bare number for a single run.
    values = [value] if _is_number(value) else value
    if isinstance(values, np.ndarray):
        values = values.reshape(-1).tolist()
    if not isinstance(values, Sequence) or isinstance(values, str) or len(values) != runs:
        raise InvalidStructError(
            f"Field {name!r} of sim_struct must hold {runs} number(s), one per run; got {shown(value)}."
        )
    if not all(_is_number(item) for item in values):
        raise InvalidStructError(f"Field {name!r} of sim_struct must hold numbers; got {shown(value)}.")
    return tuple(float(item) for item in values)


def _per_run_tables(sim: Mapping[str, Any], name: str, runs: int) -> tuple[np.ndarray, ...]:
    value = sim[name]
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != runs:
        raise InvalidStructError(f"Field {name!r} of sim_struct must be a list of {runs} array(s), one per run.")
    tables = []
    for index, table in enumerate(value, start=1):
        try:
            array = np.asarray(table, dtype=float)
        except (TypeError, ValueError):
            raise InvalidStructError(f"Field {name!r} of sim_struct, run {index}: not an array of numbers.") from None
        if array.ndim != 2 or array.shape[1] != 3 or array.shape[0] == 0:
            raise InvalidStructError(
                f"Field {name!r} of sim_struct, run {index}: expected an array of shape (samples, 3) "
                f"with columns t, x, y; got shape {array.shape}."
            )
        if not np.all(np.isfinite(array)):
            raise InfiniteSignalError(f"Reference signal {index} is not finite: {name} holds NaN or infinity.")
        tables.append(read_only(array))
    return tuple(tables)


def _struct_runs(sim: Mapping[str, Any]) -> dict[str, Any]:
    runs = sim["n"]
    if not isinstance(runs, (int, np.integer)) or isinstance(runs, (bool, np.bool_)):
        raise InvalidStructError(f"Field 'n' of sim_struct must be a whole number of runs, got {shown(runs)}.")
    if runs < 1:
        raise ArgError(f"Field 'n' of sim_struct must be at least 1 run, got {shown(runs)}.")
    runs = int(runs)
    fields_by_run: dict[str, Any] = {"n": runs}
    for name in ("tmin", "tmax", "q1_initial", "q2_initial"):
        fields_by_run[name] = _per_run_numbers(sim, name, runs)
    for index, (start, end) in enumerate(zip(fields_by_run["tmin"], fields_by_run["tmax"], strict=True), start=1):
        if end < start:  # the original's check; tmin == tmax is one sample
            raise ArgError(
                f"At least one invalid simulation parameter: run {index} has tmax = {end!r} s before tmin = {start!r} s."
            )
    xstar = _per_run_tables(sim, "xstar", runs)
    xstardot = _per_run_tables(sim, "xstardot", runs)
    for index, (signal, speed) in enumerate(zip(xstar, xstardot, strict=True), start=1):
        if signal.shape != speed.shape:
            raise InvalidStructError(
                f"Fields 'xstar' and 'xstardot' of sim_struct, run {index}: shapes {signal.shape} and {speed.shape} differ."
            )
    fields_by_run["xstar"] = xstar
    fields_by_run["xstardot"] = xstardot
    return fields_by_run
