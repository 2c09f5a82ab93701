"""Many runs at once: :func:`simulate_batch` steps B runs of the control law together, vectorised across the batch.

Each run is a :class:`core.simulator.Simulator` for its checks, its errors and its result;
only the hot loop is shared. The loop does, for B runs at once and in the same order, the
floating-point operations :func:`core.simulator.integrate` does for one, so each run's
columns are those of :func:`core.simulate` (Euler bit for bit: numpy's float64 ``sin`` and
``cos`` give libm's values, which ``tests/core/test_batch.py`` checks on this machine).
"""

from __future__ import annotations

import math
import sys
import threading
from collections.abc import Sequence
from functools import cached_property
from numbers import Real
from typing import Any, NamedTuple

import numpy as np

from core.arm import Arm
from core.checks import checked_choice
from core.errors import ArgError, SimulationError
from core.kernel_path import step_compiled, stepped_compiled
from core.law import SINGULAR_TOLERANCE, Law, ResolvedRate, parse_law
from core.reference import Reference
from core.results import RunResult
from core.simulator import DEFAULT_GAIN, Simulator, _empty_block
from core.start import Pair
from core.vocabulary import BoolArray, Elbow, FloatArray, Solver

Block = np.ndarray[Any, np.dtype[np.float64]]


class _BatchRun(Simulator):
    """A run of a batch: a Simulator whose samples the batch loop writes into its columns instead of its own loop.

    ``batch_columns`` are the run's columns in the batch's table (None: it took no step
    together), ``batch_count`` how many samples the batch left in them (1: none beyond the
    start), ``batch_singular`` whether the run stopped at a singular or non-finite pose.
    """

    batch_columns: Block | None = None
    batch_count = 1
    batch_singular = False
    batch_tipped: int | None = None  # the compiled kernels leave a run's last tip to it

    def new_columns(self, samples: int) -> Block:
        """The start's column only: the batch's table takes the place of the rest."""
        # A run's own block, 48 B a sample, would be made and dropped for nothing.
        return np.empty((6, 1))

    def integrate_chunk(self, end: int) -> bool:
        """The batch's samples, adopted at once: Simulator.advance then judges them as its own loop's."""
        if self.batch_columns is not None:
            self.adopt_samples(self.batch_columns, self.batch_count, self.batch_tipped)
        return self.batch_singular


#: A batch of fewer runs than this goes run by run, each through simulate's own loop: a numpy call costs about as
#: much for one run as for twenty, so small batches are faster that way. The values are the measured crossover
#: (batch time against the same runs one by one; docs/performance.md, "Many runs at once").
STEPPED_TOGETHER_FROM: dict[Solver, int] = {Solver.EULER: 16, Solver.RK4: 24}


#: The largest table a batch may need (bytes): 48 B per run and sample of its longest reference (q1, q2, x, y, dx,
#: dy), whether it steps together or run by run (then each run keeps its own columns). A larger batch is refused
#: before anything is allocated, as numpy would fail to allocate it or the machine start swapping.
MAX_BATCH_BYTES = 2 * 1024**3
_BYTES_PER_SAMPLE = 48


def batch_size_problem(runs: int, longest: int) -> str | None:
    """Why ``runs`` runs of up to ``longest`` samples pass :data:`MAX_BATCH_BYTES`, or ``None`` when they fit.

    Example:
        >>> batch_size_problem(64, 2_000_001)[:62]
        'A batch of 64 runs of up to 2,000,001 samples needs a 5.72 GiB'
    """
    table = runs * longest * _BYTES_PER_SAMPLE
    if table <= MAX_BATCH_BYTES:
        return None
    return (
        f"A batch of {runs:,} runs of up to {longest:,} samples needs a {table / 2**30:.3g} GiB table "
        f"({_BYTES_PER_SAMPLE} B per run and sample), more than the {MAX_BATCH_BYTES / 2**30:g} GiB simulate_batch "
        "allows: give fewer runs at a time, a larger h or a shorter tmax (a study or twolink sweep goes in slices)."
    )


def _is_many(value: object) -> bool:
    """True for a list, a tuple or an array of values (one per run); anything else is one value, checked as ``simulate`` checks it."""
    return isinstance(value, list | tuple) or (isinstance(value, np.ndarray) and value.ndim >= 1)


def _is_pair(value: object) -> bool:
    """True for two numbers (one start offset for every run), not a sequence of offsets."""
    if isinstance(value, np.ndarray):
        return value.ndim == 1
    return isinstance(value, list | tuple) and len(value) == 2 and all(isinstance(part, Real) for part in value)


def _per_run(arguments: dict[str, tuple[object, bool]]) -> tuple[int, dict[str, list[object]]]:
    """Each argument as one value per run: ``(value, is_one)`` pairs broadcast to the batch size B (ARG_ERROR if they disagree)."""
    lists = {name: list(value) for name, (value, one) in arguments.items() if not one}  # type: ignore[call-overload]
    sizes = {name: len(items) for name, items in lists.items()}
    empty = [name for name, size in sizes.items() if size == 0]
    if empty:
        raise ArgError(f"{empty[0]} is an empty sequence: give one value for every run, or one per run.")
    count = max(sizes.values(), default=1)
    wrong = {name: size for name, size in sizes.items() if size not in (1, count)}  # one value: for every run
    if wrong:
        said = ", ".join(f"{size} {name}" for name, size in sizes.items())
        raise ArgError(
            f"simulate_batch got sequences of different lengths ({said}): give each one value (or a sequence of one) or one per run."
        )
    runs = {name: lists[name] * (count // len(lists[name])) if name in lists else [value] * count
            for name, (value, _one) in arguments.items()}  # fmt: skip
    return count, runs


def _made_runs(
    arms: object,
    references: object,
    vmax: object,
    gain: object,
    solver: Solver,
    elbow: object,
    start_offset: object,
    law: Law = ResolvedRate(),  # noqa: B008  # a frozen dataclass: one shared value is what is wanted
) -> list[Simulator | RunResult]:
    """A run for each: a :class:`_BatchRun` to step together, or a plain Simulator for fewer runs than
    :data:`STEPPED_TOGETHER_FROM`; or its result when it failed before its first step (as ``simulate``)."""
    count, runs = _per_run(
        {
            "arms": (arms, not _is_many(arms)),
            "references": (references, not _is_many(references)),
            "vmax": (vmax, not _is_many(vmax)),
            "gain": (gain, not _is_many(gain)),
            "elbow": (elbow, not _is_many(elbow)),
            "start_offset": (start_offset, start_offset is None or _is_pair(start_offset)),
        }
    )
    # Before any run is made: a plain Simulator allocates its columns as it is made, the batch its table after.
    longest = max((len(reference) for reference in runs["references"] if isinstance(reference, Reference)), default=0)
    too_large = batch_size_problem(count, longest)
    if too_large is not None:
        raise ArgError(too_large)
    together = stepped_compiled(law) or isinstance(law, ResolvedRate) and count >= STEPPED_TOGETHER_FROM[solver]
    kind = _BatchRun if together else Simulator
    made: list[Simulator | RunResult] = []
    for k in range(count):
        try:
            made.append(
                kind(
                    runs["arms"][k],  # type: ignore[arg-type]  # Simulator checks each value, naming it
                    runs["references"][k],  # type: ignore[arg-type]
                    runs["vmax"][k],  # type: ignore[arg-type]
                    runs["gain"][k],  # type: ignore[arg-type]
                    solver,
                    runs["elbow"][k],  # type: ignore[arg-type]
                    start_offset=runs["start_offset"][k],  # type: ignore[arg-type]
                    law=law,
                )
            )
        except SimulationError as error:
            if isinstance(error.partial, RunResult):  # the run failed (first point, singular start): its result
                made.append(error.partial)
                continue
            where = f"run {k + 1} of {count}: " if count > 1 else ""
            raise type(error)(f"{where}{error.message}") from None
    return made


# The batch's table, one (6, B) block per sample: each run's columns are strided views of it, never copied.
# Rows: q1, q2, x, y, dx, dy. The Jacobian is kept as J = [[-y, -b], [x, j11]] with b = l2 sin q12: its
# first column is the tip, and while a step runs rows dx, dy hold j11 and b. Every product and sum below
# is the scalar loop's to the bit, up to signs (IEEE negation is exact and rounding symmetric).
Q, X, Y, DX, DY = 0, 2, 3, 4, 5
ROWS = 6
# A run of the batch is checked pose by pose (|sin q2|, as integrate() does) only when its Jacobian came this close
# to singular or its angles may have grown this large (see _angle_bound); otherwise det J = l1 l2 sin q2 to far
# better than this margin (a rounding of q1 + q2 moves det J by at most |q| 2^-53 l1 l2).
_GUARD_SHARE, _GUARD_ROUNDING, _GUARD_ANGLE = 1e-6, 1e-13, 1e6
#: The largest table a batch keeps for the next one once its runs are gone (bytes; see :class:`_SpareTable`).
SPARE_LIMIT = 512_000_000


class _SpareTable:
    """The memory of the last batch's table, reused by the next batch once none of its runs is referenced any more.

    Fresh memory costs a page fault per page on first touch (1,000 Euler runs of 6,001 samples, a
    288 MB table: 582 ms in fresh ordinary pages, 1,155 ms with numpy's huge-page advice, 432 ms in
    reused memory, on the quiet machine), while a single run's few hundred kB come back from the
    allocator's heap. So the slices of one study or sweep reuse one table, and each releases it when
    it ends (:class:`core.study.StudyRun`, ``twolink sweep``): nothing stays after them. Only an array nothing else
    refers to is reused (every view of it, the runs' columns included, refers to it), so a run
    that is kept is never written over. :func:`release_spare_memory` lets it go.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._spare: FloatArray | None = None

    def take(self, size: int) -> FloatArray:
        """``size`` float64s: the spare when it is free and large enough, else new memory."""
        with self._lock:
            spare, self._spare = self._spare, None
        control = np.empty(0)  # referred to as the spare is when nothing else holds it
        if spare is not None and spare.size >= size and sys.getrefcount(spare) == sys.getrefcount(control):
            return spare
        return _empty_block((size,))

    def keep(self, memory: FloatArray) -> None:
        """Keep ``memory`` for the next batch (not above :data:`SPARE_LIMIT`)."""
        if memory.nbytes <= SPARE_LIMIT:
            with self._lock:
                self._spare = memory

    def release(self) -> None:
        with self._lock:
            self._spare = None


_SPARE = _SpareTable()


def release_spare_memory() -> None:
    """Let go of the memory simulate_batch keeps for its next call (at most :data:`SPARE_LIMIT` bytes)."""
    _SPARE.release()


class _Batch:
    """The runs that step, their parameters as ``(B,)`` rows, their references as blocks and the table they fill."""

    def __init__(self, runs: list[_BatchRun]) -> None:
        self.runs = runs
        self.size = len(runs)
        self.stops = np.array([run.computable_samples for run in runs])
        self.steps = int(self.stops.max()) - 1
        l1 = np.array([run.arm.l1 for run in runs])
        l2 = np.array([run.arm.l2 for run in runs])
        # Multiplies the rows [cos q1, sin q1, cos q12, sin q12] of a block.
        self.lengths = np.stack((l1, l1, l2, l2))
        self.minus_gain = -np.array([run.gain for run in runs])
        self.vmax = np.array([run.vmax for run in runs])
        self.h = np.array([run.reference.h for run in runs])
        # As the scalar loop has it: SINGULAR_TOLERANCE * l1 * l2.
        self.tolerance = np.array([SINGULAR_TOLERANCE * run.arm.l1 * run.arm.l2 for run in runs])
        shape = (self.steps + 1, ROWS, self.size)
        self.memory = _SPARE.take(shape[0] * shape[1] * shape[2])
        self.table = self.memory[: shape[0] * shape[1] * shape[2]].reshape(shape)
        self.table[0, Q : Q + 2] = np.array([run.first_angles for run in runs]).T
        shared = all(run.reference is runs[0].reference for run in runs)
        self.references = [runs[0].reference] if shared else [run.reference for run in runs]

    def stacked(self, pairs: list[tuple[FloatArray, FloatArray]]) -> Block:
        """Two rows of values per reference as a ``(steps + 1, 2, B or 1)`` block; a shorter row holds its last value."""
        block = np.empty((self.steps + 1, 2, len(pairs)))
        for column, pair in enumerate(pairs):
            for row, values in enumerate(pair):
                size = min(values.size, self.steps + 1)
                block[:size, row, column] = values[:size]
                block[size:, row, column] = values[size - 1]
        return block

    @cached_property
    def targets(self) -> tuple[Block, Block]:
        """``(-x*, -y*)`` and ``(vx, vy)`` at each sample (negated: ``x + (-x*)`` is ``x - x*`` to the bit).

        Built once per batch: the loop reads every row, the last sample's error the last one.
        """
        targets = self.stacked([(-ref.x, -ref.y) for ref in self.references])
        speeds = self.stacked([(ref.vx, ref.vy) for ref in self.references])
        return targets, speeds

    def midpoints(self) -> Block:
        """``(-xm, -ym)``: RK4's x* halfway through each step, ``x0 + (h/2) (x1 - x0) / h`` as the scalar loop has it."""
        pairs = []
        for ref in self.references:
            half = 0.5 * ref.h
            xm = ref.x[:-1] + half * ((ref.x[1:] - ref.x[:-1]) / ref.h)
            ym = ref.y[:-1] + half * ((ref.y[1:] - ref.y[:-1]) / ref.h)
            pairs.append((-xm, -ym))
        return self.stacked(pairs)


class _Rows(NamedTuple):
    """Views of the rows of a block (or of every block of the table at once: then iterate them together).

    Made once: the loop would otherwise slice each block anew at every step and stage.
    """

    q1: Block
    q2: Block
    q: Block
    cosines: Block  # cos q1, cos q12 -> x, j11
    sines: Block  # sin q1, sin q12 -> y, b
    jacobian: Block  # l1 c1, l1 s1, j11, b
    tip: Block  # x, y
    ends: Block  # j11, b while the rate is computed, then dx, dy
    b_y: Block  # b, y
    factors: Block  # [[j11, x], [b, y]]: what ux and uy multiply

    @classmethod
    def of(cls, array: Block) -> _Rows:
        """The views of ``array``, a ``(ROWS, B)`` block or the ``(samples, ROWS, B)`` table."""
        rows: list[tuple[Any, ...]] = [
            (Q,),
            (Q + 1,),
            (slice(0, 2),),
            (slice(2, None, 2),),
            (slice(3, None, 2),),
            (slice(2, 6),),
        ]
        rows += [(slice(X, Y + 1),), (slice(DX, DY + 1),), (slice(5, 2, -2),)]
        jacobian = array[..., 2:6, :]  # rows [[2, 3], [4, 5]] -> [[2, 4], [3, 5]] -> [[4, 2], [5, 3]], as views
        pairs = jacobian.reshape(*jacobian.shape[:-2], 2, 2, jacobian.shape[-1]).swapaxes(-3, -2)[..., ::-1, :]
        q1, q2, q, cosines, sines, jacobian_rows, tip, ends, b_y = (array[(..., *row, slice(None))] for row in rows)
        return cls(q1, q2, q, cosines, sines, jacobian_rows, tip, ends, b_y, pairs)


class _Law:
    """Preallocated work rows for B runs, and the law's Jacobian and rate computed into them (scalar loop's order)."""

    def __init__(self, batch: _Batch) -> None:
        width = batch.size
        self.lengths = batch.lengths
        self.minus_gain = batch.minus_gain
        self.angles = np.empty((2, width))  # q1, q1 + q2
        self.products = np.empty((2, width))
        self.dets = np.empty((2, width))  # det J, -det J
        self.error = np.empty((2, width))  # dx, dy
        self.command = np.empty((2, width))  # ux, uy
        self.terms = np.empty((2, 2, width))
        self.numerators = np.empty((2, width))
        # Views made once: the loop would otherwise make them anew at every step.
        self.q1_angle, self.sum_angle = self.angles
        self.swapped_products = self.products[::-1]
        self.command_column = self.command[:, None, :]
        self.x_terms, self.y_terms = self.terms

    def jacobian(self, rows: tuple[Block, ...]) -> None:
        """The tip (x, y) at the angles q1, q2 of a block's ``rows`` (see :class:`_Rows`) and j11, b; det J into :attr:`dets`."""
        q1, q2, _q, cosines, sines, jacobian, tip, ends, b_y, _factors = rows
        angles = self.angles
        np.copyto(self.q1_angle, q1)
        np.add(q1, q2, out=self.sum_angle)
        np.cos(angles, out=cosines)
        np.sin(angles, out=sines)
        np.multiply(jacobian, self.lengths, out=jacobian)  # l1 c1, l1 s1, j11 = l2 c12, b = l2 s12
        np.add(tip, ends, out=tip)  # x = l1 c1 + j11 (j10), y = l1 s1 + b (-j00)
        np.multiply(b_y, cosines, out=self.products)  # b x, y j11
        np.subtract(self.products, self.swapped_products, out=self.dets)  # det = j00 j11 - j01 j10, and -det

    def numerator(self, rows: tuple[Block, ...], target: Block, speed: Block) -> Block:
        """``(j11 ux + b uy, x ux + y uy)``: the rate times ``(det J, -det J)``, for ``target`` = (-x*, -y*), v* ``speed``.

        The tracking error (dx, dy) is left in :attr:`error`.
        """
        command = self.command
        np.add(rows[6], target, out=self.error)  # dx = x - x*, dy = y - y* (= -(j00 + y*))
        np.multiply(self.minus_gain, self.error, out=command)
        np.add(speed, command, out=command)  # ux = vx - K dx, uy = vy - K dy
        np.multiply(rows[9], self.command_column, out=self.terms)  # [[j11 ux, x ux], [b uy, y uy]]
        np.add(self.x_terms, self.y_terms, out=self.numerators)
        return self.numerators


# The Euler loop's work block, in rows of B: cos q12, cos q1, sin q12, sin q1 (times l2, l1, l2, l1: j11, l1 c1, b,
# l1 s1), then q1 + q2 and a sample's rows as the table has them (q1, q2, x, y, dx, dy). So the angles [q1 + q2, q1],
# their cosines, their sines, the tip and the error are each two neighbouring rows: each step computes through views
# made once (the only views a step gets are its sample's block, its reference values and its guard row), on whole
# neighbouring rows or single rows (numpy's fast path: measured, a call on one row costs well under one on two
# rows that are not neighbours, or on a row and a broadcast column), and copies the sample's rows to the table in
# one call.
_LINKS, _SUM, _POSE = 0, 4, 5
_WORK_ROWS = 11
# Steps whose det J the Euler loop keeps before folding them into the guard in one call.
_GUARD_CHUNK = 32


class _EulerViews(NamedTuple):
    """The Euler loop's work rows and every view a step computes through, made once per batch, grouped by stage.

    Each group is a tuple its stage unpacks once into locals before the first step, so a step
    neither slices nor looks up anything but its own sample's block, reference values and det row.
    """

    inputs: tuple[Block, ...]  # iterated together, one item a step: the table's blocks, -x*, -y*, vx, vy
    angles: tuple[Block, ...]  # q1, q2, q1 + q2, [q1 + q2, q1]
    links: tuple[Block, ...]  # [cos q12, cos q1], [sin q12, sin q1], all four, their lengths l2, l1, l2, l1
    tip: tuple[Block, ...]  # j11 = l2 c12, l1 c1, b = l2 s12, l1 s1 (the links times their lengths), x, y
    det: tuple[Block, ...]  # b x, y j11, h, h / det, -h / det
    command: tuple[Block, ...]  # dx, dy, -K (two rows), [dx, dy], [ux, uy], ux, uy
    rate: tuple[Block, ...]  # j11 ux, b uy, [x, y], [x ux, y uy], x ux, y uy, the numerators q1, q2, both, both steps
    pose: tuple[Block, ...]  # a sample's rows as the table has them (q1, q2, x, y, dx, dy), [q1, q2] in them
    guard: tuple[Block, ...]  # the chunk's det J a step, the highest and the lowest det J so far, a chunk's extreme

    @classmethod
    def of(cls, batch: _Batch) -> _EulerViews:
        """The views for ``batch``, the pose in them at each run's first pose."""
        targets, speeds = batch.targets
        width = batch.size
        work = np.empty((_WORK_ROWS, width))
        pose = work[_POSE : _POSE + ROWS]
        pose[Q : Q + 2] = batch.table[0, Q : Q + 2]
        links = work[_LINKS : _LINKS + 4]
        lengths = np.ascontiguousarray(batch.lengths[[2, 0, 3, 1]])  # l2, l1, l2, l1
        tip, error = pose[X : Y + 1], pose[DX : DY + 1]
        products, command, numerators, step, terms, tip_terms = (np.empty((2, width)) for _ in range(6))
        # One reference for the batch: its values as numbers (rows of one would take numpy's slow path, broadcasting).
        column = slice(None) if targets.shape[-1] > 1 else 0
        references = (targets[:, 0, column], targets[:, 1, column], speeds[:, 0, column], speeds[:, 1, column])
        extremes = (np.full(width, -np.inf), np.full(width, np.inf), np.empty(width))
        return cls(
            inputs=(batch.table, *references),
            angles=(pose[Q], pose[Q + 1], work[_SUM], work[_SUM : _POSE + 1]),
            links=(links[:2], links[2:], links, lengths),
            tip=(*links, *tip),
            det=(*products, batch.h, *step),
            command=(*error, np.repeat(batch.minus_gain[None], 2, axis=0), error, command, *command),
            rate=(*terms, tip, tip_terms, *tip_terms, *numerators, numerators, step),
            pose=(pose, pose[Q : Q + 2]),
            guard=(np.empty((_GUARD_CHUNK, width)), *extremes),
        )


def _euler(batch: _Batch) -> FloatArray:
    """``q += numerator * (h / det J)`` for every run and step; returns each run's smallest ``|det J|``, the guard.

    The guard is that of :func:`_suspects` (Euler's loop tests nothing itself): 0 for a run whose
    det J changed sign (it went through a singular pose) or overflowed (NaN).
    """
    views = _EulerViews.of(batch)
    _euler_steps(views, batch.steps)
    _pose, q = views.pose
    batch.table[batch.steps, Q : Q + 2] = q
    _dets, highest, lowest, _extreme = views.guard
    # Of one sign throughout: the smaller extreme's size; through 0 (or NaN): 0.
    guard: FloatArray = np.where(lowest > 0.0, lowest, np.where(highest < 0.0, -highest, 0.0))
    return guard


def _euler_steps(views: _EulerViews, steps: int) -> None:
    """Take ``steps`` Euler steps through ``views``: each sample's rows into the table, the range of det J into the guard."""
    q1, q2, q12, angles = views.angles
    cosines, sines, links, lengths = views.links
    j11, l1_c1, b, l1_s1, x, y = views.tip
    bx, y_j11, h, q1_step, q2_step = views.det
    dx, dy, minus_gain, error, command, ux, uy = views.command
    j11_ux, b_uy, tip, tip_terms, x_ux, y_uy, q1_numerator, q2_numerator, numerators, step = views.rate
    pose, q = views.pose
    dets, highest, lowest, chunk_extreme = views.guard
    add, subtract, multiply, divide, negative = np.add, np.subtract, np.multiply, np.divide, np.negative
    cos, sin, copyto = np.cos, np.sin, np.copyto  # locals: looked up once
    for start in range(0, steps, _GUARD_CHUNK):
        end = min(start + _GUARD_CHUNK, steps)
        chunk = [values[start:end] for values in views.inputs]
        # The last chunk may be shorter than the ring of dets: zip stops with the chunk.
        for block, x_target, y_target, x_speed, y_speed, det in zip(*chunk, dets, strict=False):
            add(q1, q2, q12)
            cos(angles, cosines)
            sin(angles, sines)
            multiply(links, lengths, links)
            add(l1_c1, j11, x)  # x = l1 c1 + j11 (j10), y = l1 s1 + b (-j00)
            add(l1_s1, b, y)
            multiply(b, x, bx)
            multiply(y, j11, y_j11)
            subtract(bx, y_j11, det)  # j00 j11 - j01 j10, with j00 = -y and j01 = -b
            divide(h, det, q1_step)
            negative(q1_step, q2_step)  # q2's numerator is -(j00 uy - j10 ux): its sign goes with the step
            add(x, x_target, dx)  # dx = x - x*, dy = y - y* (= -(j00 + y*))
            add(y, y_target, dy)
            multiply(minus_gain, error, command)
            add(x_speed, ux, ux)  # ux = vx - K dx, uy = vy - K dy
            add(y_speed, uy, uy)
            multiply(j11, ux, j11_ux)
            multiply(b, uy, b_uy)
            multiply(tip, command, tip_terms)
            add(j11_ux, b_uy, q1_numerator)
            add(x_ux, y_uy, q2_numerator)
            multiply(numerators, step, numerators)
            copyto(block, pose)
            add(q, numerators, q)
        filled = dets[: end - start]  # NaN stays NaN
        np.maximum(highest, filled.max(axis=0, out=chunk_extreme), out=highest)
        np.minimum(lowest, filled.min(axis=0, out=chunk_extreme), out=lowest)


def _rk4(batch: _Batch, law: _Law) -> tuple[FloatArray, Block]:
    """Classical RK4 on the continuous law for every run; returns each run's and each step's min |det J| over the stages.

    Those are the guard of :func:`_suspects`: a stage at or below the tolerance refuses its step, as in integrate().
    """
    targets, speeds = batch.targets
    midpoints = batch.midpoints()
    width = batch.size
    table, h = batch.table, batch.h
    half, sixth = 0.5 * h, h / 6.0
    k1, k2, k3, k4 = (np.empty((2, width)) for _ in range(4))
    stage = np.empty((ROWS, width))  # a stage's angles and Jacobian (a step's own pose keeps its block)
    stage_rows, stage_q = _Rows.of(stage), stage[0:2]
    scaled, size, total = np.empty((2, width)), np.empty(width), np.empty((2, width))
    det = law.dets[0]
    smallest = np.empty((batch.steps, width))
    least = np.full(width, np.inf)

    def rate(rows: tuple[Block, ...], target: Block, speed: Block, out: Block, worst: FloatArray) -> None:
        law.jacobian(rows)
        np.abs(det, out=size)
        np.minimum(worst, size, out=worst)  # NaN (a stage that overflowed) stays NaN: the step is refused
        np.divide(law.numerator(rows, target, speed), law.dets, out=out)

    rows = _Rows.of(table)
    for j, here in zip(range(batch.steps), zip(*rows, strict=True), strict=False):
        q, target, speed, worst, midpoint = here[2], targets[j], speeds[j], smallest[j], midpoints[j]
        worst.fill(np.inf)
        rate(here, target, speed, k1, worst)
        np.copyto(here[7], law.error)  # dx, dy into the rows j11 and b no longer need
        np.multiply(half, k1, out=scaled)
        np.add(q, scaled, out=stage_q)
        rate(stage_rows, midpoint, speed, k2, worst)
        np.multiply(half, k2, out=scaled)
        np.add(q, scaled, out=stage_q)
        rate(stage_rows, midpoint, speed, k3, worst)
        np.multiply(h, k3, out=scaled)
        np.add(q, scaled, out=stage_q)
        rate(stage_rows, targets[j + 1], speed, k4, worst)
        # h / 6 * (k1 + 2 (k2 + k3) + k4), in the scalar loop's order.
        np.add(k2, k3, out=total)
        np.multiply(2.0, total, out=total)
        np.add(k1, total, out=total)
        np.add(total, k4, out=total)
        np.multiply(sixth, total, out=total)
        np.add(q, total, out=table[j + 1, 0:2])
        np.minimum(least, worst, out=least)
    return least, smallest


def _first(mask: BoolArray, limit: int) -> int | None:
    """Index of the first True of ``mask`` before ``limit``, or None."""
    if limit <= 0:
        return None
    hit = int(np.argmax(mask[:limit]))
    return hit if mask[hit] else None


def _suspects(batch: _Batch, guard: FloatArray, solver: Solver) -> BoolArray:
    """True for the runs the guard cannot vouch for: :func:`_checked_count` cuts them sample by sample.

    RK4's guard is exact: min |det J| over a run's stages against the loop's tolerance, as
    integrate() refuses a stage. Euler's loop tests nothing (integrate() checks |sin q2| of
    every pose afterwards): a run whose ``|det J|`` stayed well above a margin and whose angles
    stayed moderate cannot have met a pose near singular, and skips that check.
    The last pose of each run (no step starts there) is checked as integrate() checks it.
    """
    width = batch.size
    suspect: BoolArray
    with np.errstate(all="ignore"):
        if solver is Solver.EULER:
            l1, l2 = batch.lengths[0], batch.lengths[2]
            margin: FloatArray = _GUARD_SHARE * l1 * l2 + _GUARD_ROUNDING * (l1 + l2) ** 2
            suspect = ~(guard > margin) | ~(_angle_bound(batch, batch.h / guard) < _GUARD_ANGLE)
        else:
            suspect = ~(guard > batch.tolerance)
        last = batch.table[batch.stops - 1, Q : Q + 2, np.arange(width)]  # (B, 2): each run's last pose
        suspect |= ~np.all(np.isfinite(last), axis=1)
        if solver is Solver.EULER:
            suspect |= ~(np.abs(np.sin(last[:, 1])) > SINGULAR_TOLERANCE)
    return suspect


def _angle_bound(batch: _Batch, largest_step: FloatArray) -> FloatArray:
    """For each run, a bound on ``|q1|`` and ``|q2|`` over its own poses, from ``g``, its largest ``|h / det J|``.

    A run's steps read only points inside its ring (``|x*|, |y*| < l1 + l2 = R``) and speeds up to
    its vmax (it stops before the first that is not), and its tip is within R: so ``|ux|, |uy| <=
    U = vmax + 2 K R``, each numerator is at most ``2 R U`` and a step moves an angle by at most
    ``2 R U g``. Twice that covers the roundings; the bound is the start's angle plus one such move
    a step. Checking it costs nothing a step, where tracking the angles cost a pass over the table.
    """
    reach = batch.lengths[0] + batch.lengths[2]
    command = batch.vmax + 2.0 * -batch.minus_gain * reach
    start = np.max(np.abs(batch.table[0, Q : Q + 2]), axis=0)
    bound: FloatArray = start + (batch.stops - 1) * (4.0 * reach * command * largest_step)
    return bound


def _checked_count(batch: _Batch, column: int, smallest: Block | None, solver: Solver) -> tuple[int, bool]:
    """Samples a suspect run keeps, and whether it stopped singular, exactly as integrate() and Simulator cut it."""
    stop = int(batch.stops[column])
    q1 = batch.table[1:stop, Q, column]
    q2 = batch.table[1:stop, Q + 1, column]
    with np.errstate(invalid="ignore"):
        if smallest is None:
            # Euler, as integrate(): every reached pose is checked after the loop, cut after the first singular one.
            first = _first(~(np.abs(np.sin(q2)) > SINGULAR_TOLERANCE), stop - 1)
            kept = stop - 1 if first is None else first + 1
        else:
            first = _first(~(smallest[:, column] > batch.tolerance[column]), stop - 1)
            kept = stop - 1 if first is None else first  # the samples before the refused step
    singular = first is not None
    if kept and not singular:
        singular = not (math.isfinite(q1[kept - 1]) and math.isfinite(q2[kept - 1]))
    if singular:
        # As Simulator.integrate_chunk: keep only finite samples so results never hold NaN or inf.
        bad = _first(~(np.isfinite(q1) & np.isfinite(q2)), kept)
        kept = kept if bad is None else bad
    run = batch.runs[column]
    # Arm.forward's tips for these samples: the Jacobian's equal them but where an angle sum overflows.
    rows = batch.table[1 : kept + 1, :, column]
    rows[:, X], rows[:, Y] = run.arm.forward(rows[:, Q].copy(), rows[:, Q + 1].copy())
    rows[:, DX] = rows[:, X] - run.reference.x[1 : kept + 1]
    rows[:, DY] = rows[:, Y] - run.reference.y[1 : kept + 1]
    return 1 + kept, singular


def _step_together(runs: list[_BatchRun], solver: Solver) -> None:
    """The loop for every run that has steps to take; each gets its samples in its columns (see :class:`_BatchRun`)."""
    if step_compiled(runs, _SPARE):
        return
    stepping = []
    for run in runs:
        if run.computable_samples > 1 and not abs(math.sin(run.first_angles[1])) > SINGULAR_TOLERANCE:
            run.batch_singular = True  # a singular first pose: integrate() takes no step
        elif run.computable_samples > 1:
            stepping.append(run)
    if not stepping:
        return
    batch = _Batch(stepping)
    law = _Law(batch)
    smallest = None
    with np.errstate(all="ignore"):  # a run that diverges goes to inf or NaN; it is cut where its own loop stops
        if solver is Solver.RK4:
            guard, smallest = _rk4(batch, law)
        else:
            guard = _euler(batch)
        last = batch.table[batch.steps]  # no step starts at the last sample: its tip is computed here
        law.jacobian(_Rows.of(last))
        np.add(last[X : Y + 1], batch.targets[0][batch.steps], out=last[DX : DY + 1])
        suspect = _suspects(batch, guard, solver)
    for column, run in enumerate(stepping):
        run.batch_columns = batch.table[:, 0:6, column].T
        run.batch_count = int(batch.stops[column])
        if suspect[column]:
            run.batch_count, run.batch_singular = _checked_count(batch, column, smallest, solver)
    _SPARE.keep(batch.memory)


def simulate_batch(
    arms: Arm | Sequence[Arm],
    references: Reference | Sequence[Reference],
    vmax: float | Sequence[float],
    gain: float | Sequence[float] = DEFAULT_GAIN,
    solver: Solver | str = Solver.RK4,
    elbow: Elbow | str | Sequence[Elbow | str] = Elbow.UP,
    start_offset: Pair | Sequence[Pair | None] | None = None,
    *,
    law: Law | str | None = None,
) -> list[RunResult]:
    """B runs of :func:`core.simulate` at once, vectorised across the batch; one :class:`RunResult` per run, in order.

    Each argument is one value for every run or a sequence of one per run (all sequences of
    the same length B): ``arms`` an :class:`Arm`, ``references`` a :class:`Reference`,
    ``vmax`` and ``gain`` numbers, ``elbow`` ``"up"`` or ``"down"``, ``start_offset`` None
    (on the path) or a pair ``(dx0, dy0)``. ``solver`` is one for the batch. Runs may
    differ in everything else, the sample count included. Each run's result equals
    ``simulate``'s for the same inputs (Euler bit for bit, RK4 within 1e-12); a run that
    fails does not raise: its result carries the error in ``status`` and ``message`` and
    the samples up to the failure, as ``simulate``'s ``error.partial``. Bad arguments
    raise the error ``simulate`` would (ARG_ERROR, ...), naming the run; a batch whose runs
    times its longest reference would need more than :data:`MAX_BATCH_BYTES` of samples is
    ARG_ERROR before anything is allocated. ``law`` is one for the batch (:mod:`core.law`). Runs of a built-in law go
    through its compiled loop when the compiled kernels are in use (:mod:`core.kernel_path`); else resolved rate's are
    vectorised, and fewer than :data:`STEPPED_TOGETHER_FROM` (16 Euler, 24 RK4) or other laws' go one by one.

    Example:
        >>> ref = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0, 1, 0.001)
        >>> runs = simulate_batch(Arm(1.0, 0.8), ref, vmax=1.0, gain=[1.0, 10.0, 5000.0], solver="euler")
        >>> [str(run.status) for run in runs], [len(run) for run in runs]
        (['ok', 'ok', 'UNSTABLE_INTEGRATION_ERROR'], [1001, 1001, 9])
    """
    chosen = checked_choice("solver", solver, Solver)
    made = _made_runs(arms, references, vmax, gain, chosen, elbow, start_offset, parse_law(law))
    runs = [run for run in made if isinstance(run, _BatchRun)]
    _step_together(runs, chosen)
    results: list[RunResult] = []
    for item in made:
        if isinstance(item, RunResult):
            results.append(item)
            continue
        try:
            results.append(item.run())
        except SimulationError as error:
            results.append(error.partial)
            # The error's traceback refers to the run, whose columns are the table's: without it the
            # table is free as soon as the results are, not only when the garbage collector comes by.
            error.__traceback__ = None
    return results
