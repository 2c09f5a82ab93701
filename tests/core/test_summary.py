"""core.summary: each figure of a RunSummary against a computation of its own, sample by sample (or the law's)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from core import ArgError, Reference, RunResult, SimulationError, simulate
from core.summary import (
    SETTLING_FLOOR,
    SETTLING_SHARE,
    SUMMARY_COLUMNS,
    RunSummary,
    same_summary,
    settling_time,
    summarize,
)
from core.vocabulary import RunStatus
from tests.common import ARM

REFERENCE = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 1.0, 0.001)


def by_hand(run: RunResult) -> tuple[float, float, float]:
    """max |d|, RMS |d| and the settling time, with plain Python loops over the samples."""
    errors = [math.hypot(dx, dy) for dx, dy in zip(run.dx.tolist(), run.dy.tolist(), strict=True)]
    band = max(SETTLING_SHARE * errors[0], SETTLING_FLOOR)
    settled = math.nan
    for k in range(len(errors)):
        if all(error < band for error in errors[k:]):
            settled = float(run.t[k] - run.t[0])
            break
    return max(errors), math.sqrt(sum(error * error for error in errors) / len(errors)), settled


@pytest.mark.parametrize(
    "keywords",
    [
        {"start_offset": (0.05, 0.0)},
        {"start_offset": (0.0, -0.1), "gain": 5.0},
        {"start_offset": (0.02, 0.02), "solver": "euler", "gain": 50.0},
    ],
)
def test_figures_against_a_computation_of_their_own(keywords: dict[str, object]) -> None:
    run = simulate(ARM, REFERENCE, 1.0, **keywords)  # type: ignore[arg-type]
    summary = summarize(run)
    largest, rms, settled = by_hand(run)
    assert summary.status == "ok" and summary.samples == 1001 and summary.stop_time == 1.0
    assert summary.max_error == largest
    assert summary.rms_error == pytest.approx(rms, rel=1e-12)
    assert summary.settling_time == settled
    assert 0.0 < settled < 1.0
    # δ dies out as e^(-K t): the 2 % band is reached near ln(50) / K.
    gain = float(keywords.get("gain", 10.0))  # type: ignore[arg-type]
    assert settled == pytest.approx(math.log(50.0) / gain, abs=0.02 + 2.0 / gain * 0.05)


def test_on_path_runs_settle_at_once_and_lagging_ones_never() -> None:
    assert summarize(simulate(ARM, REFERENCE, 1.0)).settling_time == 0.0
    lagging = summarize(simulate(ARM, REFERENCE, 1.0, gain=1.0, solver="euler"))  # Euler lags by ~1e-4 m at K = 1
    assert lagging.max_error > SETTLING_FLOOR and math.isnan(lagging.settling_time)


def test_a_failed_run_keeps_its_status_and_is_not_settled() -> None:
    leaving = Reference.from_samples(np.linspace(1.0, 1.9, 500), np.zeros(500), h=0.001)
    with pytest.raises(SimulationError) as caught:
        simulate(ARM, leaving, 100.0)
    partial = caught.value.partial
    summary = summarize(partial)
    assert summary.status == "POINT_NOT_REACHABLE_ERROR" and summary.samples == len(partial)
    assert summary.stop_time == float(partial.t[-1]) and math.isnan(summary.settling_time)
    empty = summarize(RunResult.empty(status="FIRST_POINT_NOT_REACHABLE_ERROR"))
    assert empty.samples == 0 and all(math.isnan(value) for value in (empty.stop_time, empty.max_error))


def test_settling_time_edges() -> None:
    t = np.arange(5.0)
    assert settling_time(t, np.array([1.0, 0.5, 0.01, 0.001, 0.0])) == 2.0  # band 0.02: below it from t = 2 on
    assert settling_time(t, np.array([1.0, 0.001, 0.5, 0.001, 0.001])) == 3.0  # leaving the band resets it
    assert math.isnan(settling_time(t, np.array([1.0, 0.0, 0.0, 0.0, 0.5])))
    assert math.isnan(settling_time(t[:0], t[:0]))


def test_summary_rows_and_bad_input() -> None:
    row = summarize(simulate(ARM, REFERENCE, 1.0)).row()
    assert row[:3] == ["ok", "1001", "1.0"] and float(row[3]) < 1e-9
    with pytest.raises(ArgError, match="summarize needs a run"):
        summarize("run")  # type: ignore[arg-type]


def final_and_fastest_by_hand(run: RunResult) -> tuple[float, float]:
    """|δ| of the last sample and the largest |Δq / Δt| of either joint, with plain Python over the samples."""
    t, q1, q2 = run.t.tolist(), run.q1.tolist(), run.q2.tolist()
    fastest = max(abs((q[k] - q[k - 1]) / (t[k] - t[k - 1])) for q in (q1, q2) for k in range(1, len(t)))
    return math.hypot(float(run.dx[-1]), float(run.dy[-1])), fastest


def settled_by_hand(run: RunResult, tolerance: float) -> float:
    errors = [math.hypot(dx, dy) for dx, dy in zip(run.dx.tolist(), run.dy.tolist(), strict=True)]
    for k in range(len(errors)):
        if all(error < tolerance for error in errors[k:]):
            return float(run.t[k] - run.t[0])
    return math.nan


@pytest.mark.parametrize(
    "keywords",
    [
        {"start_offset": (0.05, 0.0)},
        {"start_offset": (0.0, -0.1), "gain": 5.0, "law": "dls:0.05"},
        {"start_offset": (0.02, 0.02), "solver": "euler", "gain": 50.0},
    ],
)
def test_final_error_and_joint_rate_against_their_own_sums(keywords: dict[str, object]) -> None:
    run = simulate(ARM, REFERENCE, 1.0, **keywords)  # type: ignore[arg-type]
    summary = summarize(run)
    final, fastest = final_and_fastest_by_hand(run)
    assert summary.final_error == final and 0.0 < final < summary.max_error
    assert summary.max_joint_rate == pytest.approx(fastest, rel=1e-12)
    assert summary.metric("final_error") == final and summary.metric("max_joint_rate") == summary.max_joint_rate


def test_an_euler_runs_largest_joint_rate_is_the_laws() -> None:
    """Euler steps q by h·q̇ of the law: the largest backward difference is the largest q̇ core.law gives."""
    from core.law import ResolvedRate

    run = simulate(ARM, REFERENCE, 1.0, gain=20.0, solver="euler", start_offset=(0.1, 0.0))
    points = np.column_stack([REFERENCE.x, REFERENCE.y])
    velocities = np.diff(points, axis=0) / REFERENCE.h
    law = ResolvedRate()
    fastest = max(
        float(np.max(np.abs(law.rate(ARM, np.array([run.q1[j], run.q2[j]]), points[j], velocities[j], 20.0))))
        for j in range(len(run) - 1)
    )
    assert summarize(run).max_joint_rate == pytest.approx(fastest, rel=1e-9)


@pytest.mark.parametrize("tolerance", [1e-2, 1e-3, 1e-5])
def test_settling_to_a_tolerance_against_its_own_sum(tolerance: float) -> None:
    run = simulate(ARM, REFERENCE, 1.0, gain=10.0, start_offset=(0.05, 0.0))
    settled = summarize(run, tolerance).settling_time
    assert settled == settled_by_hand(run, tolerance)
    # δ dies out as 0.05 e^(-K t): below the tolerance from ln(0.05 / tolerance) / K on.
    assert settled == pytest.approx(math.log(0.05 / tolerance) / 10.0, abs=0.01)


def test_a_tolerance_is_a_positive_length() -> None:
    with pytest.raises(ArgError, match="the settling tolerance must be greater than 0"):
        summarize(simulate(ARM, REFERENCE, 1.0), 0.0)
    with pytest.raises(ArgError, match="the settling tolerance must be a finite number"):
        summarize(simulate(ARM, REFERENCE, 1.0), math.nan)
    single = Reference.from_samples(np.array([0.6]), np.array([0.0]), h=0.001)
    line = summarize(simulate(ARM, single, 1.0))
    assert line.samples == 1 and math.isnan(line.max_joint_rate) and line.final_error == line.max_error
    empty = summarize(RunResult.empty(status="FIRST_POINT_NOT_REACHABLE_ERROR"))
    assert math.isnan(empty.final_error) and math.isnan(empty.max_joint_rate)
    with pytest.raises(ArgError, match="metric is one of max_error"):
        line.metric("samples")


def test_rows_end_with_the_new_figures() -> None:
    row = summarize(simulate(ARM, REFERENCE, 1.0, start_offset=(0.01, 0.0))).row()
    assert len(row) == len(SUMMARY_COLUMNS) == 8 and SUMMARY_COLUMNS[-2:] == ("final_error", "max_joint_rate")
    older = RunSummary(RunStatus.OK, 3, 1.0, 0.1, 0.05, 0.2)
    assert older.row()[-2:] == ["", ""] and older.final_error is None
    assert same_summary(older, replace(older, final_error=0.01))  # a figure one of them lacks is not compared
    assert not same_summary(replace(older, final_error=0.02), replace(older, final_error=0.01))
