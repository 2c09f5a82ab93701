"""Which loops run the built-in laws: numba's compiled kernels (:mod:`core.compiled`) or the Python ones, to the same bits.

The environment variable ``TWOLINK_KERNEL`` chooses: ``python`` always takes the Python loops;
``compiled`` the compiled kernels, or ARG_ERROR saying why they cannot be used; unset (or empty),
the compiled kernels wherever numba is installed and compiles them, the Python loops elsewhere.
Either way a run gives the same bits (``tests/core/test_compiled.py``).

The kernels are compiled, or read from numba's cache on disk, once per process: by the first run
that asks for them (a headless run then waits for it), or ahead of time on a thread
(:func:`compile_in_background`, as the window does at launch), during which runs take the Python
loops. A law of the caller's own always runs by its specification (:func:`core.law.follow`).
"""

from __future__ import annotations

import math
import os
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, Protocol

import numpy as np

from core.arm import Arm
from core.errors import ArgError
from core.kernels import DAMPED, EDGE, EULER, INLINE_EULER, RESOLVED, RK4, TRANSPOSE, first_singular_pose
from core.law import SINGULAR_TOLERANCE, DampedLeastSquares, JacobianTranspose, Law, ResolvedRate
from core.reference import Reference
from core.vocabulary import FloatArray, Solver

Block = np.ndarray[Any, np.dtype[np.float64]]
# Resolved rate's Euler loop tests no pose; Python tests each it reached afterwards, |sin q2| against
# SINGULAR_TOLERANCE (1e-9). The compiled loop says whether that test can find one: det J, which it
# computes at each pose a step starts from, is l1 l2 sin q2 up to the rounding of q1 + q2 (at most
# |q| 2^-53 l1 l2, under 2.3e-10 l1 l2 for angles below _GUARD_ANGLE) and of the products (well under
# 1e-13 (l1 + l2)^2). So where every |det J| passed the margin below and every angle stayed below
# _GUARD_ANGLE, |sin q2| > 1e-6 at every such pose; the last pose, where no step starts, is tested with
# libm's sine against twice the tolerance, so that another sine's last bit cannot matter either.
_GUARD_SHARE, _GUARD_ROUNDING, _GUARD_ANGLE = 1e-6, 1e-13, 1e6

KERNEL_VARIABLE = "TWOLINK_KERNEL"


class KernelChoice(StrEnum):
    """What ``TWOLINK_KERNEL`` asks for."""

    AUTOMATIC = ""
    PYTHON = "python"
    COMPILED = "compiled"


def requested_kernel() -> KernelChoice:
    """``TWOLINK_KERNEL`` as a choice; ARG_ERROR for any other value."""
    value = os.environ.get(KERNEL_VARIABLE, "").strip().lower()
    try:
        return KernelChoice(value)
    except ValueError:
        raise ArgError(
            f"{KERNEL_VARIABLE} must be 'python' or 'compiled' (or unset: compiled where numba is installed), "
            f"found {os.environ.get(KERNEL_VARIABLE)!r}."
        ) from None


class _CompiledKernels:
    """The compiled kernels of this process: not loaded yet, loading (in some thread), loaded, or failed (and why)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._started = False
        self._loaded = threading.Event()
        self.module: Kernels | None = None
        self.failure = ""
        self.numba_version = ""

    @property
    def loading(self) -> bool:
        """True while another thread compiles them."""
        return self._started and not self._loaded.is_set()

    def start(self) -> bool:
        """True for the one caller that is to load them (the others wait, or take the Python loops meanwhile)."""
        with self._lock:
            first, self._started = not self._started, True
        return first

    def load(self) -> None:
        """Import numba and the kernels (which compiles them, or reads them from numba's cache); on failure, say why."""
        try:
            # Intel's vector maths library, when installed, would give numba other sines than libm's: never.
            os.environ.setdefault("NUMBA_DISABLE_INTEL_SVML", "1")
            import numba

            from core import compiled

            self.numba_version = numba.__version__
            self.module = compiled
        except ImportError as error:
            self.failure = (
                f"numba is not installed ({error})" if "numba" in str(error) else f"numba failed to load: {error}"
            )
        except Exception as error:  # numba's own errors: it could not compile them here
            self.failure = f"numba could not compile them ({type(error).__name__}: {error})"
        finally:
            self._loaded.set()

    def wait(self) -> None:
        self._loaded.wait()


_KERNELS = _CompiledKernels()


def compiled_kernels() -> Kernels | None:
    """:mod:`core.compiled` when the runs are to use it; None for the Python loops (same bits).

    Loads the kernels at the first call; while :func:`compile_in_background` loads them, None
    (unless ``TWOLINK_KERNEL=compiled``: then it waits for them). ARG_ERROR when
    ``TWOLINK_KERNEL=compiled`` and they cannot be used.
    """
    choice = requested_kernel()
    if choice is KernelChoice.PYTHON:
        return None
    if _KERNELS.start():
        _KERNELS.load()
    elif _KERNELS.loading and choice is KernelChoice.AUTOMATIC:
        return None
    _KERNELS.wait()
    if _KERNELS.module is None and choice is KernelChoice.COMPILED:
        raise ArgError(
            f"{KERNEL_VARIABLE}=compiled, but the compiled kernels cannot be used: {_KERNELS.failure}. "
            f"Install numba, or unset {KERNEL_VARIABLE} (or set it to 'python') to run the same laws in Python."
        )
    return _KERNELS.module


def compile_in_background() -> None:
    """Load the compiled kernels on a thread of their own, unless the Python loops are asked for or they are loaded.

    Runs that start meanwhile take the Python loops, to the same bits; ``TWOLINK_KERNEL=compiled``
    ones wait for the kernels.
    """
    if requested_kernel() is KernelChoice.PYTHON or not _KERNELS.start():
        return
    # Not a daemon: a process that ends meanwhile waits for it, never stopping LLVM in the middle of its work.
    threading.Thread(target=_KERNELS.load, name="twolink-compile-kernels").start()


def kernel_in_use() -> str:
    """Which loops the runs use, for ``twolink --version`` and Help → About: ``"compiled (numba 0.68.1)"``, or
    ``"Python (…why…)"``. Loads the kernels if need be, but does not wait while they compile on their thread.

    ARG_ERROR as :func:`compiled_kernels` (``TWOLINK_KERNEL`` unreadable, or ``compiled`` and they cannot be used).
    """
    choice = requested_kernel()
    if choice is KernelChoice.PYTHON:
        return f"Python ({KERNEL_VARIABLE}=python)"
    if _KERNELS.loading and choice is KernelChoice.AUTOMATIC:
        return "Python while the compiled kernels are being compiled"
    if compiled_kernels() is None:
        return f"Python (the compiled kernels cannot be used: {_KERNELS.failure})"
    return f"compiled (numba {_KERNELS.numba_version})"


Constants = tuple[float, float, float, float]
"""``(l1, l2, K, h)``: the arm's link lengths, the gain and the step, as the compiled loops take them."""
References = tuple[FloatArray, FloatArray, FloatArray, FloatArray]
"""``(x*, y*, vx, vy)``: the reference and its feed-forward speeds, indexed by sample."""
Steps = tuple[int, bool, bool, int]
"""What a compiled loop gives: the steps it completed, whether it stopped early, whether Python's test of every
pose may find one singular, and how many poses have their tip (see :mod:`core.compiled`)."""
Triple = tuple[float, float, float]


class Kernels(Protocol):
    """What :mod:`core.compiled` has: its two loops (see there)."""

    def inline_euler(
        self, constants: Constants, references: References, columns: Block, first: int, last: int, guard: Triple
    ) -> Steps: ...

    def rate_loop(
        self,
        loop: int,
        kind: int,
        constants: Constants,
        parameters: Triple,
        references: References,
        columns: Block,
        first: int,
        last: int,
    ) -> Steps: ...


@dataclass(frozen=True)
class CompiledRun:
    """A built-in law's loop in the compiled kernels: which loop and rate (:mod:`core.kernels`' numbers), the rate's
    parameters (computed here in Python, as the Python rates compute them), and :func:`core.simulator.integrate`'s
    checks around resolved rate's loop (``resolved_checks``: no step from a singular start; after Euler's loop,
    the run cut at its first singular pose)."""

    kernels: Kernels
    loop: int
    rate: int
    parameters: Triple
    resolved_checks: bool

    def integrate(
        self,
        arm: Arm,
        gain: float,
        h: float,
        references: References,
        columns: Block,
        first: int,
        last: int,
    ) -> tuple[int, bool, int]:
        """From column ``first`` of ``columns`` (six rows: q1, q2, x, y, dx, dy) towards ``last``: the new samples
        kept and whether the run stopped singular, exactly as the Python loop and Simulator cut them, and how many
        samples from ``first`` have their tip and error written (the others' are Arm.forward's to compute).

        ``references`` are ``x*, y*, vx, vy``, indexed as the columns.
        """
        if self.resolved_checks and not abs(math.sin(float(columns[1, first]))) > SINGULAR_TOLERANCE:
            return 0, True, 0
        constants = (arm.l1, arm.l2, gain, h)
        if self.loop == INLINE_EULER:
            margin = _GUARD_SHARE * arm.l1 * arm.l2 + _GUARD_ROUNDING * (arm.l1 + arm.l2) ** 2
            guard = (margin, _GUARD_ANGLE, 2.0 * SINGULAR_TOLERANCE)
            done, singular, suspect, tipped = self.kernels.inline_euler(
                constants, references, columns, first, last, guard
            )
        else:
            done, singular, suspect, tipped = self.kernels.rate_loop(
                self.loop, self.rate, constants, self.parameters, references, columns, first, last
            )
        kept = int(done)
        q1, q2 = columns[0, first + 1 : first + 1 + kept], columns[1, first + 1 : first + 1 + kept]
        if suspect:  # Python's test of every pose resolved rate's Euler loop reached (see _GUARD_SHARE)
            pose = first_singular_pose(q2)
            if pose is not None:
                kept, singular = pose + 1, True
        if singular:
            # As Simulator: keep only finite samples, so results never hold NaN or inf.
            finite = np.isfinite(q1[:kept]) & np.isfinite(q2[:kept])
            kept = kept if finite.all() else int(np.argmin(finite))
        return kept, bool(singular), min(int(tipped), kept + 1)

    def angles(
        self, arm: Arm, gain: float, h: float, q: tuple[float, float], references: tuple[FloatArray, ...]
    ) -> tuple[FloatArray, FloatArray, bool]:
        """The :data:`core.simulator.Integrator` of this loop, from ``q`` along ``references`` (``x*, y*`` one longer
        than ``vx, vy``): the angles reached and whether the run stopped singular."""
        x_ref, y_ref, vx_feed, vy_feed = references
        columns = np.empty((6, len(x_ref)))
        columns[0, 0], columns[1, 0] = q
        kept, singular, _tipped = self.integrate(
            arm, gain, h, (x_ref, y_ref, vx_feed, vy_feed), columns, 0, len(x_ref) - 1
        )
        return columns[0, 1 : kept + 1], columns[1, 1 : kept + 1], singular


def compiled_run(law: Law, solver: Solver, arm: Arm, edge: tuple[float, float] | None = None) -> CompiledRun | None:
    """The compiled loop of ``law`` with ``solver`` on ``arm``, the one :func:`core.simulator.law_integrator` picks in
    Python; None on the Python path (:func:`compiled_kernels`) and for a law of the caller's own. ``edge``: resolved
    rate following the ring's edge (:func:`core.live.integrate_damped`), with its largest λ² and its threshold."""
    kernels = compiled_kernels()
    if kernels is None:
        return None
    euler = solver is Solver.EULER
    loop = EULER if euler else RK4
    if isinstance(law, ResolvedRate) and edge is not None:
        return CompiledRun(kernels, loop, EDGE, (*edge, 2.0), False)
    resolved = (SINGULAR_TOLERANCE * arm.l1 * arm.l2, 0.0, 0.0)
    if isinstance(law, ResolvedRate):
        return CompiledRun(kernels, INLINE_EULER if euler else RK4, RESOLVED, resolved, True)
    if isinstance(law, DampedLeastSquares) and law.damping == 0.0:
        return CompiledRun(kernels, loop, RESOLVED, resolved, False)
    damping_sq = _damping_squared(law)
    if damping_sq is not None:
        return CompiledRun(kernels, loop, DAMPED, (damping_sq, 0.0, 0.0), False)
    if isinstance(law, JacobianTranspose):
        return CompiledRun(kernels, loop, TRANSPOSE, (law.alpha, 0.0, 0.0), False)
    return None


def _damping_squared(law: Law) -> float | None:
    """λ² of damped least squares, as its Python rate has it; None for another law, or where λ² overflows (there
    the Python loop raises OverflowError as the run begins: that run takes it, the same on either path)."""
    if not isinstance(law, DampedLeastSquares):
        return None
    try:
        return law.damping**2
    except OverflowError:
        return None


def stepped_compiled(law: Law) -> bool:
    """Whether :func:`core.simulate_batch` steps runs of ``law`` through the compiled kernels (:func:`step_compiled`):
    then every run has its :func:`compiled_run`."""
    if isinstance(law, DampedLeastSquares) and law.damping != 0.0 and _damping_squared(law) is None:
        return False
    return isinstance(law, ResolvedRate | DampedLeastSquares | JacobianTranspose) and compiled_kernels() is not None


class SpareMemory(Protocol):
    """Memory a batch takes for its table and gives back for the next (``core.batch._SpareTable``)."""

    def take(self, size: int) -> FloatArray: ...

    def keep(self, memory: FloatArray) -> None: ...


class SteppedRun(Protocol):
    """A run of a batch, as :func:`step_compiled` steps it (``core.batch._BatchRun``)."""

    arm: Arm
    gain: float
    reference: Reference
    compiled: CompiledRun | None
    batch_columns: Block | None
    batch_count: int
    batch_singular: bool
    batch_tipped: int | None

    @property
    def first_angles(self) -> tuple[float, float]: ...

    @property
    def computable_samples(self) -> int: ...


def step_compiled(runs: Sequence[SteppedRun], memory: SpareMemory) -> bool:
    """Each run's samples by its compiled loop, into one table of ``memory``; False (nothing done) unless every run has one.

    Run ``k``'s six rows are ``table[k]``, contiguous: each run's loop writes its own memory in order.
    The table goes back to ``memory`` for the next batch.
    """
    if not runs or any(run.compiled is None for run in runs):
        return False
    longest = max(run.computable_samples for run in runs)
    size = len(runs) * 6 * longest
    spare = memory.take(size)
    for columns, run in zip(spare[:size].reshape(len(runs), 6, longest), runs, strict=True):
        if run.computable_samples < 2 or run.compiled is None:
            continue
        columns[0, 0], columns[1, 0] = run.first_angles
        reference = run.reference
        references = (reference.x, reference.y, reference.vx, reference.vy)
        kept, singular, tipped = run.compiled.integrate(
            run.arm, run.gain, reference.h, references, columns, 0, run.computable_samples - 1
        )
        run.batch_columns, run.batch_count, run.batch_singular, run.batch_tipped = columns, 1 + kept, singular, tipped
    memory.keep(spare)
    return True
