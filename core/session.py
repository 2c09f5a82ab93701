"""Sessions: the window's parameters and every run's inputs, saved as JSON so each run replays bit for bit."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any, TypeVar

import numpy as np

from core import fields as check
from core.arm import Arm
from core.atomic import AtomicTextFile
from core.bounded import read_bounded
from core.checks import file_path, shown
from core.errors import ArgError, FileError, FileFormatError, FirstPointNotReachableError, SimulationError
from core.fields import InvalidField, within
from core.inputs import INPUT_KINDS_BY_MODE, CursorInput, ExpressionInput, RunInput, SamplesInput, Stroke, input_kinds
from core.law import Law, ResolvedRate
from core.live import LiveSimulator
from core.reference import Reference
from core.results import RunResult
from core.simulator import DEFAULT_GAIN, Simulator
from core.start import StartKeywords, StartPose
from core.summary import RunSummary as StudyLine
from core.version import __version__
from core.vocabulary import EdgePolicy, Elbow, FloatArray, Mode, PlotMode, RunStatus, Solver

FORMAT_NAME = "twolink-session"
FORMAT_VERSION = 2
#: The version of a file that holds studies; a session without studies is written as :data:`FORMAT_VERSION`,
#: so twolink versions from before studies still open it.
STUDIES_VERSION = 3
#: What changed since each older version, for a replay that comes out different.
#: Version 1 (twolink 0.1) sampled formulas at tmin + k*h rather than on MATLAB's colon, and
#: could start q1 2π off; its files still open, and their runs are replayed by today's rules.
CHANGES_SINCE: Mapping[int, str] = MappingProxyType(
    {
        1: "it was saved by twolink 0.1, which sampled formulas on a slightly different time grid (not MATLAB's "
        "colon) and could start q1 2π off: today's replay follows today's rules",
    }
)
READABLE_VERSIONS = (1, FORMAT_VERSION, STUDIES_VERSION)
#: The largest session file read (bytes): a reference or a live run of 10,000,000 samples, the most a run may
#: hold, takes under 700 MB. A larger file (or a device, an endless pipe) is refused before it is read whole.
MAX_SESSION_BYTES = 1 << 30
_SESSION_ADVICE = "it is not a session twolink saved; choose the session file itself."

#: The window's parameters a session stores, with the value used when the GUI leaves one out.
#: ``speed`` is the playback speed factor, ``math.inf`` meaning "as fast as possible" (``None``
#: is taken to mean the same; the file writes it as ``null``, which JSON has for lack of infinity);
#: ``retime`` is the "Retime to vmax" option of Draw, then simulate.
DEFAULT_PARAMETERS: Mapping[str, Any] = MappingProxyType(
    {
        "mode": Mode.GIVEN,
        "plot_mode": PlotMode.TRACE_AND_LINKS,
        "l1": 1.0,
        "l2": 0.8,
        "vmax": 1.0,
        "h": 0.001,
        "gain": DEFAULT_GAIN,
        "solver": Solver.RK4,
        "elbow": Elbow.UP,
        "speed": 1.0,
        "tmin": -0.1,
        "tmax": 1.0,
        "x_expr": "0.6*cos(t)",
        "y_expr": "0.6*sin(t)",
        "edge": EdgePolicy.STOP,
        "retime": False,
    }
)
_CHOICES: Mapping[str, type[Mode] | type[PlotMode] | type[Solver] | type[Elbow] | type[EdgePolicy]] = {
    "mode": Mode,
    "plot_mode": PlotMode,
    "solver": Solver,
    "elbow": Elbow,
    "edge": EdgePolicy,
}


# --------------------------------------------------------------------------- parameters
def validate_parameters(parameters: Mapping[str, Any], *, fill_defaults: bool = True) -> dict[str, Any]:
    """The window parameters checked against :data:`DEFAULT_PARAMETERS` (known keys, right types).

    Missing keys take their default when ``fill_defaults``; an unknown key or a wrong
    value raises ARG_ERROR naming it. The relation between fields (tmin < tmax, a valid
    expression) is not checked: a window may be saved while a field is being edited.
    """
    if not isinstance(parameters, Mapping):
        raise InvalidField("", f"must be a mapping of parameter names to values, found {shown(parameters)}.")
    unknown = sorted(str(key) for key in parameters if key not in DEFAULT_PARAMETERS and key != "start")
    if unknown:
        raise InvalidField(unknown[0], f"is not a known parameter (known: {', '.join(DEFAULT_PARAMETERS)}, start).")
    checked: dict[str, Any] = {}
    for key, default in DEFAULT_PARAMETERS.items():
        if key not in parameters:
            if not fill_defaults:
                raise InvalidField(key, "is missing.")
            checked[key] = default
            continue
        value = parameters[key]
        if key in ("l1", "l2"):
            checked[key] = check.length(value, key)
        elif key in ("vmax", "h", "gain"):
            checked[key] = check.number(value, key, positive=True)
        elif key in ("tmin", "tmax"):
            checked[key] = check.number(value, key)
        elif key == "speed":
            fastest = value is None or (isinstance(value, (int, float)) and value == math.inf)
            checked[key] = math.inf if fastest else check.number(value, key, positive=True)
        elif key == "retime":
            checked[key] = check.flag(value, key)
        elif key in _CHOICES:
            checked[key] = check.choice(value, key, _CHOICES[key])
        else:
            checked[key] = check.text(value, key)
    # Optional, as a run record's: the panel's start pose off the path (absent or null: on it).
    start = parameters.get("start")
    if start is not None:
        checked["start"] = start if isinstance(start, StartPose) else _start_from_document(start, "start")
    return checked


@dataclass(frozen=True)
class RunParameters:
    """The arm and controller settings of one run; ``edge`` matters for live runs, ``retime_vmax`` for offline ones.

    ``start`` is where the run starts off its path (``None``: on it, at the inverse
    kinematics of its first point); a file holds it only when it is set.
    """

    l1: float
    l2: float
    vmax: float
    h: float
    gain: float = DEFAULT_GAIN
    solver: Solver = Solver.RK4
    elbow: Elbow = Elbow.UP
    edge: EdgePolicy = EdgePolicy.STOP
    retime_vmax: float | None = None
    start: StartPose | None = None
    law: Law = ResolvedRate()  # frozen, so one shared default is safe

    def __post_init__(self) -> None:
        for name in ("l1", "l2"):
            object.__setattr__(self, name, check.length(getattr(self, name), name))
        for name in ("vmax", "h", "gain"):
            object.__setattr__(self, name, check.number(getattr(self, name), name, positive=True))
        object.__setattr__(self, "solver", check.choice(self.solver, "solver", Solver))
        object.__setattr__(self, "elbow", check.choice(self.elbow, "elbow", Elbow))
        object.__setattr__(self, "edge", check.choice(self.edge, "edge", EdgePolicy))
        object.__setattr__(self, "retime_vmax", check.optional_number(self.retime_vmax, "retime_vmax", positive=True))
        if self.start is not None and not isinstance(self.start, StartPose):
            raise InvalidField("start", f"must be a StartPose or null, found {shown(self.start)}.")
        object.__setattr__(self, "law", check.law(self.law, "law"))

    @classmethod
    def of(
        cls,
        l1: float,
        l2: float,
        vmax: float,
        h: float,
        gain: float = DEFAULT_GAIN,
        solver: Solver | str = Solver.RK4,
        elbow: Elbow | str = Elbow.UP,
        edge: EdgePolicy | str = EdgePolicy.STOP,
        retime_vmax: float | None = None,
        start: StartPose | None = None,
        law: Law | str | None = None,
    ) -> RunParameters:
        """Run parameters whose choices may be given as text (``"euler"``, ``"dls:0.05"``), each checked under its name."""
        return cls(
            l1,
            l2,
            vmax,
            h,
            gain,
            check.choice(solver, "solver", Solver),
            check.choice(elbow, "elbow", Elbow),
            check.choice(edge, "edge", EdgePolicy),
            retime_vmax,
            start,
            check.law(ResolvedRate() if law is None else law, "law"),
        )

    def arm(self) -> Arm:
        """The arm these parameters describe."""
        return Arm(self.l1, self.l2)

    def start_keywords(self) -> StartKeywords:
        """``start_offset`` or ``start_q`` for the simulators, as the run was made; none for a start on the path."""
        return {} if self.start is None else self.start.keywords()


# --------------------------------------------------------------------------- runs
@dataclass(frozen=True)
class RunSummary:
    """What a run produced, as the runs table shows it: used to check that a replay matches."""

    samples: int
    duration: float
    max_error: float
    status: RunStatus
    message: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "samples", check.count(self.samples, "samples"))
        check.run_length(self.samples, "samples")
        object.__setattr__(self, "duration", check.number(self.duration, "duration"))
        object.__setattr__(self, "max_error", check.number(self.max_error, "max_error"))
        object.__setattr__(self, "status", check.choice(self.status, "status", RunStatus))
        object.__setattr__(self, "message", check.text(self.message, "message"))

    @classmethod
    def of(cls, run_result: RunResult) -> RunSummary:
        """The summary of a finished run."""
        return cls(len(run_result), run_result.duration, run_result.max_error, run_result.status, run_result.message)

    def matches(self, run_result: RunResult) -> bool:
        """True when ``run_result`` has exactly this summary (same samples, duration, error, status)."""
        return self == RunSummary.of(run_result)


@dataclass(frozen=True, eq=False)
class RunRecord:
    """How to reproduce one run: its mode, parameters and input, and (once run) its summary.

    Build one with :meth:`given`, :meth:`given_samples`, :meth:`stroke`, :meth:`live`
    or :meth:`from_live_simulator`, then attach the result with :meth:`with_summary`.
    ``stopped_after`` is the number of samples an offline run had when the user pressed
    Stop (``with_summary`` sets it from a run whose status is ``"stopped"``): a replay
    stops there too. A live run's cursor samples end at its release; ``catch_up`` says the
    run went on after it until the arm caught up (:meth:`core.LiveSimulator.release`), and
    such a run has a ``stopped_after`` when Stop cut its catch-up short. Live runs recorded
    before the catch-up existed have none (``catch_up`` false): they replay ending at the release.
    ``number`` is the run's number in the window that made it (``None``: not numbered).
    """

    mode: Mode
    parameters: RunParameters
    input: RunInput
    summary: RunSummary | None = None
    stopped_after: int | None = None
    number: int | None = None
    catch_up: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "mode", check.choice(self.mode, "mode", Mode))
        if not isinstance(self.parameters, RunParameters):
            raise InvalidField("parameters", f"must be RunParameters, found {shown(self.parameters)}.")
        if not isinstance(self.input, INPUT_KINDS_BY_MODE[self.mode]):
            found = getattr(self.input, "kind", shown(self.input))
            raise InvalidField("input", f"of this {self.mode} run must be {input_kinds(self.mode)}, found {found}.")
        if self.summary is not None and not isinstance(self.summary, RunSummary):
            raise InvalidField("summary", f"must be a RunSummary or null, found {shown(self.summary)}.")
        if self.number is not None:
            object.__setattr__(self, "number", check.count(self.number, "number"))
            if self.number < 1:
                raise InvalidField("number", f"must be at least 1, found {shown(self.number)}.")
        object.__setattr__(self, "catch_up", check.flag(self.catch_up, "catch_up"))
        if self.catch_up and self.mode is not Mode.LIVE:
            raise InvalidField("catch_up", f"can be true for a live run only, not for this {self.mode} run.")
        if self.stopped_after is not None:
            object.__setattr__(self, "stopped_after", check.count(self.stopped_after, "stopped_after"))
            if (self.mode is Mode.LIVE and not self.catch_up) or self.stopped_after < 1:
                raise InvalidField(
                    "stopped_after",
                    "must be null for a live run without catch_up and at least 1 otherwise, "
                    f"found {shown(self.stopped_after)}.",
                )
        h = self.parameters.h
        if isinstance(self.input, SamplesInput) and self.input.h != h:
            raise InvalidField("input.h", f"({self.input.h!r}) must equal the run's step parameters.h ({h!r}).")
        with within("input"):
            if isinstance(self.input, ExpressionInput):
                check.run_length((self.input.tmax - self.input.tmin) / h + 1, "")
            elif isinstance(self.input, SamplesInput):
                check.run_length(self.input.t.size, "")
            elif isinstance(self.input, Stroke):
                check.run_length(self.input.duration_bound(self.parameters.retime_vmax) / h + 1, "")
            else:
                # The last cursor sample may be the one the sample cap refused, which ended the run
                # (LiveSimulator.push): the replay is refused there too. The samples before it are the run.
                last = self.input.t[-2] if self.input.t.size > 1 else self.input.t[-1]
                check.run_length((float(last) - float(self.input.t[0])) / h + 1, "")

    __eq__ = check.equal_fields
    __hash__ = None  # type: ignore[assignment]

    # ------------------------------------------------------------ constructors
    @classmethod
    def given(
        cls,
        x_expr: str,
        y_expr: str,
        tmin: float,
        tmax: float,
        *,
        l1: float,
        l2: float,
        vmax: float,
        h: float,
        gain: float = DEFAULT_GAIN,
        solver: Solver | str = Solver.RK4,
        elbow: Elbow | str = Elbow.UP,
        start: StartPose | None = None,
        retime_vmax: float | None = None,
        law: Law | str | None = None,
    ) -> RunRecord:
        """A Given-signal run of the expressions ``x_expr, y_expr`` on ``tmin:h:tmax`` (retimed to ``retime_vmax``)."""
        return cls(
            Mode.GIVEN,
            RunParameters.of(l1, l2, vmax, h, gain, solver, elbow, start=start, retime_vmax=retime_vmax, law=law),
            ExpressionInput(x_expr, y_expr, tmin, tmax),
        )

    @classmethod
    def given_samples(
        cls,
        t: Sequence[float] | FloatArray,
        x: Sequence[float] | FloatArray,
        y: Sequence[float] | FloatArray,
        *,
        l1: float,
        l2: float,
        vmax: float,
        h: float,
        gain: float = DEFAULT_GAIN,
        solver: Solver | str = Solver.RK4,
        elbow: Elbow | str = Elbow.UP,
        name: str = "",
        start: StartPose | None = None,
        retime_vmax: float | None = None,
        law: Law | str | None = None,
    ) -> RunRecord:
        """A Given-signal run of samples (a loaded CSV: pass its reference's ``t, x, y, h`` and the file name)."""
        samples = SamplesInput(check.samples(t, "t"), check.samples(x, "x"), check.samples(y, "y"), h, name)
        parameters = RunParameters.of(
            l1, l2, vmax, h, gain, solver, elbow, start=start, retime_vmax=retime_vmax, law=law
        )
        return cls(Mode.GIVEN, parameters, samples)

    @classmethod
    def stroke(
        cls,
        times: Sequence[float] | FloatArray,
        xs: Sequence[float] | FloatArray,
        ys: Sequence[float] | FloatArray,
        *,
        l1: float,
        l2: float,
        vmax: float,
        h: float,
        gain: float = DEFAULT_GAIN,
        solver: Solver | str = Solver.RK4,
        elbow: Elbow | str = Elbow.UP,
        retime_vmax: float | None = None,
        start: StartPose | None = None,
        law: Law | str | None = None,
    ) -> RunRecord:
        """A Draw-then-simulate run of one stroke's raw points (``Reference.from_stroke`` inputs)."""
        return cls(
            Mode.DRAWN,
            RunParameters.of(l1, l2, vmax, h, gain, solver, elbow, retime_vmax=retime_vmax, start=start, law=law),
            Stroke(check.samples(times, "times"), check.samples(xs, "xs"), check.samples(ys, "ys")),
        )

    @classmethod
    def live(
        cls,
        cursor_samples: np.ndarray[Any, Any] | Sequence[Sequence[float]],
        *,
        l1: float,
        l2: float,
        vmax: float,
        h: float,
        gain: float = DEFAULT_GAIN,
        solver: Solver | str = Solver.RK4,
        elbow: Elbow | str = Elbow.UP,
        edge: EdgePolicy | str = EdgePolicy.STOP,
        start: StartPose | None = None,
        catch_up: bool = False,
        law: Law | str | None = None,
    ) -> RunRecord:
        """A Live-follow run from its pushed cursor samples, an ``(n, 3)`` array of ``t, x, y`` rows.

        ``catch_up``: the run went on after the release until the arm caught up.
        """
        return cls(
            Mode.LIVE,
            RunParameters.of(l1, l2, vmax, h, gain, solver, elbow, edge, start=start, law=law),
            CursorInput.from_array(cursor_samples),
            catch_up=catch_up,
        )

    @classmethod
    def from_live_simulator(cls, simulator: LiveSimulator, run_result: RunResult | None = None) -> RunRecord:
        """The record of a live run, read from its simulator (call after ``finish()``), with its summary.

        ``run_result`` is the run the simulator made, when the caller has it already.
        """
        record = cls.live(
            simulator.cursor_samples,
            l1=simulator.arm.l1,
            l2=simulator.arm.l2,
            vmax=simulator.vmax,
            h=simulator.h,
            gain=simulator.gain,
            solver=simulator.solver,
            elbow=simulator.elbow,
            edge=simulator.edge,
            start=simulator.start_pose,
            catch_up=simulator.released,
            law=simulator.law,
        )
        return record.with_summary(simulator.result() if run_result is None else run_result)

    def with_summary(self, run_result: RunResult) -> RunRecord:
        """This record with the summary of ``run_result`` (the run it produced), and where it was stopped if it was."""
        stopped_after = self.stopped_after
        if run_result.status is RunStatus.STOPPED and (self.mode is not Mode.LIVE or self.catch_up):
            stopped_after = max(1, len(run_result))
        return replace(self, summary=RunSummary.of(run_result), stopped_after=stopped_after)

    # ------------------------------------------------------------ rebuilding
    def result_metadata(self) -> dict[str, Any]:
        """What a :class:`RunResult` of this run says of how it was made (for a run that failed before its first step)."""
        parameters = self.parameters
        return dict(
            mode=self.mode,
            l1=parameters.l1,
            l2=parameters.l2,
            vmax=parameters.vmax,
            h=parameters.h,
            gain=parameters.gain,
            solver=parameters.solver,
            elbow=parameters.elbow,
            edge=parameters.edge if self.mode is Mode.LIVE else None,
            law=parameters.law,
        )

    def reference(self) -> Reference:
        """The reference of an offline run, rebuilt exactly (may raise its SimulationError)."""
        parameters = self.parameters
        if isinstance(self.input, Stroke):
            return self.input.reference(parameters.h, parameters.retime_vmax)
        if isinstance(self.input, ExpressionInput):
            reference = self.input.reference(parameters.h)
        elif isinstance(self.input, SamplesInput):
            reference = self.input.reference()
        else:
            raise ArgError("A live run has no reference before it runs: replay it with replay_run().")
        # A given signal retimed to vmax ("Retime to vmax" in Given signal mode).
        return reference if parameters.retime_vmax is None else reference.retimed(parameters.retime_vmax)


def replay_run(record: RunRecord) -> RunResult:
    """Run ``record`` again; an error ends the run as it did the first time and the partial run is returned.

    Offline runs go through :class:`core.Simulator`, to the end or to where the user pressed
    Stop (``record.stopped_after``); live runs through a
    :class:`core.LiveSimulator` that is started at the first cursor sample, pushed every
    other one, released when the run caught up after its release (``record.catch_up``) and
    finished (or stopped where Stop cut the catch-up short), which reproduces a live run bit for bit.
    :class:`RunReplay` does the same a piece at a time.
    """
    replay = RunReplay(record)
    replay.step()
    assert replay.result is not None
    return replay.result


class RunReplay:
    """:func:`replay_run` a piece at a time: each :meth:`step` computes about ``samples`` more samples.

    The pieces give the same run bit for bit as one call: an offline run advances its
    :class:`core.Simulator` in pieces; a live run pushes the cursor samples a piece covers
    (and the next one, so the path up to there is complete) and advances to the piece's end,
    which :class:`core.LiveSimulator` makes independent of when it is advanced.
    ``result`` is ``None`` until the replay is done.
    """

    def __init__(self, record: RunRecord) -> None:
        if not isinstance(record, RunRecord):
            raise ArgError(f"replay_run needs a RunRecord, got {shown(record)}.")
        self.record = record
        self.result: RunResult | None = None
        self._metadata = record.result_metadata()
        self._simulator: Simulator | None = None
        self._live: LiveSimulator | None = None
        self._pushed = 1
        self._guarded(self._begin)

    @property
    def done(self) -> bool:
        """True once ``result`` holds the replayed run."""
        return self.result is not None

    @property
    def samples(self) -> int:
        """Samples computed so far."""
        if self.result is not None:
            return len(self.result)
        simulator = self._simulator if self._simulator is not None else self._live
        return 0 if simulator is None else len(simulator)

    def step(self, samples: int | None = None) -> bool:
        """Compute up to about ``samples`` more samples (all the rest when ``None``); True once done."""
        if self.result is None:
            self._guarded(lambda: self._step(samples))
        return self.result is not None

    def _guarded(self, work: Callable[[], None]) -> None:
        try:
            work()
        except SimulationError as error:
            if error.partial is not None and error.partial.status == error.code:
                self.result = error.partial
            else:
                self.result = RunResult.empty(**self._metadata, status=error.code, message=error.message)

    def _begin(self) -> None:
        record, parameters = self.record, self.record.parameters
        arm = parameters.arm()
        if not isinstance(record.input, CursorInput):
            self._simulator = Simulator(
                arm,
                record.reference(),
                parameters.vmax,
                parameters.gain,
                parameters.solver,
                parameters.elbow,
                record.mode,
                **parameters.start_keywords(),
                law=parameters.law,
            )
            return
        cursor = record.input
        live = LiveSimulator(
            arm,
            parameters.vmax,
            parameters.h,
            parameters.gain,
            parameters.solver,
            parameters.elbow,
            edge=parameters.edge,
            **parameters.start_keywords(),
            law=parameters.law,
        )
        try:
            live.start(float(cursor.t[0]), float(cursor.x[0]), float(cursor.y[0]))
        except FirstPointNotReachableError as error:
            # The live run never began; its partial says "ok" as it has no error yet.
            self.result = RunResult.empty(**self._metadata, status=error.code, message=error.message)
            return
        self._live = live

    def _step(self, samples: int | None) -> None:
        if self._simulator is not None:
            self._step_offline(self._simulator, samples)
        else:
            assert self._live is not None
            self._step_live(self._live, samples)

    def _step_offline(self, simulator: Simulator, samples: int | None) -> None:
        stopped_after = self.record.stopped_after
        goal = len(simulator.reference) if stopped_after is None else stopped_after
        remaining = goal - len(simulator)
        # Simulator starts with its first sample computed; advance raises the run's error with its partial.
        simulator.advance(remaining if samples is None else min(samples, remaining))
        if len(simulator) < goal and not simulator.finished:
            return
        result = simulator.result()
        if stopped_after is not None:
            summary = self.record.summary
            message = summary.message if summary is not None else f"Stopped by the user after {stopped_after} samples."
            result = result.with_status(RunStatus.STOPPED, message)
        self.result = result

    def _step_live(self, live: LiveSimulator, samples: int | None) -> None:
        cursor = self.record.input
        assert isinstance(cursor, CursorInput)
        # Two steps at least: advance_to leaves out a step whose time rounds past ``until``, so one could stall.
        until = math.inf if samples is None else live.time + max(2, samples) * live.h
        # Every sample up to ``until`` and the one after it, so the path is known all the way there.
        end = min(cursor.t.size, int(np.searchsorted(cursor.t, until, side="right")) + 1)
        for t, x, y in zip(
            cursor.t[self._pushed : end].tolist(),
            cursor.x[self._pushed : end].tolist(),
            cursor.y[self._pushed : end].tolist(),
            strict=True,
        ):
            live.push(t, x, y)
        self._pushed = max(self._pushed, end)
        if until < float(cursor.t[-1]):
            try:
                live.advance_to(until)
                return
            except SimulationError:
                pass  # the run ended there, as finish() reports
        elif self.record.catch_up and self._catch_up(live, float(cursor.t[0]), until):
            return
        # A catch-up cut short by Stop ends where it was stopped (stop() is finish() otherwise).
        self.result = live.stop() if self.record.stopped_after is not None else live.finish()

    def _catch_up(self, live: LiveSimulator, t0: float, until: float) -> bool:
        """Let go of the cursor, as the window did at the release, and step the catch-up to ``until``; True: not done."""
        live.release()
        goal = self.record.stopped_after
        if goal is not None:
            # Stop cut the catch-up short at sample ``goal`` (time t0 + (goal - 1) h): half a step of slack.
            until = min(until, t0 + (goal - 0.5) * live.h)
        if math.isinf(until) or not live.catching_up:
            return False
        try:
            live.advance_to(until)
        except SimulationError:
            return False  # the run ended there, as finish() reports
        return live.catching_up and (goal is None or len(live) < goal)


def replay_session(session: Session) -> list[RunResult]:
    """Every run of ``session`` replayed, in order."""
    return [replay_run(record) for record in session.runs]


# --------------------------------------------------------------------------- studies
#: The parameters a study can vary (dx0, dy0: the components of the start offset).
STUDIED = ("gain", "vmax", "h", "l1", "l2", "dx0", "dy0")
#: A study has at most this many runs.
MAX_STUDY_RUNS = 10_000
_STUDY_FLOATS = ("stop_time", "max_error", "rms_error", "settling_time")
_MODE_NAMES = {Mode.GIVEN: "Given signal", Mode.DRAWN: "Draw, then simulate", Mode.LIVE: "Live follow"}


def same_summary(first: StudyLine, second: StudyLine) -> bool:
    """True when two summaries hold the same values, NaN (not settled, no samples) equal to NaN."""
    for entry in fields(StudyLine):
        a, b = getattr(first, entry.name), getattr(second, entry.name)
        if a != b and not (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)):
            return False
    return True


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
            try:
                finite = math.isfinite(value)
            except OverflowError:  # an integer beyond the floats, as a hand-edited file may hold
                raise InvalidField(
                    f"values[{index}]", f"is too large to be a number, found {shown(value)}: give a value below 1e308."
                ) from None
            if not finite:
                raise InvalidField(f"values[{index}]", f"must be finite, found {value!r}.")
        object.__setattr__(self, "values", tuple(float(value) for value in values))
        for index in range(len(values)):
            try:
                self.record(index)
            except SimulationError as error:
                raise InvalidField(
                    f"values[{index}]", f"({self.values[index]!r}) is not a valid {self.parameter}: {error.message}"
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


@dataclass(frozen=True, eq=False)
class StudyRecord:
    """A study as a session keeps it: the :class:`Study` and the summaries of its first runs, in order.

    ``summaries`` may be fewer than the study's values (a cancelled study keeps the runs done).
    """

    study: Study
    summaries: tuple[StudyLine, ...] = ()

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
            if not isinstance(summary, StudyLine):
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


# --------------------------------------------------------------------------- the session
@dataclass(frozen=True, eq=False)
class Session:
    """A saved window: its parameters, the loaded reference, strokes drawn but not yet run, and every run.

    ``parameters`` is checked by :func:`validate_parameters` (keys missing from it take
    their :data:`DEFAULT_PARAMETERS` value) and kept read-only.
    """

    parameters: Mapping[str, Any] = field(default_factory=lambda: dict(DEFAULT_PARAMETERS))
    runs: tuple[RunRecord, ...] = ()
    loaded_reference: SamplesInput | None = None
    pending_strokes: tuple[Stroke, ...] = ()
    version: int = FORMAT_VERSION
    #: The studies of the window (Simulation → Study…), each with the summaries of its runs.
    studies: tuple[StudyRecord, ...] = ()

    def __post_init__(self) -> None:
        if self.version not in READABLE_VERSIONS:
            raise InvalidField(
                "version", f"must be one of {', '.join(map(str, READABLE_VERSIONS))}, found {shown(self.version)}."
            )
        object.__setattr__(self, "studies", tuple(self.studies))
        for index, study in enumerate(self.studies):
            if not isinstance(study, StudyRecord):
                raise InvalidField(f"studies[{index}]", f"must be a StudyRecord, found {shown(study)}.")
        with within("parameters"):
            object.__setattr__(self, "parameters", MappingProxyType(validate_parameters(self.parameters)))
        object.__setattr__(self, "runs", tuple(self.runs))
        object.__setattr__(self, "pending_strokes", tuple(self.pending_strokes))
        numbers: set[int] = set()
        for index, record in enumerate(self.runs):
            if not isinstance(record, RunRecord):
                raise InvalidField(f"runs[{index}]", f"must be a RunRecord, found {shown(record)}.")
            if record.number is not None:
                if record.number in numbers:
                    raise InvalidField(
                        f"runs[{index}].number", f"repeats the number {shown(record.number)} of an earlier run."
                    )
                numbers.add(record.number)
        for index, stroke in enumerate(self.pending_strokes):
            if not isinstance(stroke, Stroke):
                raise InvalidField(f"pending_strokes[{index}]", f"must be a Stroke, found {shown(stroke)}.")
        if self.loaded_reference is not None and not isinstance(self.loaded_reference, SamplesInput):
            raise InvalidField(
                "loaded_reference", f"must be a SamplesInput or None, found {shown(self.loaded_reference)}."
            )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Session):
            return NotImplemented
        return (
            dict(self.parameters) == dict(other.parameters)
            and self.runs == other.runs
            and self.loaded_reference == other.loaded_reference
            and self.pending_strokes == other.pending_strokes
            and self.version == other.version
            and self.studies == other.studies
        )

    __hash__ = None  # type: ignore[assignment]

    def with_run(self, record: RunRecord) -> Session:
        """This session with one more run at the end."""
        return replace(self, runs=self.runs + (record,))


# --------------------------------------------------------------------------- JSON form
def _arrays_document(item: SamplesInput | Stroke | CursorInput) -> dict[str, Any]:
    document: dict[str, Any] = {"kind": item.kind}
    for entry in fields(item):
        value = getattr(item, entry.name)
        # tolist() gives Python floats, which json writes with repr: the shortest exact text.
        document[entry.name] = value.tolist() if isinstance(value, np.ndarray) else value
    return document


def _input_document(run_input: RunInput) -> dict[str, Any]:
    if isinstance(run_input, ExpressionInput):
        return {
            "kind": run_input.kind,
            "x_expr": run_input.x_expr,
            "y_expr": run_input.y_expr,
            "tmin": run_input.tmin,
            "tmax": run_input.tmax,
        }
    return _arrays_document(run_input)


def _parameters_document(parameters: RunParameters) -> dict[str, Any]:
    optional = ("start", "law")
    document = {
        entry.name: getattr(parameters, entry.name) for entry in fields(parameters) if entry.name not in optional
    }
    # Optional, so a run on its path is written as before a start could be chosen (and such files read as before);
    # the law likewise, written only when it is not resolved rate.
    if parameters.start is not None:
        document["start"] = _start_document(parameters.start)
    if not isinstance(parameters.law, ResolvedRate):
        document["law"] = parameters.law.spec
    return document


def _start_document(start: StartPose) -> dict[str, list[float]]:
    """``{"offset": [dx0, dy0]}`` or ``{"q": [q1, q2]}``."""
    if start.offset is not None:
        return {"offset": list(start.offset)}
    assert start.q is not None
    return {"q": list(start.q)}


def _start_from_document(document: object, name: str) -> StartPose | None:
    """``{"offset": [dx0, dy0]}`` or ``{"q": [q1, q2]}``; ``null`` is a start on the path."""
    if document is None:
        return None
    if not isinstance(document, dict) or len(document) != 1 or next(iter(document)) not in ("offset", "q"):
        raise InvalidField(name, f'must be {{"offset": [dx0, dy0]}} or {{"q": [q1, q2]}}, found {shown(document)}.')
    key, value = next(iter(document.items()))
    values = check.samples(value, f"{name}.{key}")
    if values.size != 2:
        raise InvalidField(f"{name}.{key}", f"must hold two numbers, found {values.size}.")
    pair = (float(values[0]), float(values[1]))
    return StartPose(offset=pair) if key == "offset" else StartPose(q=pair)


def _run_document(record: RunRecord) -> dict[str, Any]:
    summary = (
        None
        if record.summary is None
        else {entry.name: getattr(record.summary, entry.name) for entry in fields(record.summary)}
    )
    document = {
        "mode": record.mode,
        "parameters": _parameters_document(record.parameters),
        "input": _input_document(record.input),
        "summary": summary,
        "stopped_after": record.stopped_after,
    }
    # Optional, so files written before runs kept their numbers still read (numbered 1, 2, ...).
    if record.number is not None:
        document["number"] = record.number
    # Optional too: a live run without it (every one saved before the catch-up) ends at its release.
    if record.catch_up:
        document["catch_up"] = True
    return document


def _summary_number(value: float) -> float | str | None:
    """A float of a study's summary for JSON, which has no NaN or infinity: NaN as null, infinities as text."""
    if math.isnan(value):
        return None
    return value if math.isfinite(value) else ("inf" if value > 0 else "-inf")


def _study_document(record: StudyRecord) -> dict[str, Any]:
    study = record.study
    # One list per column (not an object per run): a study of 10,000 runs stays a short, readable file.
    columns: dict[str, list[Any]] = {entry.name: [] for entry in fields(StudyLine)}
    for summary in record.summaries:
        columns["status"].append(str(summary.status))
        columns["samples"].append(summary.samples)
        for name in _STUDY_FLOATS:
            columns[name].append(_summary_number(getattr(summary, name)))
    return {
        "parameter": study.parameter,
        "values": list(study.values),
        "base": _run_document(study.base),
        "summaries": columns,
    }


def session_document(session: Session) -> dict[str, Any]:
    """The session as plain JSON-ready data (dicts, lists, str, float, int, bool, None)."""
    document = {
        "format": FORMAT_NAME,
        # Written in today's format, whatever the version it was read from; studies need version 3.
        "version": STUDIES_VERSION if session.studies else FORMAT_VERSION,
        "generator": f"twolink {__version__}",
        "parameters": {
            key: None if key == "speed" and value == math.inf else _start_document(value) if key == "start" else value
            for key, value in session.parameters.items()
        },
        "loaded_reference": None if session.loaded_reference is None else _arrays_document(session.loaded_reference),
        "pending_strokes": [_arrays_document(stroke) for stroke in session.pending_strokes],
        "runs": [_run_document(record) for record in session.runs],
    }
    if session.studies:
        document["studies"] = [_study_document(record) for record in session.studies]
    return document


def _pretty(value: Any, indent: int = 0) -> str:
    """Indented JSON for objects, but each list of numbers on one line so long runs stay readable."""
    inner = " " * (indent + 2)
    if isinstance(value, dict) and value:
        items = [f"{inner}{json.dumps(key)}: {_pretty(item, indent + 2)}" for key, item in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + " " * indent + "}"
    if isinstance(value, list) and value and any(isinstance(item, dict) for item in value):
        items = [f"{inner}{_pretty(item, indent + 2)}" for item in value]
        return "[\n" + ",\n".join(items) + "\n" + " " * indent + "]"
    return json.dumps(value, ensure_ascii=False, allow_nan=False)


def session_to_json(session: Session) -> str:
    """The session's JSON text (every float written so that it reads back identical)."""
    return _pretty(session_document(session)) + "\n"


def _keys(document: object, name: str, required: Sequence[str], optional: Sequence[str] = ()) -> dict[str, Any]:
    if not isinstance(document, dict):
        if not name:
            raise InvalidField("", f"the file must hold a JSON object at the top level, found {shown(document)}.")
        raise InvalidField(name, f"must be an object, found {shown(document)}.")
    missing = [key for key in required if key not in document]
    if missing:
        raise InvalidField(f"{name}.{missing[0]}" if name else missing[0], "is missing.")
    unknown = [key for key in document if key not in required and key not in optional]
    if unknown:
        raise InvalidField(f"{name}.{unknown[0]}" if name else unknown[0], "is not a known field.")
    return document


ArraysInput = TypeVar("ArraysInput", SamplesInput, Stroke, CursorInput)


def _arrays_from_document(document: object, cls: type[ArraysInput], name: str) -> ArraysInput:
    names: list[str] = [entry.name for entry in fields(cls)]
    data = _keys(
        document,
        name,
        ["kind", *names] if cls is not SamplesInput else ["kind", "t", "x", "y", "h"],
        ["name"] if cls is SamplesInput else (),
    )
    if data["kind"] != cls.kind:
        raise InvalidField(f"{name}.kind", f"must be {cls.kind!r}, found {shown(data['kind'])}.")
    values = {key: data[key] for key in names if key in data}
    with within(name):
        return cls(**values)


def _input_from_document(document: object, name: str) -> RunInput:
    if not isinstance(document, dict):
        raise InvalidField(name, f"must be an object, found {shown(document)}.")
    if "kind" not in document:
        raise InvalidField(f"{name}.kind", "is missing.")
    kind = document["kind"]
    if kind == ExpressionInput.kind:
        data = _keys(document, name, ["kind", "x_expr", "y_expr", "tmin", "tmax"])
        with within(name):
            return ExpressionInput(data["x_expr"], data["y_expr"], data["tmin"], data["tmax"])
    if kind == SamplesInput.kind:
        return _arrays_from_document(document, SamplesInput, name)
    if kind == Stroke.kind:
        return _arrays_from_document(document, Stroke, name)
    if kind == CursorInput.kind:
        return _arrays_from_document(document, CursorInput, name)
    raise InvalidField(f"{name}.kind", f"must be expression, samples, stroke or cursor; found {shown(kind)}.")


def _run_from_document(document: object, name: str) -> RunRecord:
    data = _keys(document, name, ["mode", "parameters", "input", "summary", "stopped_after"], ["number", "catch_up"])
    parameter_names = [entry.name for entry in fields(RunParameters) if entry.name not in ("start", "law")]
    parameters = dict(_keys(data["parameters"], f"{name}.parameters", parameter_names, ["start", "law"]))
    if "start" in parameters:
        parameters["start"] = _start_from_document(parameters["start"], f"{name}.parameters.start")
    with within(f"{name}.parameters"):
        run_parameters = RunParameters(**parameters)
    run_input = _input_from_document(data["input"], f"{name}.input")
    summary = None
    if data["summary"] is not None:
        summary_names = [entry.name for entry in fields(RunSummary)]
        summary_data = _keys(data["summary"], f"{name}.summary", summary_names)
        with within(f"{name}.summary"):
            summary = RunSummary(**summary_data)
    with within(name):
        return RunRecord(
            data["mode"],
            run_parameters,
            run_input,
            summary,
            data["stopped_after"],
            data.get("number"),
            data.get("catch_up", False),
        )


def _list(document: object, name: str) -> list[Any]:
    if not isinstance(document, list):
        raise InvalidField(name, f"must be a list, found {shown(document)}.")
    return document


def _summary_float(value: object, name: str) -> float:
    """A float of a study's summary as :func:`_summary_number` writes it (null: NaN)."""
    if value is None:
        return math.nan
    if value in ("inf", "-inf"):
        return float(value)  # one of the two texts
    return check.number(value, name)


def _study_lines(document: object, name: str) -> tuple[StudyLine, ...]:
    """The summaries of a study from their columns, every column as long as the first."""
    names = [entry.name for entry in fields(StudyLine)]
    columns = {key: _list(value, f"{name}.{key}") for key, value in _keys(document, name, names).items()}
    size = len(columns["status"])
    for key, column in columns.items():
        if len(column) != size:
            raise InvalidField(f"{name}.{key}", f"holds {len(column)} values, but status holds {size}.")
    lines = []
    for index in range(size):
        status = check.choice(columns["status"][index], f"{name}.status[{index}]", RunStatus)
        samples = check.count(columns["samples"][index], f"{name}.samples[{index}]")
        numbers = [_summary_float(columns[key][index], f"{name}.{key}[{index}]") for key in _STUDY_FLOATS]
        lines.append(StudyLine(status, samples, *numbers))
    return tuple(lines)


def _study_from_document(document: object, name: str) -> StudyRecord:
    data = _keys(document, name, ["parameter", "values", "base", "summaries"])
    base = _run_from_document(data["base"], f"{name}.base")
    values = _list(data["values"], f"{name}.values")
    summaries = _study_lines(data["summaries"], f"{name}.summaries")
    with within(name):
        return StudyRecord(Study(base, data["parameter"], tuple(values)), summaries)


def session_from_document(document: object) -> Session:
    """A session from parsed JSON data; raises ARG_ERROR naming the first bad field."""
    data = _keys(
        document,
        "",
        ["format", "version", "parameters", "loaded_reference", "pending_strokes", "runs"],
        ["generator", "studies"],
    )
    if data["format"] != FORMAT_NAME:
        raise InvalidField("format", f"must be {FORMAT_NAME!r}, found {shown(data['format'])}: not a twolink session.")
    version = data["version"]
    if not isinstance(version, int) or isinstance(version, bool):
        raise InvalidField("version", f"must be a whole number, found {shown(version)}.")
    if version > STUDIES_VERSION:
        raise InvalidField(
            "version",
            f"is {shown(version)}: the file was written by a newer twolink; this one reads versions up to "
            f"{STUDIES_VERSION}. Update twolink to open it.",
        )
    if version not in READABLE_VERSIONS:
        raise InvalidField(
            "version",
            f"is {shown(version)}, which no twolink ever wrote (this one reads versions "
            f"{', '.join(map(str, READABLE_VERSIONS))}).",
        )
    if "studies" in data and version < STUDIES_VERSION:
        raise InvalidField(
            "studies",
            f"appear in version {STUDIES_VERSION} files only, but this file says version {version}: "
            "was its version or its studies edited by hand?",
        )
    parameters = _keys(data["parameters"], "parameters", list(DEFAULT_PARAMETERS), ["start"])
    with within("parameters"):
        parameters = validate_parameters(parameters, fill_defaults=False)
    loaded = None
    if data["loaded_reference"] is not None:
        loaded = _arrays_from_document(data["loaded_reference"], SamplesInput, "loaded_reference")
    strokes = tuple(
        _arrays_from_document(stroke, Stroke, f"pending_strokes[{index}]")
        for index, stroke in enumerate(_list(data["pending_strokes"], "pending_strokes"))
    )
    runs = tuple(_run_from_document(run, f"runs[{index}]") for index, run in enumerate(_list(data["runs"], "runs")))
    studies = tuple(
        _study_from_document(study, f"studies[{index}]")
        for index, study in enumerate(_list(data.get("studies", []), "studies"))
    )
    return Session(
        parameters=parameters,
        runs=runs,
        loaded_reference=loaded,
        pending_strokes=strokes,
        version=version,
        studies=studies,
    )


def session_from_json(text: str, source: str = "<session>") -> Session:
    """A session from its JSON text; anything malformed raises FILE_FORMAT_ERROR naming ``source`` and the field."""
    if not isinstance(text, str):
        raise ArgError(f"session_from_json needs the file's text (a str), got {shown(text)}.")
    if not text.strip():
        raise FileFormatError(f"{source!r} is empty: it is not a session file.")
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        truncated = " (the file looks truncated)" if error.pos >= len(text.rstrip()) else ""
        raise FileFormatError(
            f"{source!r} is not valid JSON{truncated}: {error.msg} at line {error.lineno}, column {error.colno}."
        ) from None
    except ValueError:
        # Python refuses integers of more than 4300 digits: a corrupted file, not a number.
        raise FileFormatError(
            f"{source!r} is not a usable session file: it holds a number with thousands of digits (is it corrupted?)."
        ) from None
    except RecursionError:
        raise FileFormatError(f"{source!r} nests lists or objects too deeply to be a session file.") from None
    try:
        return session_from_document(document)
    except InvalidField as error:
        raise FileFormatError(f"{source!r} is not a valid session file: {error.message}") from None
    except RecursionError:  # pragma: no cover - nesting deep enough to parse but not to walk
        raise FileFormatError(f"{source!r} nests lists or objects too deeply to be a session file.") from None


# --------------------------------------------------------------------------- files
def save_session(path: str | Path, session: Session) -> Path:
    """Write ``session`` as JSON atomically: a failure (permission, full disk) leaves any earlier file intact.

    The text goes to a temporary file beside ``path``, is flushed to disk, then renamed
    over ``path``. Raises FILE_ERROR naming the path.
    """
    if not isinstance(session, Session):
        raise ArgError(f"save_session needs a Session, got {shown(session)}.")
    text = session_to_json(session)
    file = AtomicTextFile(path, what="the session", newline="\n")
    file.write(text)
    return file.commit()


def load_session(path: str | Path) -> Session:
    """Read a session file; FILE_ERROR if it cannot be read, FILE_FORMAT_ERROR (with the reason) if it is malformed."""
    path = file_path(path, "session")
    try:
        raw = read_bounded(path, MAX_SESSION_BYTES, "session file", _SESSION_ADVICE)
    except FileNotFoundError:
        raise FileError(f"Session file {str(path)!r} does not exist.") from None
    except IsADirectoryError:
        raise FileError(f"{str(path)!r} is a folder, not a session file.") from None
    except OSError as error:
        raise FileError(f"Cannot read session file {str(path)!r}: {error.strerror or error}.") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        raise FileFormatError(f"{str(path)!r} is not a session file: byte {error.start} is not UTF-8 text.") from None
    return session_from_json(text, str(path))
