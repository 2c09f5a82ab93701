"""Benchmark of the core: the report's benchmark (euler, rk4, a plain loop, accuracy), long runs, live memory, CSV speed."""

from __future__ import annotations

import gc
import math
import platform
import statistics
import sys
import tempfile
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core import Arm, LiveSimulator, Reference, RunResult, simulate, write_csv  # noqa: E402
from core.vocabulary import FloatArray  # noqa: E402

# The report's benchmark.
TMIN, TMAX, H = 0.0, 6.0, 0.001
X_EXPR, Y_EXPR = "0.7*cos(10*t)", "0.7*sin(10*t) + 0.01"
VMAX, L1, L2, GAIN = 100.0, 1.0, 0.8, 10.0
REPEATS = 31
# A long live run: 20 s of cursor at 60 Hz, simulated at h = 1e-5 (2,000,001 samples).
LIVE_H, LIVE_SECONDS, FRAME = 1e-5, 20.0, 1.0 / 60.0
CSV_ROWS, CSV_REPEATS = 1_000_000, 3
# Long Euler runs: samples -> runs per round; LONG_ROUNDS rounds (medians of 35, 10, 5 and 5 runs).
LONG_RUNS = {10_000: 7, 100_000: 2, 1_000_000: 1, 10_000_000: 1}
LONG_ROUNDS = 5
# Traced memory: tracemalloc sees every float the loop makes, so the run is a shorter one.
MEMORY_SAMPLES = 200_000

results: list[bool] = []


Prepared = Callable[[], Callable[[], object]]
"""Makes what one timed call needs (untimed) and returns that call: a fresh input for every repeat."""


def median_seconds(function: Callable[[], object], repeats: int = REPEATS) -> float:
    return interleaved_medians([function], repeats)[0]


def interleaved_medians(functions: list[Callable[[], object]], repeats: int = REPEATS) -> list[float]:
    """Median wall time of each function, taking turns, so a busy machine slows all of them alike."""
    return prepared_medians([lambda function=function: function for function in functions], repeats)


def prepared_medians(prepared: list[Prepared], repeats: int = REPEATS) -> list[float]:
    """Like :func:`interleaved_medians`, each repeat timing a call freshly prepared (untimed) for it."""
    times: list[list[float]] = [[] for _ in prepared]
    for _ in range(repeats):
        for prepare, samples in zip(prepared, times, strict=True):
            call = prepare()
            started = time.perf_counter()
            call()
            samples.append(time.perf_counter() - started)
    return [statistics.median(samples) for samples in times]


def report(label: str, value: str, target: str, passed: bool | None = None) -> None:
    verdict = "" if passed is None else ("PASS" if passed else "MISS")
    if passed is not None:
        results.append(passed)
    print(f"  {label:<38} {value:>16}   target {target:<14} {verdict}")


def inline_euler(
    l1: float,
    l2: float,
    gain: float,
    h: float,
    q1: float,
    q2: float,
    xs: list[float],
    ys: list[float],
    vxs: list[float],
    vys: list[float],
) -> tuple[list[float], list[float]]:
    """The discrete Euler law as anyone would write it: math module, floats, two lists."""
    sin, cos = math.sin, math.cos
    q1s, q2s = [q1], [q2]
    for k in range(len(xs) - 1):
        s1, c1 = sin(q1), cos(q1)
        s12, c12 = sin(q1 + q2), cos(q1 + q2)
        # J = [[a, b], [c, d]]; the tip is (c, -a).
        b = -l2 * s12
        a = -l1 * s1 + b
        d = l2 * c12
        c = l1 * c1 + d
        det = a * d - b * c
        ux = vxs[k] - gain * (c - xs[k])
        uy = vys[k] + gain * (a + ys[k])
        q1 += h * (d * ux - b * uy) / det
        q2 += h * (a * uy - c * ux) / det
        q1s.append(q1)
        q2s.append(q2)
    return q1s, q2s


def benchmark_reference() -> Reference:
    return Reference.from_expression(X_EXPR, Y_EXPR, TMIN, TMAX, H)


def bench_offline() -> None:
    arm = Arm(L1, L2)

    def run_inline(x: FloatArray, y: FloatArray, vx: FloatArray, vy: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Arrays in, arrays out, as simulate: the loop's own conversions are timed too."""
        xs, ys = x.tolist(), y.tolist()
        q1, q2 = arm.inverse(xs[0], ys[0])
        q1s, q2s = inline_euler(L1, L2, GAIN, H, q1, q2, xs, ys, vx.tolist(), vy.tolist())
        return np.array(q1s), np.array(q2s)

    def inline_call() -> Callable[[], object]:
        fresh = benchmark_reference()
        return lambda: run_inline(fresh.x, fresh.y, fresh.vx, fresh.vy)

    def simulate_call(solver: str) -> Callable[[], object]:
        # A new Reference each repeat: nothing an earlier run left on it (a check, a cache) helps this one.
        fresh = benchmark_reference()
        return lambda: simulate(arm, fresh, VMAX, solver=solver)

    reference = benchmark_reference()
    euler_run = simulate(arm, reference, VMAX, solver="euler")
    rk4_run = simulate(arm, reference, VMAX, solver="rk4")
    inline_q1, inline_q2 = run_inline(reference.x, reference.y, reference.vx, reference.vy)
    same = (
        np.max(np.abs(np.asarray(inline_q1) - euler_run.q1)) <= 1e-12
        and np.max(np.abs(np.asarray(inline_q2) - euler_run.q2)) <= 1e-12
    )

    euler_seconds, inline_seconds, rk4_seconds = prepared_medians(
        [lambda: simulate_call("euler"), inline_call, lambda: simulate_call("rk4")]
    )
    ratio = euler_seconds / inline_seconds

    print(
        f"Offline: {len(reference)} samples, x* = ({X_EXPR}, {Y_EXPR}), vmax {VMAX:g}, l1 {L1:g}, l2 {L2:g}; "
        f"median of {REPEATS} runs, a fresh reference for each"
    )
    report("simulate(solver='euler')", f"{euler_seconds * 1e3:.2f} ms", "-")
    report("plain inline Euler loop (arrays in/out)", f"{inline_seconds * 1e3:.2f} ms", "-")
    report("simulate(solver='rk4')", f"{rk4_seconds * 1e3:.2f} ms", "< 40 ms", rk4_seconds < 0.040)
    report("ratio euler / inline", f"{ratio:.3f}", "<= 1.2", ratio <= 1.2)
    report("ratio rk4 / euler", f"{rk4_seconds / euler_seconds:.2f}", "-")
    report("inline loop == core euler (1e-12 rad)", "yes" if same else "NO", "yes", bool(same))
    report("max |dx| with rk4", f"{rk4_run.max_abs_dx:.3g} m", "<= 1e-8 m", rk4_run.max_abs_dx <= 1e-8)
    report("max |dy| with rk4", f"{float(np.max(np.abs(rk4_run.dy))):.3g} m", "-")
    report("max |dx| with euler", f"{euler_run.max_abs_dx:.3g} m", "-")


def long_reference(samples: int) -> Reference:
    """A circle of radius 0.7 m at 0.05 turns a second, ``samples`` long at h = 1 ms: slow enough for any length."""
    angle = 2.0 * np.pi * 0.05 * H * np.arange(samples)
    return Reference.from_samples(0.7 * np.cos(angle), 0.7 * np.sin(angle) + 0.01, H)


def traced_memory(samples: int) -> tuple[float, float, float]:
    """Bytes a sample of an Euler run, by tracemalloc: its peak, kept with the result dropped, kept with it.

    The reference is built before tracing starts (its five arrays, 40 B a sample, are not in the figures).
    """
    arm = Arm(L1, L2)
    simulate(arm, long_reference(1000), VMAX, solver="euler")  # first-use allocations out of the count
    reference = long_reference(samples)
    gc.collect()
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        run = simulate(arm, reference, VMAX, solver="euler")
        with_result, peak = tracemalloc.get_traced_memory()
        del run
        gc.collect()
        without = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    return (peak - before) / samples, (without - before) / samples, (with_result - before) / samples


def _resident_kib(field: str) -> int | None:
    """A field of /proc/self/status in KiB (VmRSS, VmHWM), or None where there is no such file (not Linux)."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def reset_resident_peak() -> int | None:
    """Set the process's resident peak to its current size (Linux: clear_refs 5); its current size in KiB."""
    try:
        with open("/proc/self/clear_refs", "w", encoding="ascii") as clear:
            clear.write("5")
    except OSError:
        return None
    return _resident_kib("VmRSS")


def system_seconds() -> float:
    """System CPU seconds of this process so far (0 where the platform does not say): the kernel's share."""
    if sys.platform == "win32":
        return 0.0
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_stime


def time_long_runs() -> tuple[dict[int, list[tuple[float, float, float]]], float | None]:
    """Wall, CPU and system seconds of each long run, a fresh reference each; the resident peak growth a sample."""
    arm = Arm(L1, L2)
    times: dict[int, list[tuple[float, float, float]]] = {samples: [] for samples in LONG_RUNS}
    resident_peak: float | None = None
    # Rounds over every size, so a busy spell of the machine slows all sizes alike.
    for _ in range(LONG_ROUNDS):
        for samples, per_round in LONG_RUNS.items():
            for _ in range(per_round):
                reference = long_reference(samples)
                gc.collect()
                resident = reset_resident_peak() if samples == max(LONG_RUNS) else None
                wall, cpu, system = time.perf_counter(), time.process_time(), system_seconds()
                simulate(arm, reference, VMAX, solver="euler")
                times[samples].append(
                    (time.perf_counter() - wall, time.process_time() - cpu, system_seconds() - system)
                )
                peak = _resident_kib("VmHWM")
                if resident is not None and peak is not None:
                    growth = (peak - resident) * 1024.0 / samples
                    resident_peak = growth if resident_peak is None else max(resident_peak, growth)
    return times, resident_peak


def bench_long_runs() -> None:
    """ns per Euler step from 1e4 to 1e7 samples, and memory per sample."""
    times, resident_peak = time_long_runs()
    # Medians of wall, CPU (user + system) and system time, in ns a step.
    per_step = {
        samples: [statistics.median(column) / (samples - 1) * 1e9 for column in zip(*runs, strict=True)]
        for samples, runs in times.items()
    }
    first, last = min(LONG_RUNS), max(LONG_RUNS)
    print(f"Long runs: Euler on a slow circle at h = {H:g} s, a fresh reference each run, medians in ns a step")
    print(f"  {'samples':>12} {'runs':>5} {'wall':>7} {'CPU':>7} {'system':>7} {'CPU vs ' + f'{first:,}':>14}")
    for samples, (wall, cpu, system) in per_step.items():
        ratio = cpu / per_step[first][1]
        print(f"  {samples:>12,} {len(times[samples]):>5} {wall:>7.0f} {cpu:>7.0f} {system:>7.1f} {ratio:>14.3f}")
    # CPU time: on a shared machine the wall clock also counts the time other processes had the cores,
    # which the median of many short runs dodges and a run of seconds cannot.
    cpu_ratio = per_step[last][1] / per_step[first][1]
    wall_ratio = per_step[last][0] / per_step[first][0]
    report(f"CPU ns/step at {last:,} / at {first:,}", f"{cpu_ratio:.3f}", "<= 1.15", cpu_ratio <= 1.15)
    report(f"wall ns/step at {last:,} / at {first:,}", f"{wall_ratio:.3f}", "-")
    peak, kept, with_result = traced_memory(MEMORY_SAMPLES)
    print(f"  memory by tracemalloc, one run of {MEMORY_SAMPLES:,} samples (B a sample; the reference adds 40 B):")
    report("peak, run + its reference", f"{peak + 40.0:.1f} B", "<= 120 B", peak + 40.0 <= 120.0)
    report("peak, the run alone", f"{peak:.1f} B", "-")
    report("kept with the result (its 6 columns)", f"{with_result:.1f} B", "<= 48.5 B", with_result <= 48.5)
    report("kept after it (result dropped)", f"{kept:.2f} B", "<= 0.1 B", kept <= 0.1)
    if resident_peak is not None:
        report(f"resident peak growth, {last:,} samples", f"{resident_peak:.1f} B", "-")


def cursor(t: float) -> tuple[float, float]:
    return 1.0 + 0.3 * math.cos(0.8 * t), 0.3 * math.sin(0.8 * t)


def bench_live() -> RunResult:
    live = LiveSimulator(Arm(L1, L2), vmax=1.0, h=LIVE_H)
    live.start(0.0, *cursor(0.0))
    frames = int(round(LIVE_SECONDS / FRAME))
    started = time.perf_counter()
    for k in range(1, frames + 1):
        t = k * FRAME
        live.push(t, *cursor(t))
        live.advance_to(t)
    elapsed = time.perf_counter() - started
    per_sample = live.nbytes / len(live)
    print(f"Live: {LIVE_SECONDS:g} s of cursor at 60 Hz, h = {LIVE_H:g} s, rk4")
    report("recorded samples", f"{len(live):,}", "-")
    report("simulated per wall second", f"{LIVE_SECONDS / elapsed:.1f} s/s", "-")
    report("bytes per recorded sample", f"{per_sample:.1f} B", "<= 64 B", per_sample <= 64)
    return live.finish()


def bench_csv(source: RunResult) -> None:
    rows = RunResult(*(getattr(source, name)[:CSV_ROWS] for name in ("t", "q1", "q2", "x", "y", "dx", "dy")))
    with tempfile.TemporaryDirectory() as folder:
        target = Path(folder) / "runs.csv"
        seconds = median_seconds(lambda: write_csv(target, [rows]), CSV_REPEATS)
        size = target.stat().st_size
    speed = len(rows) / seconds
    print(f"CSV: write_csv of {len(rows):,} rows of a live run, full precision, median of {CSV_REPEATS}")
    report("file size", f"{size / 1e6:.1f} MB", "-")
    report("write speed", f"{speed:,.0f} rows/s", ">= 200,000", speed >= 200_000)


def main() -> int:
    print(f"twolink core benchmark: Python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}")
    bench_offline()
    bench_long_runs()
    live_run = bench_live()
    bench_csv(live_run)
    missed = results.count(False)
    print("All targets met." if not missed else f"{missed} target(s) missed.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
