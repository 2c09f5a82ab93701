"""Fuzz simulate_batch: for any small batch of valid runs, each run is simulate's, to the bit with Euler."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import core.batch as batch_module
from core import COLUMNS, RunResult, SimulationError, simulate, simulate_batch
from tests.fuzz.strategies import arms, elbows, fuzz_settings, gains, references, solvers, speeds

FUZZ = fuzz_settings(25)


@pytest.fixture(autouse=True, scope="module")
def stepped_together() -> Iterator[None]:
    # The fuzzing is of the vectorised loop: batches of any size step together here (simulate_batch otherwise runs
    # small ones one by one). Module-scoped (hypothesis reruns a test's body, not its function-scoped fixtures).
    shipped = batch_module.STEPPED_TOGETHER_FROM
    batch_module.STEPPED_TOGETHER_FROM = dict.fromkeys(shipped, 1)
    yield
    batch_module.STEPPED_TOGETHER_FROM = shipped


# Gains up to far beyond both solvers' stability limits at these steps (K h up to 50): runs that diverge too.
wild_gains = st.one_of(gains, st.floats(50.0, 1e4))
offsets = st.one_of(st.none(), st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3)))


@st.composite
def runs(draw: st.DrawFn) -> dict[str, Any]:
    arm = draw(arms)
    return {
        "arm": arm,
        "reference": draw(references(arm)),
        "vmax": draw(speeds),
        "gain": draw(wild_gains),
        "elbow": draw(elbows),
        "offset": draw(offsets),
    }


def alone(run: dict[str, Any], solver: str) -> RunResult:
    try:
        return simulate(
            run["arm"], run["reference"], run["vmax"], run["gain"], solver, run["elbow"], start_offset=run["offset"]
        )
    except SimulationError as error:
        assert isinstance(error.partial, RunResult)
        return error.partial


@FUZZ
@given(st.lists(runs(), min_size=1, max_size=6), solvers)
def test_each_run_of_a_batch_is_simulates(batch: list[dict[str, Any]], solver: str) -> None:
    results = simulate_batch(
        [run["arm"] for run in batch],
        [run["reference"] for run in batch],
        [run["vmax"] for run in batch],
        [run["gain"] for run in batch],
        solver,
        [run["elbow"] for run in batch],
        [run["offset"] for run in batch],
    )
    for run, result in zip(batch, results, strict=True):
        expected = alone(run, solver)
        assert (result.status, result.message, len(result)) == (expected.status, expected.message, len(expected))
        for name in COLUMNS:
            mine, theirs = getattr(result, name), getattr(expected, name)
            if solver == "euler":
                assert np.array_equal(mine, theirs), name
            else:
                assert np.all(np.abs(mine - theirs) <= 1e-12), name
        assert np.isfinite(result.columns()).all()
