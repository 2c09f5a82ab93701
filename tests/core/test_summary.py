"""core.summary: each figure of a RunSummary against a computation of its own, sample by sample."""

from __future__ import annotations

import math

import numpy as np
import pytest

from core import ArgError, Reference, RunResult, SimulationError, simulate
from core.summary import SETTLING_FLOOR, SETTLING_SHARE, settling_time, summarize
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
