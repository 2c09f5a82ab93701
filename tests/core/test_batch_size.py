"""simulate_batch refuses a batch whose table would pass MAX_BATCH_BYTES with ARG_ERROR, before allocating anything."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import core.batch
import core.simulator
from core import ArgError, Reference, simulate_batch
from tests.common import ARM
from tests.fuzz.strategies import fuzz_settings


@contextmanager
def nothing_allocated(bound: int | None = None) -> Iterator[pytest.MonkeyPatch]:
    """Any run's columns or batch table made inside fails the test; ``bound`` replaces MAX_BATCH_BYTES."""

    def refused(*_args: object) -> None:
        raise AssertionError("simulate_batch allocated a table it should have refused")

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(core.simulator, "_empty_block", refused)
        patch.setattr(core.batch._SPARE, "take", refused)
        if bound is not None:
            patch.setattr(core.batch, "MAX_BATCH_BYTES", bound)
        yield patch


def circle(samples: int) -> Reference:
    t = np.arange(samples) * 0.01
    return Reference.from_samples(1.0 + 0.1 * np.cos(t), 0.3 + 0.1 * np.sin(t), 0.01)


def test_64_runs_of_2_million_samples_are_refused_at_once() -> None:
    """Before anything is allocated, with the table's size and the ways to make it smaller."""
    reference = Reference.from_expression("0.7*cos(t)", "0.7*sin(t)+0.01", 0, 2000, 0.001)  # 2,000,001 samples
    with nothing_allocated(), pytest.raises(ArgError) as caught:
        simulate_batch(ARM, reference, 100.0, gain=[float(k + 1) for k in range(64)], solver="euler")
    message = caught.value.message
    assert "64 runs of up to 2,000,001 samples needs a 5.72 GiB table" in message
    assert "more than the 2 GiB simulate_batch allows" in message
    assert "fewer runs" in message and "a larger h" in message and "shorter tmax" in message


def test_run_by_run_batches_are_bounded_too() -> None:
    # Five runs go one by one through simulate's loop, each keeping its own columns: 5 x 48 x 100 = 24,000 B.
    with nothing_allocated(bound=23_999), pytest.raises(ArgError, match="5 runs of up to 100 samples"):
        simulate_batch(ARM, circle(100), 1.0, gain=[1.0, 2.0, 3.0, 4.0, 5.0])
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(core.batch, "MAX_BATCH_BYTES", 24_000)
        assert len(simulate_batch(ARM, circle(100), 1.0, gain=[1.0, 2.0, 3.0, 4.0, 5.0])) == 5


@fuzz_settings(25)
@given(
    lengths=st.lists(st.integers(2, 40), min_size=1, max_size=30),
    bound=st.integers(0, 30 * 40 * 48),
    solver=st.sampled_from(["euler", "rk4"]),
)
def test_a_batch_is_refused_exactly_when_its_table_is_too_big(lengths: list[int], bound: int, solver: str) -> None:
    references = [circle(samples) for samples in lengths]
    table = len(lengths) * max(lengths) * 48
    if table > bound:
        with nothing_allocated(bound), pytest.raises(ArgError) as caught:
            simulate_batch(ARM, references, 1.0, solver=solver)
        assert f"{len(lengths):,} runs of up to {max(lengths):,} samples" in caught.value.message
    else:
        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(core.batch, "MAX_BATCH_BYTES", bound)
            runs = simulate_batch(ARM, references, 1.0, solver=solver)
        assert [len(run) for run in runs] == lengths
