"""Benchmark of core.simulate_batch: B = 1,000 runs of the report's benchmark at once against one run of core.simulate."""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core import Arm, Reference, simulate, simulate_batch  # noqa: E402
from core.batch import release_spare_memory  # noqa: E402

# The report's benchmark (as bench_core.py), 6,001 samples; the batch sweeps the gain over stable values.
TMIN, TMAX, H = 0.0, 6.0, 0.001
X_EXPR, Y_EXPR = "0.7*cos(10*t)", "0.7*sin(10*t) + 0.01"
VMAX, L1, L2, GAIN = 100.0, 1.0, 0.8, 10.0
BATCH = 1000
GAINS = np.linspace(5.0, 50.0, BATCH)
# Turns: one batch, then SINGLES single runs; each timed alone, fresh references, medians over the turns.
TURNS = {"euler": 11, "rk4": 5}
SINGLES = 3
TARGETS = {"euler": 10.0, "rk4": 5.0}

results: list[bool] = []


def fresh_reference() -> Reference:
    # Fresh for every timed call: simulate's list cache on a reference is never warm from an earlier repeat.
    return Reference.from_expression(X_EXPR, Y_EXPR, TMIN, TMAX, H)


def timed(function: Callable[..., object], *arguments: object) -> float:
    started = time.perf_counter()
    function(*arguments)
    return time.perf_counter() - started


def medians(solver: str, arm: Arm) -> tuple[float, float, float]:
    """Median seconds of one simulate run and of one simulate_batch of BATCH runs, taking turns; and the first batch.

    The first batch of a turn sequence gets fresh memory (released before it); later ones reuse the
    last batch's table, as a sweep's slices do (see core.batch._SpareTable).
    """
    singles: list[float] = []
    batches: list[float] = []
    release_spare_memory()
    for _ in range(TURNS[solver]):
        batches.append(timed(simulate_batch, arm, fresh_reference(), VMAX, GAINS, solver))
        for _ in range(SINGLES):
            singles.append(timed(simulate, arm, fresh_reference(), VMAX, GAIN, solver))
    return statistics.median(singles), statistics.median(batches), batches[0]


def same_as_simulate(solver: str, arm: Arm) -> bool:
    """A sample of the batch's runs against simulate one by one: Euler to the bit, RK4 within 1e-12."""
    reference = fresh_reference()
    runs = simulate_batch(arm, reference, VMAX, GAINS, solver)
    for k in (0, 1, BATCH // 2, BATCH - 1):
        single = simulate(arm, reference, VMAX, float(GAINS[k]), solver)
        if solver == "euler" and not runs[k].same_as(single):
            return False
        if solver == "rk4" and not np.max(np.abs(runs[k].columns() - single.columns())) <= 1e-12:
            return False
    return all(run.ok for run in runs)


def report(label: str, value: str, target: str, passed: bool | None = None) -> None:
    verdict = "" if passed is None else ("PASS" if passed else "MISS")
    if passed is not None:
        results.append(passed)
    print(f"  {label:<38} {value:>16}   target {target:<14} {verdict}")


def main() -> int:
    arm = Arm(L1, L2)
    samples = len(fresh_reference())
    steps = samples - 1
    print(
        f"Batch: {BATCH:,} runs of {samples:,} samples (x* = ({X_EXPR}, {Y_EXPR}), gains {GAINS[0]:g} to "
        f"{GAINS[-1]:g}) in one simulate_batch, against one simulate run; medians, taking turns"
    )
    for solver in ("euler", "rk4"):
        single, batch, first = medians(solver, arm)
        single_rate = steps / single
        batch_rate = BATCH * steps / batch
        ratio = batch_rate / single_rate
        report(f"simulate(solver='{solver}'), one run", f"{single * 1e3:.2f} ms", "-")
        report(f"simulate_batch, {BATCH:,} runs", f"{batch * 1e3:.0f} ms", "-")
        report("  the first, in fresh memory", f"{first * 1e3:.0f} ms", "-")
        report("  single run-steps/s", f"{single_rate / 1e6:.2f} M/s", "-")
        report("  batch run-steps/s", f"{batch_rate / 1e6:.2f} M/s", "-")
        target = TARGETS[solver]
        report(f"  {solver} batch / single", f"{ratio:.1f}x", f">= {target:g}x", ratio >= target)
        report("  runs equal to simulate's", "yes" if same_as_simulate(solver, arm) else "NO", "yes", None)
    missed = results.count(False)
    print("All targets met." if not missed else f"{missed} target(s) missed.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
