"""Benchmark of a study as the window runs it (core.study.StudyRun in steps of app.model.studies.runs_per_step runs).

1,000 gains of the window's default Given signal (Example 1, 1,101 samples, Euler) against one
``core.simulate`` run, in run-steps per second, medians taking turns in one process; then the time
of one step for a few step widths, which is what the window cannot repaint during.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.model.studies import runs_per_step  # noqa: E402
from core import simulate  # noqa: E402
from core.session import RunRecord  # noqa: E402
from core.study import Study, StudyRun, linear_values  # noqa: E402

RUNS = 1000
TURNS = 5
WIDTHS = (45, 90, 180, 360, 1000)


def timed_study(study: Study, width: int) -> float:
    """Seconds for every run of ``study`` in steps of ``width`` runs."""
    run = StudyRun(study)
    started = time.perf_counter()
    while not run.step(width):
        pass
    return time.perf_counter() - started


def main() -> None:
    base = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, l1=1, l2=0.8, vmax=1, h=0.001, solver="euler")
    study = Study(base, "gain", linear_values(1, 100, RUNS))
    record = study.record(0)
    steps = int(StudyRun(study).samples_per_run()) - 1
    width = runs_per_step(StudyRun(study).samples_per_run())
    study_times, single_times = [], []
    for _ in range(TURNS):
        started = time.perf_counter()
        simulate(record.parameters.arm(), record.reference(), 1.0, 1.0, "euler")
        single_times.append(time.perf_counter() - started)
        study_times.append(timed_study(study, width))
    study_time, single_time = statistics.median(study_times), statistics.median(single_times)
    batch_rate, single_rate = RUNS * steps / study_time, steps / single_time
    print(f"study: {RUNS:,} runs x {steps + 1:,} samples, Euler, {width} runs a step (the window's)")
    print(f"  study     {study_time * 1e3:8.1f} ms  {batch_rate / 1e6:6.2f} M run-steps/s")
    print(f"  simulate  {single_time * 1e3:8.2f} ms  {single_rate / 1e6:6.2f} M run-steps/s (one run)")
    print(f"  ratio     {batch_rate / single_rate:8.1f}x")
    for each in WIDTHS:
        total = statistics.median(timed_study(study, each) for _ in range(3))
        print(
            f"  {each:5d} runs a step: {total * 1e3:7.1f} ms for {RUNS:,} runs, {total / (RUNS / each) * 1e3:6.1f} ms a step"
        )


if __name__ == "__main__":
    main()
