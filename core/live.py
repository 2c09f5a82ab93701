"""Live runs (mode 3): the arm follows pushed cursor samples, at the edge of the ring too, and catches up after a release."""

from __future__ import annotations

import contextlib
import math
from typing import Any, NoReturn

import numpy as np

from core.arm import Arm
from core.checks import MAX_RUN_SAMPLES, checked_choice, positive_number, real_number, run_size_problem, shown
from core.errors import (
    ArgError,
    FirstPointNotReachableError,
    InfiniteSignalError,
    PointNotReachableError,
    SimulationError,
    SingularConfigurationError,
    UnstableIntegrationError,
)
from core.kernel_path import compiled_run
from core.kernels import ScalarRate, integrate_rate, jacobian_and_command
from core.law import Law, ResolvedRate, parse_law
from core.results import COLUMNS, RunResult
from core.simulator import (
    DEFAULT_GAIN,
    DIVERGED_SHARE,
    Integrator,
    Table,
    angle_arrays,
    law_integrator,
    law_stability_problem,
    row_range,
    singular_start,
    start_angles,
)
from core.start import Pair, StartPose
from core.vocabulary import EdgePolicy, Elbow, FloatArray, Mode, RunStatus, Solver

IndexArray = np.ndarray[Any, np.dtype[np.intp]]

# In edge="follow", targets are pulled this fraction of l1+l2 inside the ring's edges.
EDGE_MARGIN = 1e-3
# Damping switches on when |sin q2| falls below this, growing to DAMPING_MAX * (l1 + l2).
DAMPING_THRESHOLD = 0.1
DAMPING_MAX = 0.05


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
    """Like :func:`integrate`, with a damped least-squares inverse that stays finite at singularities (:func:`edge_rate`)."""
    rate = edge_rate(arm, gain)
    # The one loop of every law (core.kernels.integrate_rate): its Euler and RK4 steps, with this rate.
    return angle_arrays(*integrate_rate(rate, solver, h, q1, q2, x_ref, y_ref, vx_feed, vy_feed))


def edge_rate(arm: Arm, gain: float) -> ScalarRate:
    """Resolved rate as a live run with ``edge="follow"`` steps it: a damped least-squares inverse that stays finite.

    ``qdot = (J^T J + lambda^2 I)^-1 J^T u`` with ``lambda`` zero away from the ring's edges
    and growing as ``|sin q2|`` falls below :data:`DAMPING_THRESHOLD` (Nakamura's rule),
    so the arm stretches along the edge instead of blowing up.
    """
    sin = math.sin
    damping_max_sq = (DAMPING_MAX * arm.outer_radius) ** 2
    terms = jacobian_and_command(arm.l1, arm.l2, gain)

    def rate(a1: float, a2: float, xr: float, yr: float, vx: float, vy: float) -> tuple[float, float]:
        j00, j01, j10, j11, ux, uy = terms(a1, a2, xr, yr, vx, vy)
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

    return rate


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


def _last_step(
    t: float, final: bool, t0: float, h: float, last_pushed: float, catch_from: int | None, catch_end: int
) -> int:
    """The index of the last step a live run may take by time ``t`` (-1: none), from ``t0`` at steps of ``h``."""
    if catch_from is not None:
        # Released: the path is complete, and the steps go on past its end (np.interp holds
        # x* at the release point there), up to the catch-up's bound.
        steps = (t - t0) / h + 1e-9
        return catch_end if steps >= catch_end else int(math.floor(max(steps, -1.0)))
    limit = min(t, last_pushed)
    # Index of the last step whose time fits, with slack for rounding in t0 + k*h (-1: none, t = -inf too).
    last_index = int(math.floor(max((limit - t0) / h + 1e-9, -1.0)))
    if not final and t0 + last_index * h > limit:
        # That step's time rounds past the last pushed sample, where the cursor is held
        # still; the next push would give it another value. Wait for it, so the run never
        # depends on when advance_to was called.
        last_index -= 1
    return last_index


def _finite_part(q1_new: FloatArray, q2_new: FloatArray) -> tuple[FloatArray, FloatArray, bool]:
    """The angles up to the first that is not finite, and whether any was cut (results never hold NaN or inf)."""
    q1_array = np.asarray(q1_new, dtype=float)
    q2_array = np.asarray(q2_new, dtype=float)
    finite = np.isfinite(q1_array) & np.isfinite(q2_array)
    if finite.all():
        return q1_array, q2_array, False
    got = int(np.argmin(finite))
    return q1_array[:got], q2_array[:got], True


def _sample_block(
    arm: Arm, times: FloatArray, q1: FloatArray, q2: FloatArray, x_ref: FloatArray, y_ref: FloatArray
) -> Table:
    """Rows of the seven columns for the angles ``q1, q2`` at ``times``; ``x_ref[1:]``, ``y_ref[1:]`` their x*."""
    tip_x, tip_y = arm.forward(q1, q2)
    count = len(times)
    block: Table = np.column_stack(
        (times, q1, q2, tip_x, tip_y, tip_x - x_ref[1 : count + 1], tip_y - y_ref[1 : count + 1])
    )
    return block


def _singular_error(seconds: float) -> SingularConfigurationError:
    """The error of a live run that reached a singular pose ``seconds`` into it."""
    return SingularConfigurationError(
        f"The arm reached a singular configuration at t = {seconds:.4g} s into the "
        "run: the Jacobian cannot be inverted there. Keep the cursor away from the ring's edges."
    )


def _left_the_ring(arm: Arm, x: float, y: float, seconds: float) -> PointNotReachableError:
    """The error of a live run whose cursor left the ring at ``(x, y)``, ``seconds`` into it."""
    return PointNotReachableError(
        f"The cursor left the reachable ring {arm.describe_ring()} at ({shown(x, 3)}, "
        f"{shown(y, 3)}), r = {shown(math.hypot(x, y), 3)} m, {seconds:.3g} s into the run. "
        "The run up to there is kept."
    )


def _goal_and_loop(
    arm: Arm, law: Law, edge: EdgePolicy, x_ref: FloatArray, y_ref: FloatArray
) -> tuple[FloatArray, FloatArray, IndexArray, Integrator]:
    """What a live run steps toward, the indices of cursor samples out of reach (that stop it), and its loop.

    ``edge="follow"`` pulls the targets inside the ring, so nothing is out of reach; there
    resolved rate needs damping (:func:`integrate_damped`), every other law is defined anyway.
    """
    if edge is EdgePolicy.FOLLOW:
        x_goal, y_goal = nearest_reachable(arm, x_ref, y_ref)
        step = integrate_damped if isinstance(law, ResolvedRate) else law_integrator(law)
        return x_goal, y_goal, np.empty(0, dtype=int), step
    return x_ref, y_ref, np.flatnonzero(~arm.reachable_mask(x_ref, y_ref)), law_integrator(law)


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
        law: Law | str | None = None,
    ) -> None:
        if not isinstance(arm, Arm):
            raise ArgError(f"arm must be an Arm, got {shown(arm)}.")
        self.arm = arm
        self.vmax = positive_number("vmax", vmax, "m/s")
        self.h = positive_number("h", h, "s")
        #: The control law (:mod:`core.law`); resolved rate unless told otherwise.
        self.law = parse_law(law)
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
        self._unstable = law_stability_problem(self.law, arm, self.solver, self.gain, self.h)
        # The compiled loop (core.kernel_path) of _goal_and_loop's Python one, or None: that one, to the same bits.
        edge_damping = ((DAMPING_MAX * arm.outer_radius) ** 2, DAMPING_THRESHOLD)
        self._compiled = compiled_run(
            self.law, self.solver, arm, edge_damping if self.edge is EdgePolicy.FOLLOW else None
        )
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
        return self._table.rows(*row_range(start, stop, len(self._table)))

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
        defined = self.law.defined_at(self.arm, np.array([q1, q2]))
        singular = None if defined else singular_start(self.start_pose, q2)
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
        last_index = _last_step(t, final, self._t0, self.h, float(cursor[-1, 0]), self._catch_from, self._catch_end)
        if last_index < count:
            return count
        times = self._t0 + np.arange(count - 1, last_index + 1) * self.h
        x_ref, y_ref = _cursor_path_at(cursor, times)
        with np.errstate(over="ignore", invalid="ignore"):  # targets beyond the float range: outside the ring
            x_goal, y_goal, unreachable, step = _goal_and_loop(self.arm, self.law, self.edge, x_ref, y_ref)
            vx = np.clip(np.diff(x_goal) / self.h, -self.vmax, self.vmax)
            vy = np.clip(np.diff(y_goal) / self.h, -self.vmax, self.vmax)
        stop = len(times) if unreachable.size == 0 else int(unreachable[0])
        if stop > 1:
            references = (x_goal[:stop], y_goal[:stop], vx[: stop - 1], vy[: stop - 1])
            if self._compiled is not None:
                q1_new, q2_new, singular = self._compiled.angles(self.arm, self.gain, self.h, self._q, references)
            else:
                lists = [values.tolist() for values in references]
                q1_new, q2_new, singular = step(self.solver, self.arm, self.gain, self.h, *self._q, *lists)
            q1_array, q2_array, cut = _finite_part(q1_new, q2_new)
            singular = singular or cut
            got = len(q1_array)
            if got:
                block = _sample_block(self.arm, times[1 : got + 1], q1_array, q2_array, x_ref, y_ref)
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
                self._fail(_singular_error(self.time - self._t0))
        if unreachable.size:
            self._fail(_left_the_ring(self.arm, float(x_ref[stop]), float(y_ref[stop]), times[stop] - self._t0))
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
            law=self.law,
        )

    # ------------------------------------------------------------- helpers
    def _fail(self, error: SimulationError) -> NoReturn:
        self.error = error
        error.partial = self.result()
        raise error
