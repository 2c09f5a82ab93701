"""The original package's scripting API, ``prepare_simulation`` and ``start_simulation``, on top of core.

``OFFLINE_GIVEN`` with ``NO_PLOT`` runs headless and never imports Qt. Every other
combination opens the twolink window (imported lazily from :mod:`app.window.gui`) and returns
when the user is done with it, as the original returned when the user answered "No".

Example (the report's Example 1, headless)::

    import numpy as np
    from app.headless.api import prepare_simulation, start_simulation
    from core import colon

    tmin, tmax, h_step = -0.1, 1.0, 0.001
    t = colon(tmin, h_step, tmax)                # MATLAB's tmin:h_step:tmax, 1101 samples
    sim = prepare_simulation("OFFLINE_GIVEN", "NO_PLOT", 1, 1, 0.8, h_step,
                             tmin, tmax, 0.6 * np.cos(t), 0.6 * np.sin(t))
    sim_time, q1, q2, x, y, deltax, deltay = start_simulation(sim)
    x[0].shape                                   # (1101,): one array per run
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from app.headless.description import (
    SWITCH_BY_MODE,
    SimulationDescription,
    check_mode_pair,
    checked_mode,
    plot_mode_num_of,
    read_only,
    row_vector,
    start_fields,
)
from core import (
    DEFAULT_GAIN,
    ArgError,
    Arm,
    EdgePolicy,
    Elbow,
    FirstPointNotReachableError,
    InfiniteSignalError,
    InvalidInputSizeError,
    InvalidStructError,
    Mode,
    Reference,
    RunResult,
    SimulationError,
    Solver,
    StartPose,
    simulate,
)
from core.checks import checked_choice, finite_number, link_length, number_array, positive_number
from core.law import DampedLeastSquares, JacobianTranspose, Law, ResolvedRate, parse_law
from core.simulator import singular_start, start_angles
from core.start import Pair, StartKeywords
from core.vocabulary import FloatArray

#: The original clamps a larger step to this, with a warning.
MAX_H_STEP = 0.01

__all__ = [
    "GuiUnavailableError",
    "SimulationDescription",
    "prepare_simulation",
    "run_simulation",
    "start_simulation",
]

Outputs = tuple[
    list[np.ndarray],
    list[np.ndarray],
    list[np.ndarray],
    list[np.ndarray],
    list[np.ndarray],
    list[np.ndarray],
    list[np.ndarray],
]


class GuiUnavailableError(SimulationError):
    """The window a scripted run needs could not be opened (Qt missing, or no GUI entry point)."""

    code = "GUI_UNAVAILABLE_ERROR"


def prepare_simulation(
    mode: str,
    plot_mode: str,
    vmax: float,
    l1: float,
    l2: float,
    h_step: float,
    tmin: float | None = None,
    tmax: float | None = None,
    xs: Sequence[float] | FloatArray | None = None,
    ys: Sequence[float] | FloatArray | None = None,
    *,
    gain: float = DEFAULT_GAIN,
    solver: Solver | str = Solver.EULER,
    elbow: Elbow | str = Elbow.UP,
    edge: EdgePolicy | str = EdgePolicy.STOP,
    start_offset: Pair | None = None,
    start_q: Pair | None = None,
    law: Law | str | None = None,
) -> SimulationDescription:
    """Check the parameters and, for OFFLINE_GIVEN, the signal; return the description ``start_simulation`` runs.

    As the original: the numbers are checked first (vmax, h_step, l1, l2), then the plot mode,
    then the mode; ``tmin``, ``tmax``, ``xs``, ``ys`` are for OFFLINE_GIVEN only (ignored
    otherwise), and ``xs``, ``ys`` must be rows of the length of MATLAB's ``tmin:h_step:tmax``
    (``tmin == tmax`` is one sample; ``tmax`` is kept as given); an ``h_step`` over 0.01 s is
    set to 0.01 s with a warning, the signal keeping its own samples, read at 0.01 s as the
    original's model reads them (:meth:`core.Reference.from_workspace`); the start angle q1 is
    the original's, in [−π, π]; the runs integrate with forward Euler (the original's ``ode1``;
    ``solver="rk4"`` for the continuous law). ``start_offset=(dx0, dy0)`` or ``start_q=(q1, q2)``
    (at most one; every mode, the window shows it as its start pose) start the runs off their path,
    as in :func:`core.simulate`; ``q1_initial``, ``q2_initial`` then hold that pose. ``law`` is the
    control law of the runs (:mod:`core.law`: a law or its text form, ``"dls:0.05"``; None:
    resolved rate, the original's), in every mode: the window shows it in its panel and runs it
    (a law of your own runs headless only). Raises ARG_ERROR,
    PLOT_MODE_ERROR, MODE_ERROR, INVALID_INPUT_SIZE_ERROR, INFINITE_SIGNAL_ERROR or
    FIRST_POINT_NOT_REACHABLE_ERROR, as the original did, and SINGULAR_CONFIGURATION_ERROR for a
    singular start pose.
    """
    vmax = positive_number("vmax", vmax, "m/s")
    h_step = positive_number("h_step", h_step, "s")
    l1 = link_length("l1", l1)
    l2 = link_length("l2", l2)
    number_of_plot_mode = plot_mode_num_of(plot_mode)
    chosen_mode = checked_mode(mode)
    check_mode_pair(chosen_mode, number_of_plot_mode)
    settings = _controller_settings(gain, solver, elbow, edge, law)
    start = StartPose.of(start_offset, start_q)
    settings.update(start_fields(start))
    given_step, h_step = h_step, _clamped_step(h_step)
    description: dict[str, Any] = dict(
        h_step=h_step, l1=l1, l2=l2, vmax=vmax, sw=SWITCH_BY_MODE[chosen_mode], plot_mode_num=number_of_plot_mode
    )
    if chosen_mode is not Mode.GIVEN:
        return SimulationDescription(**description, **settings)
    # The signal at its own step, as the original's xstar and xstardot: the runs read it at h_step.
    reference, given_tmax = _given_signal(given_step, tmin, tmax, xs, ys)
    return _given_description(description, settings, reference, given_tmax, start)


def _given_description(
    description: dict[str, Any],
    settings: dict[str, Any],
    reference: Reference,
    tmax: float,
    start: StartPose | None,
) -> SimulationDescription:
    """The OFFLINE_GIVEN description of one run of ``reference`` (``tmax`` as given), with the pose it starts from."""
    arm = Arm(description["l1"], description["l2"])
    q1_initial, q2_initial = _first_pose(arm, reference, settings["elbow"], start)
    return SimulationDescription(
        **description,
        n=1,
        tmin=(float(reference.t[0]),),
        tmax=(tmax,),
        q1_initial=(q1_initial,),
        q2_initial=(q2_initial,),
        xstar=(read_only(np.column_stack((reference.t, reference.x, reference.y))),),
        xstardot=(read_only(np.column_stack((reference.t, reference.vx, reference.vy))),),
        **settings,
    )


def _controller_settings(gain: object, solver: object, elbow: object, edge: object, law: object) -> dict[str, Any]:
    """twolink's keyword-only extras, checked."""
    return dict(
        gain=positive_number("gain", gain, "1/s"),
        solver=checked_choice("solver", solver, Solver),
        elbow=checked_choice("elbow", elbow, Elbow),
        edge=checked_choice("edge", edge, EdgePolicy),
        law=parse_law(law),  # type: ignore[arg-type]  # anything else is its ARG_ERROR
    )


def _clamped_step(h_step: float) -> float:
    """The original's rule: a step over :data:`MAX_H_STEP` is set to it, with a warning."""
    if h_step <= MAX_H_STEP:
        return h_step
    warnings.warn(
        f"h_step = {h_step:g} s is more than {MAX_H_STEP:g} s: it is set to {MAX_H_STEP:g} s; the signal keeps "
        "its own samples and the runs read it between them, linearly (as the original did).",
        stacklevel=3,  # at the caller of prepare_simulation
    )
    return MAX_H_STEP


def _given_signal(h_step: float, tmin: object, tmax: object, xs: object, ys: object) -> tuple[Reference, float]:
    """The OFFLINE_GIVEN signal and ``tmax`` as given, with the original's checks and messages."""
    missing = [name for name, value in (("tmin", tmin), ("tmax", tmax), ("xs", xs), ("ys", ys)) if value is None]
    if missing:
        raise ArgError(f"OFFLINE_GIVEN needs tmin, tmax, xs and ys; missing {', '.join(missing)}.")
    start = finite_number("tmin", tmin)
    end = finite_number("tmax", tmax)
    if start > end:
        raise ArgError(f"tmin cannot be greater than tmax (tmin = {start!r} s, tmax = {end!r} s).")
    try:
        # Through core's number gate first: text, None, booleans and integers beyond the floats are ARG_ERROR.
        x_values, y_values = row_vector("xs", number_array("xs", xs)), row_vector("ys", number_array("ys", ys))
        if start == end:
            return _one_sample(x_values, y_values, h_step, start), end
        return Reference.from_samples(x_values, y_values, h_step, tmin=start, tmax=end), end
    except InvalidInputSizeError as error:
        raise InvalidInputSizeError(
            f"At least one component of the given reference signal has invalid dimension: {error.message}"
        ) from None
    except InfiniteSignalError as error:
        raise InfiniteSignalError(f"Reference signal 1 is not finite: {error.message}") from None


def _one_sample(xs: FloatArray, ys: FloatArray, h_step: float, tmin: float) -> Reference:
    """``tmin:h_step:tmin``, the original's one-sample signal (core's colon asks for ``tmax > tmin``)."""
    if xs.size != 1 or ys.size != 1:
        raise InvalidInputSizeError(
            f"tmin:h:tmax = {tmin:g}:{h_step:g}:{tmin:g} has 1 sample, but xs has {xs.size} and ys {ys.size}."
        )
    return Reference.from_samples(xs, ys, h_step, tmin=tmin)


def _first_pose(arm: Arm, reference: Reference, elbow: Elbow, start: StartPose | None) -> tuple[float, float]:
    """The joint angles the run starts from; the original's FIRST_POINT_NOT_REACHABLE_ERROR when there are none.

    A start off the path (``start``) is checked as :class:`core.Simulator` checks it.
    """
    x0, y0 = float(reference.x[0]), float(reference.y[0])
    if not arm.reachable(x0, y0):
        raise FirstPointNotReachableError(
            f"First point of reference signal 1 is not reachable: ({x0:.3g}, {y0:.3g}) is outside the ring "
            f"{arm.describe_ring()} (r = {math.hypot(x0, y0):.3g} m). Move the signal inside the ring or change l1, l2."
        )
    q1, q2 = start_angles(arm, x0, y0, elbow, start)
    singular = singular_start(start, q2)
    if singular is not None:
        raise singular
    if start is None and elbow is Elbow.UP:
        q1 = original_side_of_pi(arm, x0, y0, q1)
    return q1, q2


def original_side_of_pi(arm: Arm, x: float, y: float, q1: float) -> float:
    """``q1`` of core's inverse kinematics (``atan2``, in (−π, π]) on the side of ±π the original puts it.

    The original's ``pos2angle`` computes ``q1 = 2*atan(num/den)``, in [−π, π]. The two agree
    except where the elbow lies on the negative x-axis (``(x + l1)^2 + y^2 = l2^2``, q1 = ±π):
    there the sign is that of ``den`` as it rounds (−1.1e-16 at (−0.36, 0.48) for l1 = 1,
    l2 = 0.8: −π; exactly 0 at (−1, 0.8): +π), and a run's whole q1 column follows it. There the
    original's value is returned, elsewhere ``q1``.

    Example:
        >>> arm = Arm(1.0, 0.8)
        >>> arm.inverse(-0.36, 0.48)[0], original_side_of_pi(arm, -0.36, 0.48, arm.inverse(-0.36, 0.48)[0])
        (3.141592653589793, -3.141592653589793)
    """
    l1, l2 = arm.l1, arm.l2
    # den in the original's order, term by term: its sign, as it rounds, is the point.
    den = l1**2 + 2 * l1 * x - l2**2 + x**2 + y**2
    r2 = x * x + y * y
    square = ((l1 + l2) ** 2 - r2) * (r2 - (l1 - l2) ** 2)  # the original's sqrt argument, factored
    if square < 0.0:  # outside the ring, where the original's q1 is complex (refused before it gets here)
        return q1
    num = 2 * l1 * y + math.sqrt(square)
    if den == 0.0:
        if num == 0.0:
            return q1  # 0/0: no angle at all in the original
        ratio = math.copysign(math.inf, num) * math.copysign(1.0, den)  # MATLAB's x/0 = ±Inf
    else:
        ratio = num / den
    original = 2.0 * math.atan(ratio)
    # Only a choice of side: the original's value where the two are 2π apart (both at ±π).
    return original if abs(abs(q1 - original) - 2.0 * math.pi) < 1e-6 else q1


def run_simulation(sim: SimulationDescription | Mapping[str, Any]) -> list[RunResult]:
    """Like :func:`start_simulation`, but returns the runs as :class:`core.RunResult` (with status and metadata)."""
    description = _description(sim)
    if description.headless:
        return _run_headless(description)
    _check_window_law(description)
    return _run_in_window(description)


BUILT_IN_LAWS = (ResolvedRate, DampedLeastSquares, JacobianTranspose)


def _check_window_law(description: SimulationDescription) -> None:
    """ARG_ERROR for a law the window cannot show: its panel offers the built-in laws, and a law dropped silently
    would give runs of another law than the script asked for."""
    if not isinstance(description.law, BUILT_IN_LAWS):
        raise ArgError(
            f"law {description.law.spec!r} is a law of your own, which the twolink window cannot run "
            f"({description.mode} with {description.plot_mode} opens it): its panel offers resolved rate, "
            "damped least squares and the transpose law. Run it headless (OFFLINE_GIVEN with NO_PLOT)."
        )


def _description(sim: object) -> SimulationDescription:
    """``sim`` read by :meth:`SimulationDescription.from_struct`; a field it cannot even read (an array where a
    number belongs, an integer beyond the floats, complex numbers) is INVALID_STRUCT_ERROR too."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", np.exceptions.ComplexWarning)
            return SimulationDescription.from_struct(sim)  # type: ignore[arg-type]  # checked there
    except (TypeError, ValueError, OverflowError, np.exceptions.ComplexWarning) as error:
        raise InvalidStructError(
            f"The argument sim_struct has a field of the wrong type or value: {str(error)[:200]}."
        ) from None


def start_simulation(sim: SimulationDescription | Mapping[str, Any]) -> Outputs:
    """Run the description; return ``(sim_time, q1out, q2out, xout, yout, deltax, deltay)``, each one array per run.

    OFFLINE_GIVEN with NO_PLOT runs headless; an error stops it and is raised with the
    run so far in ``error.partial``, as the original stopped with an error. Every other
    combination opens the window; it returns when the user closes the window or presses
    Stop, with every run made there (a run that failed keeps its data up to the failure;
    :func:`run_simulation` also gives each run's status). A ``sim`` dict that lacks fields
    or has wrong types raises INVALID_STRUCT_ERROR.
    """
    runs = run_simulation(sim)
    columns = ("t", "q1", "q2", "x", "y", "dx", "dy")
    # Copies: the caller owns (and may modify) what it gets, as with MATLAB outputs.
    return tuple([np.array(getattr(run, name)) for run in runs] for name in columns)  # type: ignore[return-value]


def _run_headless(description: SimulationDescription) -> list[RunResult]:
    arm = description.arm()
    return [
        simulate(
            arm,
            reference,
            description.vmax,
            description.gain,
            description.solver,
            description.elbow,
            description.mode,
            **_start_keywords(description, arm, reference),
            law=description.law,
        )
        for reference in description.references()
    ]


def _start_keywords(description: SimulationDescription, arm: Arm, reference: Reference) -> StartKeywords:
    """Where a headless run starts: the description's start off the path, else on it, with q1 on the original's
    side of ±π (given to core as ``start_q`` only where that is not core's own inverse kinematics)."""
    start = description.start
    if start is not None:
        return start.keywords()
    x0, y0 = float(reference.x[0]), float(reference.y[0])
    if description.elbow is not Elbow.UP or not arm.reachable(x0, y0):
        return {}
    q1, q2 = arm.inverse(x0, y0, Elbow.UP)
    original = original_side_of_pi(arm, x0, y0, q1)
    return {} if original == q1 else {"start_q": (original, q2)}


def _run_in_window(description: SimulationDescription) -> list[RunResult]:
    """Open the twolink window for ``description`` and return its runs; the only place this module reaches Qt.

    The contract of ``app.window.gui.run_scripted(description: SimulationDescription) -> list[RunResult]``:

    * It runs on the calling (main) thread, creates the ``QApplication`` if none exists
      (reusing one that does), and opens the main window preset to ``description.mode``,
      ``description.plot_mode``, ``l1``, ``l2``, ``vmax``, ``h_step`` (as the step), ``gain``,
      ``solver``, ``elbow``, ``edge``, the start pose and ``law``; every run it makes runs that law.
    * OFFLINE_GIVEN: the references of ``description.references()`` are loaded as the
      given signal and run, one run each, animated as ``plot_mode`` says.
      OFFLINE_MANUAL: the user draws strokes and presses Run. ONLINE: the user drags to
      make live runs.
    * It returns when the user closes the window or presses Stop while no run is going
      (Stop during a run ends that run first, keeping its data), with every run made in
      that window, in order, as ``core.RunResult`` (failed runs with their partial data and
      status). It never calls ``sys.exit``, leaves no timer running, and returns normally
      when the window is closed mid-run.
    * User errors are shown in the window as usual, not raised; it raises only a
      ``SimulationError`` if the window cannot work at all.
    """
    try:
        from app.window.gui import run_scripted  # Qt is imported only here
    except ImportError as error:
        raise GuiUnavailableError(
            f"{description.mode} with {description.plot_mode} needs the twolink window, which cannot be opened "
            f"here ({error}). Use OFFLINE_GIVEN with NO_PLOT to simulate without a window."
        ) from None
    runs = list(run_scripted(description))
    if not all(isinstance(run, RunResult) for run in runs):
        raise GuiUnavailableError("The twolink window returned something other than runs; no results are available.")
    return runs
