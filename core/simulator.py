"""Offline runs (modes 1 and 2): the integration of a control law along a whole reference, its stability and its start.

The laws are specified in :mod:`core.law`; the default, resolved rate, is::

    qdot = J(q)^-1 (xdot*(t) - K (x(q) - x*(t))),   K = gain * I

The error ``δ = x(q) - x*`` obeys ``d/dt δ = -K δ``. With the arm started at the inverse
kinematics of the first reference point (the default) it stays at zero up to the
integration error; started off the path (``start_offset`` or ``start_q``, a
:class:`core.start.StartPose`) it dies out as ``δ0 e^(-K t)``. The loops here and in
:mod:`core.kernels` are optimisations of :mod:`core.law`, tested against it; live runs
(mode 3) are :mod:`core.live`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NoReturn

import numpy as np

from core.arm import Arm
from core.checks import (
    checked_choice,
    positive_number,
    real_number,
    shown,
    whole_number,
)
from core.errors import (
    ArgError,
    FirstPointNotReachableError,
    ModeError,
    PointNotReachableError,
    SimulationError,
    SingularConfigurationError,
    UnstableIntegrationError,
)
from core.kernel_path import CompiledRun, compiled_run
from core.kernels import first_singular_pose, integrate_rate, scalar_rate
from core.law import (
    SINGULAR_TOLERANCE,
    DampedLeastSquares,
    JacobianTranspose,
    Law,
    ResolvedRate,
    follow,
    parse_law,
)
from core.reference import Reference, Violation
from core.results import COLUMNS, RunResult
from core.start import Pair, StartPose
from core.vocabulary import Elbow, FloatArray, Mode, RunStatus, Solver

DEFAULT_GAIN = 10.0
#: The largest K·h for which each solver's error dynamics stay stable. The law makes the error
#: obey δ' = −K δ; forward Euler multiplies δ by 1 − K·h each step (it grows beyond K·h = 2),
#: classical RK4 by 1 − z + z²/2 − z³/6 + z⁴/24 at z = K·h (its magnitude passes 1 at the real
#: root of z³ − 4z² + 12z − 24).
STABILITY_LIMITS: dict[Solver, float] = {Solver.EULER: 2.0, Solver.RK4: 2.785293563405282}
#: With K·h beyond the limit every perturbation, down to a step's rounding (1e-16 m), grows
#: geometrically; the run is called diverged once |δ| passes this share of the reach l1 + l2.
#: A stable run is never judged by it, whatever its error (a live run clipped by vmax, say).
DIVERGED_SHARE = 1e-3
Table = np.ndarray[Any, np.dtype[np.float64]]
"""Samples as rows of the seven :data:`core.results.COLUMNS`, an ``(n, 7)`` array."""


def growth_per_step(solver: Solver | str, gain: float, h: float) -> float:
    """How much the law's tracking error is multiplied by each step of ``solver`` (below 1: it dies out).

    Example:
        >>> growth_per_step("euler", 5000.0, 0.001), growth_per_step("euler", 10.0, 0.001)
        (4.0, 0.99)
    """
    z = gain * h
    if solver == Solver.EULER:
        return abs(1.0 - z)
    try:
        return abs(1.0 - z + z * z / 2.0 - z**3 / 6.0 + z**4 / 24.0)
    except OverflowError:  # an absurd gain: the growth does not fit a float
        return math.inf


def law_stability_problem(law: Law, arm: Arm, solver: Solver | str, gain: float, h: float) -> str | None:
    """:func:`stability_problem` for ``law``: the transpose law's error decays at up to α K |J|², not K.

    Resolved rate makes the error obey δ' = −K δ, and damped least squares does away from the
    singular poses (nearer, it slows the decay): both are judged by K. The transpose law gives
    δ' = −α K J Jᵀ δ, whose fastest rate α K σ_max(J)² is at most α K ((l1 + l2)² + l2²)
    (the trace of J Jᵀ); a run beyond that bound is watched for divergence.
    """
    if not isinstance(law, JacobianTranspose):
        return stability_problem(solver, gain, h)
    fastest = law.alpha * gain * ((arm.l1 + arm.l2) ** 2 + arm.l2**2)
    return stability_problem(solver, fastest, h, "the transpose law's α K |J|²", "α, the gain or h")


def _times(factor: float) -> str:
    return f"{factor:.3g} times" if factor < 1e6 else "more than a million times"


def stability_problem(
    solver: Solver | str, gain: float, h: float, rate: str = "gain K", lower: str = "the gain or h"
) -> str | None:
    """Why ``solver`` cannot integrate the law with this gain and step (K·h beyond its limit), or ``None``.

    ``gain`` is the error's decay rate (K for resolved rate), named ``rate`` in the message,
    which suggests lowering ``lower``.
    """
    chosen = Solver(solver)
    limit = STABILITY_LIMITS[chosen]
    if not gain * h > limit:
        return None
    name = "Euler" if chosen is Solver.EULER else "RK4"
    return (
        f"{rate} × h = {gain * h:g} is beyond {name}'s stability limit {limit:.4g}: the tracking error grows "
        f"{_times(growth_per_step(chosen, gain, h))} each step instead of dying out. Lower {lower}"
        f"{' (or choose RK4)' if chosen is Solver.EULER and gain * h <= STABILITY_LIMITS[Solver.RK4] else ''}."
    )


def _empty_block(shape: tuple[int, ...]) -> Table:
    """``np.empty(shape)`` in ordinary memory pages: a run writes its block once, in order, and keeps it.

    numpy asks the kernel to back arrays of 4 MB or more with huge pages. Where the kernel then
    compacts memory as each page is first touched (transparent huge pages, defrag "madvise"), a
    long run on a busy machine spends more system time faulting its block in than it gains from
    huge pages on a quiet one: ordinary pages bound the worst case (``bench_core.py``'s long runs
    measure the cost per step). The switch is numpy's
    own and global for a moment (an array another thread makes then only goes without the
    advice); where numpy has none, the block is made as usual.
    """
    # numpy 2 keeps it in np._core, numpy 1 in np.core (which numpy 2 warns about: asked only without _core).
    package = np._core if hasattr(np, "_core") else getattr(np, "core", None)
    multiarray = getattr(package, "multiarray", None)
    set_advice = getattr(multiarray, "_set_madvise_hugepage", None)
    if set_advice is None:
        return np.empty(shape)
    previous = set_advice(False)
    try:
        return np.empty(shape)
    finally:
        set_advice(previous)


def _read_only(array: FloatArray) -> FloatArray:
    array.setflags(write=False)
    return array


def integrate(
    solver: str,
    arm: Arm,
    gain: float,
    h: float,
    q1: float,
    q2: float,
    x_ref: list[float],
    y_ref: list[float],
    vx_feed: list[float],
    vy_feed: list[float],
) -> tuple[np.ndarray, np.ndarray, bool]:
    """Take ``len(x_ref) - 1`` steps of the control law from ``(q1, q2)``; the hot loop of every run.

    Step ``j`` goes from reference sample ``j`` to ``j + 1`` with feed-forward speed
    ``vx_feed[j], vy_feed[j]``. Euler is the discrete law
    ``q += h J^-1 (v*[j] - K (x(q) - x*[j]))``; RK4 integrates the continuous law with
    ``x*`` linear from sample ``j`` to ``j + 1``. Returns the new joint angles and whether
    the run stopped early at a singular (or non-finite) configuration.

    Plain floats and the math module: for one arm this is several times faster than
    numpy on 2x2 matrices, and it is the loop the benchmark compares with.
    """
    q1_out: list[float] = []
    q2_out: list[float] = []
    if not abs(math.sin(q2)) > SINGULAR_TOLERANCE:
        return np.empty(0), np.empty(0), True
    try:
        q1_out, q2_out, singular = _integrate_into(
            q1_out, q2_out, solver, arm, gain, h, q1, q2, x_ref, y_ref, vx_feed, vy_feed
        )
    except (ValueError, ZeroDivisionError):
        # math.sin/cos raise on an infinite angle (a step that overflowed, e.g. with an absurd
        # gain), and a Jacobian exactly singular divides by zero: stop as at a singular point.
        singular = True
    # fromiter reads a list of floats faster than any other conversion.
    q1_array = np.fromiter(q1_out, float, len(q1_out))
    q2_array = np.fromiter(q2_out, float, len(q2_out))
    pose = first_singular_pose(q2_array) if solver == Solver.EULER else None
    if pose is not None:
        q1_array, q2_array, singular = q1_array[: pose + 1], q2_array[: pose + 1], True
    return q1_array, q2_array, singular


def _integrate_into(
    q1_out: list[float],
    q2_out: list[float],
    solver: str,
    arm: Arm,
    gain: float,
    h: float,
    q1: float,
    q2: float,
    x_ref: list[float],
    y_ref: list[float],
    vx_feed: list[float],
    vy_feed: list[float],
) -> tuple[list[float], list[float], bool]:
    """The loops of :func:`integrate`, appending to ``q1_out`` and ``q2_out`` as they go."""
    l1, l2 = arm.l1, arm.l2
    minus_l1, minus_l2 = -l1, -l2  # negated once here, not twice per step
    sin, cos = math.sin, math.cos
    add1, add2 = q1_out.append, q2_out.append
    steps = len(x_ref) - 1
    if solver == Solver.EULER:
        # zip stops at the shortest input: the feed-forward lists, one entry per step.
        for x_target, y_target, vx, vy in zip(x_ref, y_ref, vx_feed[:steps], vy_feed[:steps], strict=False):
            q12 = q1 + q2
            s12 = sin(q12)
            c12 = cos(q12)
            # J = [[j00, j01], [j10, j11]]; the tip is (j10, -j00).
            j01 = minus_l2 * s12
            j00 = minus_l1 * sin(q1) + j01
            j11 = l2 * c12
            j10 = l1 * cos(q1) + j11
            det = j00 * j11 - j01 * j10  # = l1 l2 sin q2; singular poses are caught by integrate()
            ux = vx - gain * (j10 - x_target)
            uy = vy + gain * (j00 + y_target)
            step = h / det
            q1 += (j11 * ux - j01 * uy) * step
            q2 += (j00 * uy - j10 * ux) * step
            add1(q1)
            add2(q2)
        return q1_out, q2_out, not (math.isfinite(q1) and math.isfinite(q2))

    # RK4 goes through the loop every law's RK4 goes through, with resolved rate's scalar kernel.
    return integrate_rate(
        scalar_rate(ResolvedRate(), l1, l2, gain), Solver.RK4, h, q1, q2, x_ref, y_ref, vx_feed, vy_feed
    )


def angle_arrays(q1: list[float], q2: list[float], singular: bool) -> tuple[FloatArray, FloatArray, bool]:
    # fromiter reads a list of floats faster than any other conversion.
    return np.fromiter(q1, float, len(q1)), np.fromiter(q2, float, len(q2)), singular


Integrator = Callable[
    [str, Arm, float, float, float, float, list[float], list[float], list[float], list[float]],
    tuple[FloatArray, FloatArray, bool],
]
"""The integration loop of a run: :func:`integrate`'s arguments, the angles reached and whether it stopped early."""


def law_integrator(law: Law) -> Integrator:
    """The loop that integrates ``law``: :func:`integrate` for resolved rate, a built-in law's scalar kernel, or, for
    a law of the caller's own, the specification itself (:func:`core.law.follow`: plain numpy, slower)."""
    if isinstance(law, ResolvedRate):
        return integrate
    built_in = isinstance(law, (DampedLeastSquares, JacobianTranspose))

    def integrate_law(
        solver: str,
        arm: Arm,
        gain: float,
        h: float,
        q1: float,
        q2: float,
        x_ref: list[float],
        y_ref: list[float],
        vx_feed: list[float],
        vy_feed: list[float],
    ) -> tuple[FloatArray, FloatArray, bool]:
        if built_in:
            rate = scalar_rate(law, arm.l1, arm.l2, gain)
            return angle_arrays(*integrate_rate(rate, solver, h, q1, q2, x_ref, y_ref, vx_feed, vy_feed))
        steps = max(len(x_ref) - 1, 0)
        points, velocities = np.column_stack((x_ref, y_ref)), np.column_stack((vx_feed[:steps], vy_feed[:steps]))
        angles = follow(law, arm, np.array([q1, q2]), points, velocities, h, gain, solver)[1:]
        return np.ascontiguousarray(angles[:, 0]), np.ascontiguousarray(angles[:, 1]), len(angles) < steps

    return integrate_law


def start_angles(arm: Arm, x0: float, y0: float, elbow: Elbow, start: StartPose | None) -> tuple[float, float]:
    """The joint angles a run with first reference point ``(x0, y0)`` starts from: its inverse kinematics, or ``start``.

    Without ``start`` this is ``arm.inverse(x0, y0, elbow)``, as it always was. An offset
    start point outside the ring raises FIRST_POINT_NOT_REACHABLE_ERROR, without a partial
    run (the caller adds its own); :func:`singular_start` then judges the pose.
    """
    if start is None:
        return arm.inverse(x0, y0, elbow)
    if start.q is not None:
        return start.q
    assert start.offset is not None
    x, y = x0 + start.offset[0], y0 + start.offset[1]
    if not arm.reachable(x, y):
        raise FirstPointNotReachableError(
            f"The start point ({x:.4g}, {y:.4g}), {start.describe()} ({x0:.4g}, {y0:.4g}), is outside the "
            f"reachable ring {arm.describe_ring()} (r = {math.hypot(x, y):.4g} m): choose a smaller offset."
        )
    return arm.inverse(x, y, elbow)


def singular_start(start: StartPose | None, q2: float) -> SingularConfigurationError | None:
    """SINGULAR_CONFIGURATION_ERROR for a start off the path at ``|sin q2| <=`` :data:`SINGULAR_TOLERANCE`, or ``None``.

    The test every step makes; a run on its path meets it at its first step, as it always did.
    """
    if start is None or abs(math.sin(q2)) > SINGULAR_TOLERANCE:
        return None
    return SingularConfigurationError(
        f"The start pose, {start.describe()}, is singular (|sin q2| = {abs(math.sin(q2)):.3g}): the arm is "
        "stretched or folded flat and the Jacobian cannot be inverted there. Start away from the ring's edges."
    )


def row_range(start: object, stop: object, count: int) -> tuple[int, int]:
    """``start`` and ``stop`` of a slice of the ``count`` rows there are (``stop`` None: to the end), checked."""
    first = whole_number("start", start, at_least=0)
    end = count if stop is None else max(first, min(whole_number("stop", stop, at_least=0), count))
    return min(first, end), end


#: Steps an offline run integrates at a time. The loop reads the reference and writes the joint
#: angles as Python floats; a chunk of them (about 1.5 MB) stays in the CPU's cache and is freed
#: before the next, so the cost per step does not grow with the run, nor memory beyond its arrays.
CHUNK_STEPS = 8192


class Simulator:
    """An offline run (modes 1 and 2) that can be advanced in pieces, for animation, or run to the end.

    Construction checks everything that can be checked before the first step: the
    parameters (ARG_ERROR), the first point (FIRST_POINT_NOT_REACHABLE_ERROR) and a start
    off the path (``start_offset`` or ``start_q``, see :func:`start_angles`). The
    first later violation of the reference (unreachable point, speed over vmax) is found
    up front too, and raised, with the partial run, when the run gets there. The tip
    position and the error of each sample are computed as the sample is, so
    :meth:`rows` hands out finished samples exactly as :meth:`result` holds them.
    """

    def __init__(
        self,
        arm: Arm,
        reference: Reference,
        vmax: float,
        gain: float = DEFAULT_GAIN,
        solver: Solver | str = Solver.RK4,
        elbow: Elbow | str = Elbow.UP,
        mode: Mode | str = Mode.GIVEN,
        *,
        start_offset: Pair | None = None,
        start_q: Pair | None = None,
        law: Law | str | None = None,
    ) -> None:
        if not isinstance(arm, Arm):
            raise ArgError(f"arm must be an Arm, got {shown(arm)}.")
        if not isinstance(reference, Reference):
            raise ArgError(f"reference must be a Reference, got {shown(reference)}.")
        self.arm = arm
        self.reference = reference
        self.vmax = positive_number("vmax", vmax, "m/s")
        self.gain = positive_number("gain", gain, "1/s")
        self.solver = checked_choice("solver", solver, Solver)
        self.elbow = checked_choice("elbow", elbow, Elbow)
        self.mode = checked_choice("mode", mode, Mode, ModeError)
        #: Where the run starts off its path; ``None``: at the inverse kinematics of its first point.
        self.start_pose = StartPose.of(start_offset, start_q)
        #: The control law (:mod:`core.law`); resolved rate, the original's, unless told otherwise.
        self.law = parse_law(law)
        #: The law's compiled loop (:mod:`core.kernel_path`), or None: the Python one, to the same bits.
        self.compiled: CompiledRun | None = compiled_run(self.law, self.solver, arm)
        # Checked as the run goes only when K·h is beyond the solver's limit: a stable run never is.
        self._unstable = law_stability_problem(self.law, arm, self.solver, self.gain, reference.h)
        self._diverged_at = DIVERGED_SHARE * arm.outer_radius
        n = len(reference)
        # q1, q2, x, y, dx, dy of every sample, filled as the run advances.
        self._columns = self.new_columns(n)
        self._count = 0
        # Samples before this one have their tip and error computed too (done in one go per advance).
        self._tips = 0
        self.error: SimulationError | None = None
        self.violation: Violation | None = reference.check(arm, self.vmax)
        if self.violation is not None and self.violation.code == FirstPointNotReachableError.code:
            raise self.violation.to_error(self._result_of(0, self.violation.code, self.violation.message))
        # Samples 0..stop-1 can be computed. An unreachable sample k is not one of them; a
        # speed over vmax at k is the speed *leaving* sample k, so sample k itself is fine.
        if self.violation is None:
            self._stop = n
        elif self.violation.code == PointNotReachableError.code:
            self._stop = self.violation.index
        else:
            self._stop = self.violation.index + 1
        if self._stop > 0:
            self._place()

    def new_columns(self, samples: int) -> Table:
        """Hook: the block the run fills, six rows (q1, q2, x, y, dx, dy) of ``samples``, made as the run is.

        A subclass whose samples are computed elsewhere returns one of a single sample, the start's
        (the constructor writes it), and hands over the full block with :meth:`adopt_samples`.
        """
        return _empty_block((6, samples))

    def _place(self) -> None:
        """The first sample: the arm at its start pose (an unusable start raises its error with the partial run)."""
        x0, y0 = float(self.reference.x[0]), float(self.reference.y[0])
        try:
            self._columns[0, 0], self._columns[1, 0] = start_angles(self.arm, x0, y0, self.elbow, self.start_pose)
        except FirstPointNotReachableError as error:
            error.partial = self._result_of(0, error.code, error.message)
            raise
        self._count = 1
        q_start = self._columns[:2, 0]
        singular = (
            None if self.law.defined_at(self.arm, q_start) else singular_start(self.start_pose, float(q_start[1]))
        )
        if singular is not None:
            # As a singular first point is at its first step: the run keeps its first sample.
            self._fail(singular)

    def __len__(self) -> int:
        return self._count

    @property
    def computable_samples(self) -> int:
        """How many samples the run can compute: all of its reference's, or those before its first violation."""
        return self._stop

    @property
    def first_angles(self) -> tuple[float, float]:
        """The joint angles (q1, q2) of the first sample: the run's start pose."""
        return float(self._columns[0, 0]), float(self._columns[1, 0])

    def adopt_samples(self, columns: Table, count: int, tipped: int | None = None) -> None:
        """Take ``columns`` (six rows, as :meth:`new_columns`) as the run's block, its first ``count`` samples complete
        (the tips and errors of only the first ``tipped`` when given: the others' are computed here).

        For a subclass whose samples, tips and errors included, are computed elsewhere from
        :attr:`first_angles` (:mod:`core.batch` steps many runs at once). Called from
        :meth:`integrate_chunk`, so that :meth:`advance` judges them as its own loop's
        (singular poses, divergence, violations). A ``count`` no larger than the run's changes
        no count: the tips of its samples are then computed from the angles as usual.
        """
        self._columns = columns
        if count > self._count:
            self._count, self._tips = count, count if tipped is None else min(tipped, count)

    @property
    def finished(self) -> bool:
        """True once the run reached its last sample or stopped with an error."""
        return self.error is not None or self._count >= len(self.reference)

    def advance(self, samples: int | None = None) -> int:
        """Compute up to ``samples`` more samples (all remaining when ``None``); returns how many exist.

        Raises the run's error (with ``error.partial``) when it reaches a violation, a
        singular configuration or diverges; after that it raises the same error again.
        """
        if self.error is not None:
            raise self.error
        n = len(self.reference)
        target = n if samples is None else min(n, self._count + max(0, whole_number("samples", samples)))
        end = min(target, self._stop)
        if end > self._count:
            singular = False
            # In chunks: a long run never holds more than a chunk of its samples as Python floats.
            while self._count < end and not singular:
                start = self._count
                singular = self.integrate_chunk(min(end, start + CHUNK_STEPS))
                if self._unstable is not None:
                    self._stop_if_diverged(start, singular)
            if singular:
                t = float(self.reference.t[self._count - 1])
                self._fail(
                    SingularConfigurationError(
                        f"The arm reached a singular configuration at t = {t:.4g} s (sample {self._count}): "
                        "the Jacobian cannot be inverted there. Keep the path away from the ring's edges "
                        "or lower the gain."
                    )
                )
        if self._count >= self._stop and self.violation is not None and target > self._stop:
            self._fail(self.violation.to_error())
        return self._count

    def integrate_chunk(self, end: int) -> bool:
        """Hook of :meth:`advance`: the samples up to ``end`` by the control law (fewer at a singular pose), stored.

        Returns True when the run stopped singular; :meth:`advance` then fails the run. A subclass
        may override it to adopt samples computed elsewhere (:meth:`adopt_samples`).
        """
        start, reference = self._count, self.reference
        if self.compiled is not None:
            references = (reference.x, reference.y, reference.vx, reference.vy)
            kept, singular, tipped = self.compiled.integrate(
                self.arm, self.gain, reference.h, references, self._columns, start - 1, end - 1
            )
            self._count, self._tips = start + kept, max(self._tips, start - 1 + tipped)
            self._compute_tips()
            return singular
        q1, q2 = float(self._columns[0, start - 1]), float(self._columns[1, start - 1])
        # Made for this chunk and dropped after it: lists of floats cost 32 bytes a value.
        x_ref, y_ref = reference.x[start - 1 : end].tolist(), reference.y[start - 1 : end].tolist()
        vx_feed, vy_feed = reference.vx[start - 1 : end - 1].tolist(), reference.vy[start - 1 : end - 1].tolist()
        step = law_integrator(self.law)
        q1_new, q2_new, singular = step(
            self.solver, self.arm, self.gain, reference.h, q1, q2, x_ref, y_ref, vx_feed, vy_feed
        )
        if singular:
            # Keep only finite samples so results never hold NaN or inf.
            finite = np.isfinite(q1_new) & np.isfinite(q2_new)
            kept = len(finite) if finite.all() else int(np.argmin(finite))
            q1_new, q2_new = q1_new[:kept], q2_new[:kept]
        self._store(start, q1_new, q2_new)
        return singular

    def _stop_if_diverged(self, start: int, singular: bool) -> None:
        """With K·h beyond the solver's limit: end the run where |δ| passed :data:`DIVERGED_SHARE` of the reach."""
        errors = np.hypot(self._columns[4, start : self._count], self._columns[5, start : self._count])
        diverged = np.flatnonzero(~(errors <= self._diverged_at))
        if not diverged.size and not singular:
            return
        if diverged.size:
            self._count = self._tips = start + int(diverged[0]) + 1
        k = self._count - 1
        error = math.hypot(float(self._columns[4, k]), float(self._columns[5, k]))
        self._fail(
            UnstableIntegrationError(
                f"The integration diverged at t = {float(self.reference.t[k]):.4g} s (sample {k + 1}, "
                f"|δ| = {error:.3g} m): {self._unstable}"
            )
        )

    def advance_to(self, t: float) -> int:
        """Compute every sample with time ``<= t``; returns how many exist."""
        t = real_number("t", t)
        if math.isnan(t):
            raise ArgError("advance_to needs a time, found nan.")
        reference = self.reference
        steps = (t - reference.tmin) / reference.h + 1e-9
        if not steps < len(reference):  # the end, or beyond (an infinite time included)
            return self.advance()
        wanted = int(math.floor(max(steps, -1.0))) + 1
        return self.advance(max(0, wanted - self._count))

    def run(self) -> RunResult:
        """Run to the end and return the result; errors carry the partial run."""
        self.advance()
        return self.result()

    def rows(self, start: int = 0, stop: int | None = None) -> Table:
        """Computed samples ``start`` to ``stop`` as an ``(n, 7)`` array in :data:`COLUMNS` order (a copy)."""
        start, stop = row_range(start, stop, self._count)
        self._compute_tips()
        table = np.empty((max(0, stop - start), len(COLUMNS)))
        table[:, 0] = self.reference.t[start:stop]
        table[:, 1:] = self._columns[:, start:stop].T
        return table

    def result(self) -> RunResult:
        """The samples computed so far, with the status of the run."""
        if self.error is not None:
            return self._result_of(self._count, self.error.code, self.error.message)
        return self._result_of(self._count, RunStatus.OK, "")

    def _store(self, start: int, q1: FloatArray, q2: FloatArray) -> None:
        """Put new joint angles at ``start``, then the tip and the error of every sample that lacks them."""
        stop = start + len(q1)
        self._columns[0, start:stop] = q1
        self._columns[1, start:stop] = q2
        self._count = stop
        self._compute_tips()

    def _compute_tips(self) -> None:
        start, stop = self._tips, self._count
        if stop <= start:
            return
        columns = self._columns
        x, y = self.arm.forward(columns[0, start:stop], columns[1, start:stop])
        columns[2, start:stop] = x
        columns[3, start:stop] = y
        columns[4, start:stop] = x - self.reference.x[start:stop]
        columns[5, start:stop] = y - self.reference.y[start:stop]
        self._tips = stop

    def _fail(self, error: SimulationError) -> NoReturn:
        error.partial = self._result_of(self._count, error.code, error.message)
        self.error = error
        raise error

    def _result_of(self, count: int, status: RunStatus | str, message: str) -> RunResult:
        self._compute_tips()
        reference = self.reference
        # Read-only views, not copies: samples before ``count`` are never written again.
        block, t = self._columns[:, :count], reference.t[:count]
        if 2 * count < len(reference):
            # Ended well before its end: views would keep the whole run's arrays alive with the result.
            block, t = block.copy(), _read_only(t.copy())
        q1, q2, x, y, dx, dy = _read_only(block)  # its rows are read-only views as it is
        return RunResult(
            t=t,
            q1=q1,
            q2=q2,
            x=x,
            y=y,
            dx=dx,
            dy=dy,
            mode=self.mode,
            l1=self.arm.l1,
            l2=self.arm.l2,
            vmax=self.vmax,
            h=reference.h,
            gain=self.gain,
            solver=self.solver,
            elbow=self.elbow,
            status=RunStatus(status),
            message=message,
            law=self.law,
        )


def simulate(
    arm: Arm,
    reference: Reference,
    vmax: float,
    gain: float = DEFAULT_GAIN,
    solver: Solver | str = Solver.RK4,
    elbow: Elbow | str = Elbow.UP,
    mode: Mode | str = Mode.GIVEN,
    *,
    start_offset: Pair | None = None,
    start_q: Pair | None = None,
    law: Law | str | None = None,
) -> RunResult:
    """Simulate ``reference`` from start to end; errors after the first step carry ``error.partial``.

    The arm starts at the inverse kinematics of the first point (δ0 = 0), or off the path:
    ``start_offset=(dx0, dy0)`` at that of the first point moved by the offset (δ0 = the
    offset), ``start_q=(q1, q2)`` at those joint angles (δ0 = x(q) - x*(t0)); at most one.
    ``law`` is the control law (:mod:`core.law`: ``"resolved-rate"``, the default, ``"dls:0.05"``,
    ``"transpose:20"`` or a law object).

    Example:
        >>> ref = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1, 0.001)
        >>> run = simulate(Arm(1.0, 0.8), ref, vmax=1.0)
        >>> len(run), str(run.status), run.max_error < 1e-9
        (1101, 'ok', True)
    """
    return Simulator(
        arm, reference, vmax, gain, solver, elbow, mode, start_offset=start_offset, start_q=start_q, law=law
    ).run()
