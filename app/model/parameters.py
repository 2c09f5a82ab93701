"""What the user set in the side panel, the presets, and which fields are invalid and why (no Qt)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from app.model.given_cache import LastResult, exact_key
from app.model.law_choice import LawChoice
from app.model.start_choice import StartChoice, StartKind, start_problems
from app.model.stroke_check import StrokeCheck, check_given
from core import Arm, EdgePolicy, Elbow, Mode, PlotMode, Reference, SimulationError, Solver, Violation
from core.checks import number_problem, run_size_problem
from core.expression import evaluate_expression
from core.law import JacobianTranspose
from core.reference import colon
from core.simulator import law_stability_problem

# What each choice is called in the panel.
MODE_LABELS: dict[Mode, str] = {
    Mode.GIVEN: "Given signal",
    Mode.DRAWN: "Draw, then simulate",
    Mode.LIVE: "Live follow",
}
PLOT_MODE_LABELS: dict[PlotMode, str] = {
    PlotMode.NONE: "No plot",
    PlotMode.TRACE: "Trace only",
    PlotMode.TRACE_AND_LINKS: "Trace and links",
}
SOLVER_LABELS: dict[Solver, str] = {Solver.RK4: "RK4", Solver.EULER: "Euler"}
ELBOW_LABELS: dict[Elbow, str] = {Elbow.UP: "Elbow up (q2 ≤ 0)", Elbow.DOWN: "Elbow down (q2 ≥ 0)"}
# What a live run does when the cursor leaves the ring (core.LiveSimulator's edge=...).
EDGE_LABELS: dict[EdgePolicy, str] = {
    EdgePolicy.STOP: "Stop with an error",
    EdgePolicy.FOLLOW: "Follow the edge",
}
SPEEDS: tuple[tuple[float, str], ...] = (
    (0.25, "0.25×"),
    (1.0, "1×"),
    (2.0, "2×"),
    (5.0, "5×"),
    (math.inf, "As fast as possible"),
)


@dataclass(frozen=True)
class Preset:
    """A ready-made given signal; the report's examples also set the arm and vmax they used."""

    key: str
    label: str
    x_expr: str
    y_expr: str
    tmin: float
    tmax: float
    h: float
    vmax: float | None = None
    l1: float | None = None
    l2: float | None = None
    gain: float | None = None
    solver: Solver | None = None
    start: StartChoice | None = None
    """Where the run starts (``None``: the panel's choice stays)."""
    law: LawChoice | None = None
    """The control law and the λ and α of the others (``None``: the panel's choice stays)."""


# The lesson after resolved rate (see the guide): in along the x axis to a hair (1e-12 m) from the base of an equal-link
# arm, where it folds flat, then up the y axis. Resolved rate stops there (SINGULAR_CONFIGURATION_ERROR), damped least
# squares turns the corner with an error bump and bounded joint rates, the transpose law lags.
FOLDED_POSE = Preset(
    "folded", "Through the folded pose: compare the laws", "0.6*maximum(1 - t, 0) + 1e-12", "0.6*maximum(t - 1, 0)",
    0.0, 2.0, 0.001, vmax=1.0, l1=1.0, l2=1.0, gain=10.0, solver=Solver.RK4, start=StartChoice(), law=LawChoice(),
)  # fmt: skip

PRESETS: tuple[Preset, ...] = (
    Preset(
        "example1",
        "Example 1 (report): circle r = 0.6",
        "0.6*cos(t)",
        "0.6*sin(t)",
        -0.1,
        1.0,
        0.001,
        vmax=1.0,
        l1=1.0,
        l2=0.8,
    ),
    Preset(
        "benchmark",
        "Benchmark (report): r = 0.7 at 10 rad/s",
        "0.7*cos(10*t)",
        "0.7*sin(10*t) + 0.01",
        0.0,
        6.0,
        0.001,
        vmax=100.0,
        l1=1.0,
        l2=0.8,
    ),
    # The feedback term at work: the circle of Example 1 from 5.8 cm off, |δ| dying as e^(-5t) (RK4 follows it).
    Preset(
        "converge",
        "Converge from an offset",
        "0.6*cos(t)",
        "0.6*sin(t)",
        0.0,
        1.0,
        0.001,
        vmax=1.0,
        l1=1.0,
        l2=0.8,
        gain=5.0,
        solver=Solver.RK4,
        start=StartChoice(StartKind.OFFSET, offset=("0.05", "-0.03")),
    ),
    FOLDED_POSE,
    Preset("figure8", "Figure eight", "1.1 + 0.4*sin(t)", "0.3*sin(2*t)", 0.0, 6.2832, 0.001),
    Preset("line", "Straight line", "0.5 + 0.25*t", "0.8 - 0.4*t", 0.0, 4.0, 0.001),
)
PRESETS_BY_KEY = {preset.key: preset for preset in PRESETS}
CUSTOM_PRESET = "custom"
FILE_PRESET = "file"


@dataclass(frozen=True)
class Parameters:
    """Every value of the side panel, as plain Python values."""

    mode: Mode = Mode.GIVEN
    plot_mode: PlotMode = PlotMode.TRACE_AND_LINKS
    l1: float = 1.0
    l2: float = 0.8
    vmax: float = 1.0
    h: float = 0.001
    gain: float = 10.0
    tmin: float = -0.1
    tmax: float = 1.0
    x_expr: str = "0.6*cos(t)"
    y_expr: str = "0.6*sin(t)"
    solver: Solver = Solver.RK4
    elbow: Elbow = Elbow.UP
    speed: float = 1.0
    edge: EdgePolicy = EdgePolicy.STOP
    """Live follow at the ring's edge: stop (the original) or follow (damped least squares)."""
    retime: bool = False
    """Drawn strokes faster than vmax are replayed slower instead of failing."""
    start: StartChoice = StartChoice()
    """Where each run starts: on its path (the original), off it by an offset, or at given joint angles."""
    law: LawChoice = LawChoice()
    """The control law of every run: resolved rate (the original), damped least squares or the transpose law."""

    def __post_init__(self) -> None:
        # Plain strings (settings, sessions, scripts) become the vocabulary's enums.
        for name, kind in (
            ("mode", Mode),
            ("plot_mode", PlotMode),
            ("solver", Solver),
            ("elbow", Elbow),
            ("edge", EdgePolicy),
        ):
            object.__setattr__(self, name, kind(getattr(self, name)))
        object.__setattr__(self, "retime", bool(self.retime))


def with_preset(parameters: Parameters, preset: Preset) -> Parameters:
    """``parameters`` with the given signal of ``preset`` (and the arm, vmax, gain, solver, start and law it sets)."""
    return replace(
        parameters,
        l1=preset.l1 if preset.l1 is not None else parameters.l1,
        l2=preset.l2 if preset.l2 is not None else parameters.l2,
        vmax=preset.vmax if preset.vmax is not None else parameters.vmax,
        h=preset.h,
        tmin=preset.tmin,
        tmax=preset.tmax,
        x_expr=preset.x_expr,
        y_expr=preset.y_expr,
        gain=preset.gain if preset.gain is not None else parameters.gain,
        solver=preset.solver if preset.solver is not None else parameters.solver,
        start=preset.start if preset.start is not None else parameters.start,
        law=preset.law if preset.law is not None else parameters.law,
    )


@dataclass
class Validation:
    """The outcome of checking the panel: problems and warnings by field objectName, and what could be built.

    A problem stops Run; a warning (gain × h beyond the solver's stability limit) lets it
    run, and the run says what happened.
    """

    problems: dict[str, str] = field(default_factory=dict)
    warnings: dict[str, str] = field(default_factory=dict)
    arm: Arm | None = None
    reference: Reference | None = None
    violation: Violation | None = None
    given_check: StrokeCheck | None = None
    """Check before run of the given signal: its too-fast and out-of-ring parts, and the note."""

    @property
    def ok(self) -> bool:
        """True when no field is invalid (a run may still fail on its reference)."""
        return not self.problems


def validate(parameters: Parameters, loaded_reference: Reference | None = None) -> Validation:
    """Check each field and, for a given signal, build its reference and find its first violation.

    Problems are keyed by the objectName of the field to mark, with the reason as a
    sentence. A reference that leaves the ring or is too fast is not a field problem:
    the run is allowed and stops with the error, as the original did.
    """
    validation = Validation()
    problems = validation.problems
    try:
        validation.arm = Arm(parameters.l1, parameters.l2)
    except SimulationError as error:
        field_name = "l1Spin" if "l1" in error.message else "l2Spin"
        problems[field_name] = error.message
    for name, label, value, unit in (
        ("vmaxSpin", "vmax", parameters.vmax, "m/s"),
        ("hStepSpin", "h", parameters.h, "s"),
        ("gainSpin", "gain K", parameters.gain, "1/s"),
    ):
        problem = number_problem(value, positive=True, unit=unit)
        if problem is not None:
            problems[name] = f"{label} {problem}"
    problems.update(parameters.law.problems())
    _warn_if_unstable(validation, parameters, loaded_reference)
    if parameters.mode is not Mode.GIVEN:
        problems.update(start_problems(parameters.start, validation.arm, parameters.elbow))
        return validation
    given = loaded_reference if loaded_reference is not None else _cached_given_reference(parameters, problems)
    validation.reference = given
    if given is not None and validation.arm is not None and "vmaxSpin" not in problems:
        try:
            check = _checked_given(given, validation.arm, parameters.vmax, parameters.retime)
        except SimulationError as error:  # retimed to a tiny vmax: more samples than a run may hold
            problems["vmaxSpin"] = error.message
            validation.reference = None
            return validation
        # With Retime to vmax, Run simulates the retimed signal.
        validation.given_check, validation.reference, validation.violation = check, check.reference, check.violation
    problems.update(start_problems(parameters.start, validation.arm, parameters.elbow, validation.reference))
    return validation


def _warn_if_unstable(validation: Validation, parameters: Parameters, loaded_reference: Reference | None) -> None:
    """The chosen law's stability judgement before Run: K·h (resolved rate, damped least squares) or α K |J|²·h (the
    transpose law, marked at α) beyond the solver's limit. Not while a field it needs is red: Run waits for that."""
    law = parameters.law.law()
    if law is None or validation.arm is None or {"gainSpin", "hStepSpin"} & validation.problems.keys():
        return
    step = loaded_reference.h if loaded_reference is not None and parameters.mode is Mode.GIVEN else parameters.h
    unstable = law_stability_problem(law, validation.arm, parameters.solver, parameters.gain, step)
    if unstable is not None:
        field_name = "alphaEdit" if isinstance(law, JacobianTranspose) else "gainSpin"
        validation.warnings[field_name] = (
            f"{unstable[0].upper()}{unstable[1:]} The run would stop with UNSTABLE_INTEGRATION_ERROR once the error grows."
        )


# The given signal and its check as last made, by their inputs (panel edits that change neither reuse them).
GIVEN_SIGNALS: LastResult[tuple[Reference | None, dict[str, str]]] = LastResult()
GIVEN_CHECKS: LastResult[StrokeCheck] = LastResult()


def _cached_given_reference(parameters: Parameters, problems: dict[str, str]) -> Reference | None:
    """:func:`_given_reference`, built again only when the formulas, tmin, tmax or h changed."""
    if "hStepSpin" in problems:
        return None
    key = exact_key(parameters.x_expr, parameters.y_expr, parameters.tmin, parameters.tmax, parameters.h)

    def build() -> tuple[Reference | None, dict[str, str]]:
        found: dict[str, str] = {}
        return _given_reference(parameters, found), found

    reference, found = GIVEN_SIGNALS.get(key, build)
    problems.update(found)
    return reference


def _checked_given(given: Reference, arm: Arm, vmax: float, retime: bool) -> StrokeCheck:
    """:func:`check_given`, done again only for another signal (by identity), arm, vmax or retime choice."""
    key = exact_key(id(given), arm.l1, arm.l2, vmax, retime)
    return GIVEN_CHECKS.get(key, lambda: check_given(given, arm, vmax, retime), held=(given,))


def _given_reference(parameters: Parameters, problems: dict[str, str]) -> Reference | None:
    if "hStepSpin" in problems:
        return None
    too_long = run_size_problem((parameters.tmax - parameters.tmin) / parameters.h + 1.0)
    if too_long is not None and parameters.tmax > parameters.tmin:
        problems["hStepSpin"] = f"tmin:h:tmax describes {too_long}."
        return None
    try:
        # MATLAB's colon, as core.Reference.from_expression samples it: a record's formulas rebuild this exactly.
        t = colon(parameters.tmin, parameters.h, parameters.tmax)
    except SimulationError as error:
        problems["tmaxSpin"] = error.message
        return None
    signals = {}
    for name, text, label in (("xExprEdit", parameters.x_expr, "x(t)"), ("yExprEdit", parameters.y_expr, "y(t)")):
        try:
            values = evaluate_expression(text, t, label)
        except SimulationError as error:
            problems[name] = error.message
            continue
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            k = int(bad[0])
            problems[name] = (
                f"{label} = {text!r} is not finite ({values[k]}) at t = {t[k]:.6g} s: "
                "every sample must be a finite number."
            )
            continue
        signals[name] = values
    if len(signals) < 2:
        return None
    try:
        return Reference.from_samples(
            signals["xExprEdit"],
            signals["yExprEdit"],
            parameters.h,
            tmin=parameters.tmin,
            tmax=parameters.tmax,
            source="expression",
        )
    except SimulationError as error:
        problems["xExprEdit"] = error.message
        return None
