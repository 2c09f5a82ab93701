"""The resolved-rate controller and its integration: batch runs (modes 1 and 2) and push-driven live runs (mode 3).

The control law, in one place::

    qdot = J(q)^-1 (xdot*(t) - K (x(q) - x*(t))),   K = gain * I

The error ``δ = x(q) - x*`` obeys ``d/dt δ = -K δ``. With the arm started at the inverse
kinematics of the first reference point (the default) it stays at zero up to the
integration error; started off the path (``start_offset`` or ``start_q``, a
:class:`core.start.StartPose`) it dies out as ``δ0 e^(-K t)``.
"""

from __future__ import annotations

import contextlib
import math
from typing import Any, NoReturn

import numpy as np

from core.arm import Arm
from core.checks import (
    MAX_RUN_SAMPLES,
    checked_choice,
    positive_number,
    real_number,
    run_size_problem,
    shown,
    whole_number,
)
from core.errors import (
    ArgError,
    FirstPointNotReachableError,
    InfiniteSignalError,
    ModeError,
    PointNotReachableError,
    SimulationError,
    SingularConfigurationError,
    UnstableIntegrationError,
)
from core.kernels import integrate_rate, scalar_rate
from core.law import SINGULAR_TOLERANCE, JacobianTranspose, Law, ResolvedRate, parse_law
from core.reference import Reference, Violation
from core.results import COLUMNS, RunResult
from core.start import Pair, StartPose
from core.vocabulary import EdgePolicy, Elbow, FloatArray, Mode, RunStatus, Solver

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
    1e7-sample run on this project's machine, busy with other work, spent 83 ns a step of system
    time faulting in its 480 MB, against 33 ns with ordinary pages; on the quiet machine 26
    against 33 (user time the same): ordinary pages bound the worst case. The switch is numpy's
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
    if solver == Solver.EULER and q2_array.size:
        # The Euler loop leaves out a per-step singularity test (it would cost a tenth of
        # its time); check every reached pose here instead and cut the run after the first
        # singular one, exactly where the test in the loop would have stopped it.
        with np.errstate(invalid="ignore"):  # sin(inf) is NaN, which the test below flags
            conditioning = np.abs(np.sin(q2_array))
        singular_poses = np.flatnonzero(~(conditioning > SINGULAR_TOLERANCE))
        if singular_poses.size:
            keep = int(singular_poses[0]) + 1
            q1_array, q2_array = q1_array[:keep], q2_array[:keep]
            singular = True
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


# In edge="follow", targets are pulled this fraction of l1+l2 inside the ring's edges.
EDGE_MARGIN = 1e-3
# Damping switches on when |sin q2| falls below this, growing to DAMPING_MAX * (l1 + l2).
DAMPING_THRESHOLD = 0.1
DAMPING_MAX = 0.05


def _as_arrays(q1: list[float], q2: list[float], singular: bool) -> tuple[FloatArray, FloatArray, bool]:
    # fromiter reads a list of floats faster than any other conversion.
    return np.fromiter(q1, float, len(q1)), np.fromiter(q2, float, len(q2)), singular


def nearest_reachable(arm: Arm, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The points of the ring (shrunk by a small margin) nearest to ``(x, y)``; inside points are unchanged."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    margin = EDGE_MARGIN * arm.outer_radius
    r = np.hypot(x, y)
    r_clipped = np.clip(r, arm.inner_radius + margin, arm.outer_radius - margin)
    inside = (r > arm.inner_radius + margin) & (r < arm.outer_radius - margin)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(r > 0.0, r_clipped / np.where(r > 0.0, r, 1.0), 0.0)
    # The origin has no direction: any point of the inner circle is nearest; take +x.
    x_near: FloatArray = np.where(inside, x, np.where(r > 0.0, x * scale, r_clipped))
    y_near: FloatArray = np.where(inside, y, y * scale)
    return x_near, y_near


def integrate_damped(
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
    """Like :func:`integrate`, with a damped least-squares inverse that stays finite at singularities.

    ``qdot = (J^T J + lambda^2 I)^-1 J^T u`` with ``lambda`` zero away from the ring's edges
    and growing as ``|sin q2|`` falls below :data:`DAMPING_THRESHOLD` (Nakamura's rule),
    so the arm stretches along the edge instead of blowing up.
    """
    l1, l2 = arm.l1, arm.l2
    sin, cos = math.sin, math.cos
    damping_max_sq = (DAMPING_MAX * (l1 + l2)) ** 2

    def rate(a1: float, a2: float, xr: float, yr: float, vx: float, vy: float) -> tuple[float, float]:
        s1, c1 = sin(a1), cos(a1)
        s12, c12 = sin(a1 + a2), cos(a1 + a2)
        j01 = -l2 * s12
        j00 = -l1 * s1 + j01
        j11 = l2 * c12
        j10 = l1 * c1 + j11
        ux = vx - gain * (j10 - xr)
        uy = vy + gain * (j00 + yr)
        closeness = abs(sin(a2)) / DAMPING_THRESHOLD
        damping_sq = 0.0 if closeness >= 1.0 else damping_max_sq * (1.0 - closeness) ** 2
        # (J^T J + l^2 I) q = J^T u, solved in closed form for 2x2.
        a = j00 * j00 + j10 * j10 + damping_sq
        b = j00 * j01 + j10 * j11
        d = j01 * j01 + j11 * j11 + damping_sq
        r1 = j00 * ux + j10 * uy
        r2 = j01 * ux + j11 * uy
        det = a * d - b * b
        if not det > 0.0:
            return 0.0, 0.0
        return (d * r1 - b * r2) / det, (a * r2 - b * r1) / det

    q1_out: list[float] = []
    q2_out: list[float] = []
    for j in range(len(x_ref) - 1):
        x0, y0, vx, vy = x_ref[j], y_ref[j], vx_feed[j], vy_feed[j]
        if solver == Solver.EULER:
            k1 = rate(q1, q2, x0, y0, vx, vy)
            q1 += h * k1[0]
            q2 += h * k1[1]
        else:
            half = 0.5 * h
            x1, y1 = x_ref[j + 1], y_ref[j + 1]
            xm, ym = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
            try:
                k1 = rate(q1, q2, x0, y0, vx, vy)
                k2 = rate(q1 + half * k1[0], q2 + half * k1[1], xm, ym, vx, vy)
                k3 = rate(q1 + half * k2[0], q2 + half * k2[1], xm, ym, vx, vy)
                k4 = rate(q1 + h * k3[0], q2 + h * k3[1], x1, y1, vx, vy)
            except ValueError:  # math.sin of an infinite stage angle (an overflowing step)
                return _as_arrays(q1_out, q2_out, True)
            q1 += h / 6.0 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0])
            q2 += h / 6.0 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1])
        if not (math.isfinite(q1) and math.isfinite(q2)):
            return _as_arrays(q1_out, q2_out, True)
        q1_out.append(q1)
        q2_out.append(q2)
    return _as_arrays(q1_out, q2_out, False)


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


def _row_range(start: object, stop: object, count: int) -> tuple[int, int]:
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
        # Checked as the run goes only when K·h is beyond the solver's limit: a stable run never is.
        self._unstable = law_stability_problem(self.law, arm, self.solver, self.gain, reference.h)
        self._diverged_at = DIVERGED_SHARE * arm.outer_radius
        n = len(reference)
        # q1, q2, x, y, dx, dy of every sample, filled as the run advances.
        self._columns = self._new_columns(n)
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

    def _new_columns(self, samples: int) -> Table:
        """The block the run fills: six rows of ``samples``."""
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
                singular = self._integrate_to(min(end, start + CHUNK_STEPS))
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

    def _integrate_to(self, end: int) -> bool:
        """Samples up to ``end`` by the control law (fewer at a singular pose); True when it stopped singular."""
        start, reference = self._count, self.reference
        q1, q2 = float(self._columns[0, start - 1]), float(self._columns[1, start - 1])
        # Made for this chunk and dropped after it: lists of floats cost 32 bytes a value.
        x_ref, y_ref = reference.x[start - 1 : end].tolist(), reference.y[start - 1 : end].tolist()
        vx_feed, vy_feed = reference.vx[start - 1 : end - 1].tolist(), reference.vy[start - 1 : end - 1].tolist()
        if isinstance(self.law, ResolvedRate):
            q1_new, q2_new, singular = integrate(
                self.solver, self.arm, self.gain, reference.h, q1, q2, x_ref, y_ref, vx_feed, vy_feed
            )
        else:  # the law's scalar kernel (core.kernels): no singular pose stops it unless its rate is undefined there
            rate = scalar_rate(self.law, self.arm.l1, self.arm.l2, self.gain)
            q1_new, q2_new, singular = _as_arrays(
                *integrate_rate(rate, self.solver, reference.h, q1, q2, x_ref, y_ref, vx_feed, vy_feed)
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
        start, stop = _row_range(start, stop, self._count)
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


class _ChunkedTable:
    """Rows of seven float64 columns stored in fixed-size numpy chunks: ~56 bytes a row, no Python floats."""

    CHUNK_ROWS = 16384

    def __init__(self, width: int) -> None:
        self._width = width
        self._chunks: list[Table] = []
        self._count = 0

    def __len__(self) -> int:
        return self._count

    def append_block(self, block: Table) -> None:
        offset = 0
        while offset < len(block):
            used = self._count % self.CHUNK_ROWS
            if used == 0 and self._count // self.CHUNK_ROWS == len(self._chunks):
                self._chunks.append(np.empty((self.CHUNK_ROWS, self._width)))
            chunk = self._chunks[self._count // self.CHUNK_ROWS]
            take = min(self.CHUNK_ROWS - used, len(block) - offset)
            chunk[used : used + take] = block[offset : offset + take]
            offset += take
            self._count += take

    def rows(self, start: int = 0, stop: int | None = None) -> Table:
        stop = self._count if stop is None else max(start, min(stop, self._count))
        if start >= stop:
            return np.empty((0, self._width))
        first, last = start // self.CHUNK_ROWS, (stop - 1) // self.CHUNK_ROWS
        pieces = [self._chunks[i] for i in range(first, last + 1)]
        table = pieces[0] if len(pieces) == 1 else np.concatenate(pieces)
        base = first * self.CHUNK_ROWS
        rows: Table = table[start - base : stop - base]
        return rows

    def last(self) -> FloatArray:
        row: FloatArray = self.rows(self._count - 1, self._count)[0]
        return row

    @property
    def nbytes(self) -> int:
        return sum(chunk.nbytes for chunk in self._chunks)


class _GrowingSamples:
    """(t, x, y) cursor samples in an array that doubles when full."""

    def __init__(self) -> None:
        self._data = np.empty((64, 3))
        self._count = 0

    def __len__(self) -> int:
        return self._count

    def append(self, t: float, x: float, y: float) -> None:
        if self._count == len(self._data):
            self._data = np.concatenate((self._data, np.empty_like(self._data)))
        self._data[self._count] = (t, x, y)
        self._count += 1

    @property
    def view(self) -> Table:
        return self._data[: self._count]

    @property
    def nbytes(self) -> int:
        return int(self._data.nbytes)


#: After :meth:`LiveSimulator.release` a live run goes on, x* held at the release point, until the
#: arm has caught up, |δ| below this (m), or for :data:`CATCH_UP_TIME_CONSTANTS` time constants
#: 1/K after the release, whichever comes first (a release outside the ring with edge "follow"
#: never gets that close: the time bound ends it).
CATCH_UP_TOLERANCE = 1e-6
CATCH_UP_TIME_CONSTANTS = 5.0


def _finite_cursor_sample(t: float, x: float, y: float) -> tuple[float, float, float]:
    """A live run's cursor sample as floats; INFINITE_SIGNAL_ERROR when one is not finite."""
    t, x, y = real_number("t", t), real_number("x", x), real_number("y", y)
    if not (math.isfinite(t) and math.isfinite(x) and math.isfinite(y)):
        raise InfiniteSignalError(f"Cursor sample (t={t:g}, x={x:g}, y={y:g}) is not finite.")
    return t, x, y


def _cursor_path_at(cursor: Table, times: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``x*, y*`` of a live run at ``times``: its cursor samples ``(t, x, y)``, linear between them.

    Interpolated in the few cursor samples around these times only: the whole history grows
    with the run, and interp over all of it would make long runs ever slower. The samples
    bracketing each time are the same, so the values are identical. Cursor samples near the
    ends of the float range overflow the interpolation (to inf or NaN): such targets are
    outside the ring, where edge "stop" ends the run and the rest is not used.
    """
    first, last = np.searchsorted(cursor[:, 0], (times[0], times[-1]))
    window = cursor[max(0, int(first) - 1) : int(last) + 1]
    with np.errstate(over="ignore", invalid="ignore"):
        return np.interp(times, window[:, 0], window[:, 1]), np.interp(times, window[:, 0], window[:, 2])


class LiveSimulator:
    """A live run (mode 3), driven by the caller: ``start``, then ``push`` cursor samples and ``advance_to`` a time.

    The reference is the pushed cursor path, linear between samples. The simulation
    only steps up to the last pushed time, so a run depends on the pushed samples alone,
    never on when ``advance_to`` was called: replaying the same pushes gives the same
    run bit for bit. Each speed component of the feed-forward is clipped to ``±vmax``
    (the original's saturation): a cursor faster than the arm leaves it behind, and the
    gain pulls it back. Time always comes from the caller.

    :meth:`release` lets go of the cursor at its last sample: the run then goes on past it,
    x* held there, until the arm has caught up (:data:`CATCH_UP_TOLERANCE`) or for
    :data:`CATCH_UP_TIME_CONSTANTS` / K seconds; :meth:`finish` without a release ends the
    run at the last pushed sample instead (as live runs did before the catch-up).
    """

    def __init__(
        self,
        arm: Arm,
        vmax: float,
        h: float,
        gain: float = DEFAULT_GAIN,
        solver: Solver | str = Solver.RK4,
        elbow: Elbow | str = Elbow.UP,
        edge: EdgePolicy | str = EdgePolicy.STOP,
        *,
        start_offset: Pair | None = None,
        start_q: Pair | None = None,
    ) -> None:
        if not isinstance(arm, Arm):
            raise ArgError(f"arm must be an Arm, got {shown(arm)}.")
        self.arm = arm
        self.vmax = positive_number("vmax", vmax, "m/s")
        self.h = positive_number("h", h, "s")
        # "stop": leaving the ring ends the run (the original); "follow": the arm tracks the
        # nearest reachable point with damped least squares and the error is recorded honestly.
        self.edge = checked_choice("edge", edge, EdgePolicy)
        self.gain = positive_number("gain", gain, "1/s")
        self.solver = checked_choice("solver", solver, Solver)
        self.elbow = checked_choice("elbow", elbow, Elbow)
        #: Where :meth:`start` places the arm off the path; ``None``: at the inverse kinematics of the first point.
        self.start_pose = StartPose.of(start_offset, start_q)
        self._table = _ChunkedTable(len(COLUMNS))
        self._cursor = _GrowingSamples()
        self._t0 = math.nan
        self._q = (math.nan, math.nan)
        self._unstable = stability_problem(self.solver, self.gain, self.h)
        self._diverged_at = DIVERGED_SHARE * arm.outer_radius
        self._finished: RunResult | None = None
        self.error: SimulationError | None = None
        # Once released: the index of the last step at or before the release (where the catch-up
        # starts), the last index it may reach, and whether it has ended.
        self._catch_from: int | None = None
        self._catch_end = 0
        self._settled = False

    # ----------------------------------------------------------------- state
    @property
    def started(self) -> bool:
        """True once :meth:`start` placed the arm."""
        return len(self._table) > 0

    @property
    def time(self) -> float:
        """Simulated time of the latest sample (s)."""
        return self._t0 + (len(self._table) - 1) * self.h if self.started else math.nan

    def __len__(self) -> int:
        return len(self._table)

    @property
    def released(self) -> bool:
        """True once :meth:`release` let go of the cursor (the run catches up after it)."""
        return self._catch_from is not None

    @property
    def catching_up(self) -> bool:
        """True from :meth:`release` until the catch-up ends (caught up, its time bound, an error, or a stop)."""
        return self._catch_from is not None and not self._settled and self.error is None and self._finished is None

    @property
    def nbytes(self) -> int:
        """Memory held by the recorded samples and cursor samples, in bytes."""
        return self._table.nbytes + self._cursor.nbytes

    @property
    def cursor_samples(self) -> np.ndarray:
        """Every pushed ``(t, x, y)`` sample so far (a read-only view): the first the start, the last one the cap refused if any."""
        view = self._cursor.view
        view = view.view()
        view.setflags(write=False)
        return view

    def rows(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """Recorded samples ``start`` to ``stop`` as an ``(n, 7)`` array in :data:`COLUMNS` order."""
        return self._table.rows(*_row_range(start, stop, len(self._table)))

    def latest(self) -> np.ndarray:
        """The latest recorded sample ``(t, q1, q2, x, y, dx, dy)``."""
        if not self.started:
            raise ArgError("Call start() with the first point before asking for the latest sample.")
        return self._table.last()

    # ------------------------------------------------------------- driving
    def start(self, t: float, x: float, y: float) -> None:
        """Place the arm at its start pose for the first point ``(x, y)`` at time ``t``: the first sample.

        The start pose is the inverse kinematics of ``(x, y)`` (zero error) unless the run was
        made with ``start_offset`` or ``start_q`` (see :func:`start_angles`).
        """
        if self.started:
            raise ArgError("This live run has already started: make a new LiveSimulator for the next run.")
        t, x, y = _finite_cursor_sample(t, x, y)
        if t + self.h == t:  # the samples t + k h would all have the same time
            raise ArgError(
                f"A live run cannot start at t = {t:g} s: at times this large a step of h = {self.h:g} s is "
                "lost to rounding. Start nearer t = 0."
            )
        try:
            if not self.arm.reachable(x, y):
                r = math.hypot(x, y)
                raise FirstPointNotReachableError(
                    f"First point ({shown(x, 2)}, {shown(y, 2)}) is outside the reachable ring {self.arm.describe_ring()} "
                    f"(r = {shown(r, 3)} m): start inside the ring."
                )
            q1, q2 = start_angles(self.arm, x, y, self.elbow, self.start_pose)
        except FirstPointNotReachableError as error:
            # The run never began: its (empty) partial says why.
            error.partial = self.result().with_status(error.code, error.message)
            raise
        self._q = (q1, q2)
        self._t0 = t
        self._cursor.append(t, x, y)
        tip_x, tip_y = self.arm.forward(q1, q2)
        self._table.append_block(np.array([[t, q1, q2, tip_x, tip_y, tip_x - x, tip_y - y]]))
        singular = singular_start(self.start_pose, q2)
        if singular is not None:
            # As a singular first point is at its first step: the run keeps its first sample.
            self._fail(singular)

    def push(self, t: float, x: float, y: float) -> None:
        """Add a cursor sample; times must not decrease, and a sample at the previous sample's time is ignored.

        Ignoring (rather than replacing) keeps every pushed sample that the run may already
        have used unchanged, so :attr:`cursor_samples` replays the run exactly. A sample beyond
        :data:`core.checks.MAX_RUN_SAMPLES` ends the run with ARG_ERROR (:meth:`_end_at_cap`).
        """
        if not self.started:
            raise ArgError("Call start() with the first point before pushing cursor samples.")
        if self._finished is not None or self.released:
            raise ArgError("This live run has finished: make a new LiveSimulator for the next run.")
        t, x, y = _finite_cursor_sample(t, x, y)
        last_t = float(self._cursor.view[-1, 0])
        if t < last_t:
            raise ArgError(f"Cursor sample at t = {t:g} s is earlier than the previous one ({last_t:g} s).")
        if t == last_t:
            return
        too_long = run_size_problem((t - self._t0) / self.h + 1.0)
        if too_long is not None:
            self._end_at_cap(t, x, y, too_long)
        self._cursor.append(t, x, y)

    def _end_at_cap(self, t: float, x: float, y: float, too_long: str) -> NoReturn:
        """End the run at a sample the cap refuses: stepped to the sample before as :meth:`finish` would (not to
        wherever ``advance_to`` got), then ARG_ERROR; the refused sample is recorded, so a replay pushes it and ends
        the same. An error on the way there ends the run first, as at the next ``advance_to``."""
        with contextlib.suppress(SimulationError):
            self._advance(float(self._cursor.view[-1, 0]), final=True)
        if self.error is None:
            self._cursor.append(t, x, y)
            self._fail(ArgError(f"A cursor sample at t = {t - self._t0:g} s into the run would make {too_long}."))
        raise self.error

    def advance_to(self, t: float) -> int:
        """Step at ``h`` up to time ``t`` (never past the last pushed sample); returns the sample count.

        Raises POINT_NOT_REACHABLE_ERROR (with the partial run) on reaching a reference
        point outside the ring, SINGULAR_CONFIGURATION_ERROR at a singular Jacobian.
        """
        return self._advance(t, final=False)

    def release(self) -> None:
        """Let go of the cursor at its last pushed sample: no more pushes, and the run goes on with x* held there.

        Later steps (:meth:`advance_to`, with the caller's clock, or :meth:`finish` at once)
        go on past that sample until the arm has caught up, |δ| below
        :data:`CATCH_UP_TOLERANCE`, or for :data:`CATCH_UP_TIME_CONSTANTS` / K seconds after
        it, whichever comes first (never past :data:`core.checks.MAX_RUN_SAMPLES`). The
        catch-up starts at the last step at or before the release, where a run that is not
        released ends: a run caught up there ends there. Does nothing after an error.
        """
        if not self.started:
            raise ArgError("Call start() with the first point before releasing a live run.")
        if self.released or self.error is not None or self._finished is not None:
            return
        t_release = float(self._cursor.view[-1, 0])
        self._catch_from = int(math.floor((t_release - self._t0) / self.h + 1e-9))
        bound = (t_release + CATCH_UP_TIME_CONSTANTS / self.gain - self._t0) / self.h + 1e-9
        self._catch_end = max(self._catch_from, int(math.floor(min(bound, MAX_RUN_SAMPLES - 1.0))))
        count = len(self._table)
        if count - 1 >= self._catch_end or (
            count - 1 == self._catch_from and self._caught_up_row(self.rows(count - 1), count - 1) is not None
        ):
            self._settled = True

    def _caught_up_row(self, block: Table, first_index: int) -> int | None:
        """The first row of ``block`` (samples ``first_index`` on) that ends the catch-up, |δ| below the tolerance."""
        assert self._catch_from is not None
        skip = max(0, self._catch_from - first_index)
        close = np.flatnonzero(np.hypot(block[skip:, 5], block[skip:, 6]) < CATCH_UP_TOLERANCE)
        return skip + int(close[0]) if close.size else None

    def _advance(self, t: float, final: bool) -> int:
        if self.error is not None:
            raise self.error
        if not self.started:
            raise ArgError("Call start() with the first point before advancing a live run.")
        t = real_number("t", t)
        if math.isnan(t):
            raise ArgError("advance_to needs a time, found nan.")
        cursor = self._cursor.view
        count = len(self._table)
        if self._settled:
            return count
        if self._catch_from is None:
            limit = min(t, float(cursor[-1, 0]))
            # Index of the last step whose time fits, with slack for rounding in t0 + k*h (-1: none, t = -inf too).
            last_index = int(math.floor(max((limit - self._t0) / self.h + 1e-9, -1.0)))
            if not final and self._t0 + last_index * self.h > limit:
                # That step's time rounds past the last pushed sample, where the cursor is held
                # still; the next push would give it another value. Wait for it, so the run never
                # depends on when advance_to was called.
                last_index -= 1
        else:
            # Released: the path is complete, and the steps go on past its end (np.interp holds
            # x* at the release point there), up to the catch-up's bound.
            steps = (t - self._t0) / self.h + 1e-9
            last_index = self._catch_end if steps >= self._catch_end else int(math.floor(max(steps, -1.0)))
        if last_index < count:
            return count
        times = self._t0 + np.arange(count - 1, last_index + 1) * self.h
        x_ref, y_ref = _cursor_path_at(cursor, times)
        with np.errstate(over="ignore", invalid="ignore"):  # targets beyond the float range: outside the ring
            if self.edge is EdgePolicy.FOLLOW:
                x_goal, y_goal = nearest_reachable(self.arm, x_ref, y_ref)
                unreachable = np.empty(0, dtype=int)
                step = integrate_damped
            else:
                x_goal, y_goal = x_ref, y_ref
                unreachable = np.flatnonzero(~self.arm.reachable_mask(x_ref, y_ref))
                step = integrate
            vx = np.clip(np.diff(x_goal) / self.h, -self.vmax, self.vmax)
            vy = np.clip(np.diff(y_goal) / self.h, -self.vmax, self.vmax)
        stop = len(times) if unreachable.size == 0 else int(unreachable[0])
        if stop > 1:
            q1_new, q2_new, singular = step(
                self.solver,
                self.arm,
                self.gain,
                self.h,
                self._q[0],
                self._q[1],
                x_goal[:stop].tolist(),
                y_goal[:stop].tolist(),
                vx[: stop - 1].tolist(),
                vy[: stop - 1].tolist(),
            )
            got = len(q1_new)
            if got:
                q1_array = np.asarray(q1_new, dtype=float)
                q2_array = np.asarray(q2_new, dtype=float)
                finite = np.isfinite(q1_array) & np.isfinite(q2_array)
                if not finite.all():
                    got = int(np.argmin(finite))
                    q1_array, q2_array = q1_array[:got], q2_array[:got]
                    singular = True
                if got:
                    tip_x, tip_y = self.arm.forward(q1_array, q2_array)
                    block = np.column_stack(
                        (
                            times[1 : got + 1],
                            q1_array,
                            q2_array,
                            tip_x,
                            tip_y,
                            tip_x - x_ref[1 : got + 1],
                            tip_y - y_ref[1 : got + 1],
                        )
                    )
                    caught = None if self._catch_from is None else self._caught_up_row(block, count)
                    if caught is not None:
                        # Caught up: the run ends at this sample, whatever the later steps met.
                        block, singular, unreachable = block[: caught + 1], False, unreachable[:0]
                    self._append(block, singular)
                    if caught is not None or (self._catch_from is not None and len(self._table) > self._catch_end):
                        self._settled = True
            if singular and self._unstable is not None:
                # An absurd gain overflows at the first step, before any sample can show the growth.
                self._fail(UnstableIntegrationError(f"The integration diverged at once: {self._unstable}"))
            if singular:
                self._fail(
                    SingularConfigurationError(
                        f"The arm reached a singular configuration at t = {self.time - self._t0:.4g} s into the "
                        "run: the Jacobian cannot be inverted there. Keep the cursor away from the ring's edges."
                    )
                )
        if unreachable.size:
            k = stop
            r = math.hypot(x_ref[k], y_ref[k])
            self._fail(
                PointNotReachableError(
                    f"The cursor left the reachable ring {self.arm.describe_ring()} at ({shown(x_ref[k], 3)}, "
                    f"{shown(y_ref[k], 3)}), r = {shown(r, 3)} m, {times[k] - self._t0:.3g} s into the run. "
                    "The run up to there is kept."
                )
            )
        return len(self._table)

    def _append(self, block: Table, singular: bool) -> None:
        """Record new samples; with K·h beyond the solver's limit, end the run where it diverged."""
        if self._unstable is not None:
            errors = np.hypot(block[:, 5], block[:, 6])
            diverged = np.flatnonzero(~(errors <= self._diverged_at))
            if diverged.size or singular:
                if diverged.size:
                    block = block[: int(diverged[0]) + 1]
                self._table.append_block(block)
                row = block[-1]
                self._fail(
                    UnstableIntegrationError(
                        f"The integration diverged {row[0] - self._t0:.4g} s into the run (|δ| = "
                        f"{math.hypot(row[5], row[6]):.3g} m): {self._unstable}"
                    )
                )
        self._table.append_block(block)
        self._q = (float(block[-1, 1]), float(block[-1, 2]))

    def finish(self) -> RunResult:
        """Advance to the last pushed sample and return the run (with its error status if it failed).

        The run is over after this: a later :meth:`push` is refused and ``finish()`` again
        returns the same run.
        """
        if self._finished is not None:
            return self._finished
        if self.error is None and self.started:
            with contextlib.suppress(SimulationError):
                if not self.released:
                    self._advance(float(self._cursor.view[-1, 0]), final=True)
                while self.catching_up:  # in pieces: a low gain's catch-up may be millions of steps
                    self._advance(self.time + 100_000 * self.h, final=True)
        self._finished = self.result()
        return self._finished

    def stop(self) -> RunResult:
        """End the run now (the user's Stop): the rest of a catch-up under way is left out.

        Not released or not catching up: the same as :meth:`finish`. Catching up: the run
        is stepped to the release if it is not there yet (the pushed path is kept whole),
        then ends at its latest sample with status ``stopped``.
        """
        if not self.catching_up:
            return self.finish()
        assert self._catch_from is not None
        with contextlib.suppress(SimulationError):
            self._advance(self._t0 + (self._catch_from + 0.5) * self.h, final=True)
        if not self.catching_up:
            return self.finish()
        row = self._table.last()
        self._finished = self.result().with_status(
            RunStatus.STOPPED,
            f"Stopped by the user while the arm caught up, at t = {row[0]:.4g} s (|δ| = {math.hypot(row[5], row[6]):.2g} m).",
        )
        return self._finished

    def result(self) -> RunResult:
        """The samples recorded so far as a :class:`RunResult`."""
        table = self._table.rows()
        status, message = (RunStatus(self.error.code), self.error.message) if self.error else (RunStatus.OK, "")
        columns = [table[:, i].copy() for i in range(len(COLUMNS))]
        return RunResult.from_columns(
            columns,
            mode=Mode.LIVE,
            l1=self.arm.l1,
            l2=self.arm.l2,
            vmax=self.vmax,
            h=self.h,
            gain=self.gain,
            solver=self.solver,
            elbow=self.elbow,
            status=status,
            message=message,
            edge=self.edge,
        )

    # ------------------------------------------------------------- helpers
    def _fail(self, error: SimulationError) -> NoReturn:
        self.error = error
        error.partial = self.result()
        raise error
