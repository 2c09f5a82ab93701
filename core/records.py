"""Runs as records: the parameters and inputs of each run, what it produced, and its replay bit for bit.

A :class:`RunRecord` is what a session file keeps of a run (:mod:`core.session` writes and
reads it); :func:`replay_run` computes it again, and :class:`RunReplay` does so in pieces.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Any

import numpy as np

from core import fields as check
from core.arm import Arm
from core.checks import shown
from core.errors import ArgError, FirstPointNotReachableError, SimulationError
from core.fields import InvalidField, within
from core.inputs import INPUT_KINDS_BY_MODE, CursorInput, ExpressionInput, RunInput, SamplesInput, Stroke, input_kinds
from core.law import Law, ResolvedRate
from core.live import LiveSimulator
from core.reference import Reference
from core.results import RunResult
from core.simulator import DEFAULT_GAIN, Simulator
from core.start import StartKeywords, StartPose
from core.vocabulary import EdgePolicy, Elbow, FloatArray, Mode, PlotMode, RunStatus, Solver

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
#: The window parameters a session holds only when set: a start off the path and a law other than resolved rate.
OPTIONAL_PARAMETERS = ("start", "law")
_CHOICES: Mapping[str, type[Mode] | type[PlotMode] | type[Solver] | type[Elbow] | type[EdgePolicy]] = {
    "mode": Mode,
    "plot_mode": PlotMode,
    "solver": Solver,
    "elbow": Elbow,
    "edge": EdgePolicy,
}


# --------------------------------------------------------------------------- parameters
def start_from_document(document: object, name: str) -> StartPose | None:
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


def validate_parameters(parameters: Mapping[str, Any], *, fill_defaults: bool = True) -> dict[str, Any]:
    """The window parameters checked against :data:`DEFAULT_PARAMETERS` (known keys, right types).

    Missing keys take their default when ``fill_defaults``; an unknown key or a wrong
    value raises ARG_ERROR naming it. The relation between fields (tmin < tmax, a valid
    expression) is not checked: a window may be saved while a field is being edited.
    """
    if not isinstance(parameters, Mapping):
        raise InvalidField("", f"must be a mapping of parameter names to values, found {shown(parameters)}.")
    unknown = sorted(str(key) for key in parameters if key not in DEFAULT_PARAMETERS and key not in OPTIONAL_PARAMETERS)
    if unknown:
        known = ", ".join((*DEFAULT_PARAMETERS, *OPTIONAL_PARAMETERS))
        raise InvalidField(unknown[0], f"is not a known parameter (known: {known}).")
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
        checked["start"] = start if isinstance(start, StartPose) else start_from_document(start, "start")
    # Optional too: the panel's control law, absent (or null) for resolved rate, so older files read as before.
    law = parameters.get("law")
    if law is not None and not isinstance(chosen := check.law(law, "law"), ResolvedRate):
        checked["law"] = chosen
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
class RecordedOutcome:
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
    def of(cls, run_result: RunResult) -> RecordedOutcome:
        """The summary of a finished run."""
        return cls(len(run_result), run_result.duration, run_result.max_error, run_result.status, run_result.message)

    def matches(self, run_result: RunResult) -> bool:
        """True when ``run_result`` has exactly this summary (same samples, duration, error, status)."""
        return self == RecordedOutcome.of(run_result)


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
    summary: RecordedOutcome | None = None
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
        if self.summary is not None and not isinstance(self.summary, RecordedOutcome):
            raise InvalidField("summary", f"must be a RecordedOutcome or null, found {shown(self.summary)}.")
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
        return replace(self, summary=RecordedOutcome.of(run_result), stopped_after=stopped_after)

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
