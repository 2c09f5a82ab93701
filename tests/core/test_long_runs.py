"""Long offline runs: chunked integration gives the same samples bit for bit, keeps nothing after a run, summaries once."""

from __future__ import annotations

import gc
import hashlib
import tracemalloc
from collections.abc import Callable

import numpy as np
import pytest

import core.simulator as simulator_module
from core import Reference, RunResult, SimulationError, Simulator, simulate
from core.simulator import CHUNK_STEPS, integrate
from tests.common import ARM

H = 0.001
# Sizes on both sides of the simulator's chunk boundaries (and far from them), in samples.
SIZES = (1, 2, 3, 4096, 4097, 4098, 8192, 8193, 8194, 16384, 16385, 16386, 65537, 100_003)


def circle(samples: int, turns_per_second: float = 0.05) -> Reference:
    """A circle of radius 0.7 m, slow enough for vmax = 100 m/s at any length."""
    t = np.arange(samples) * H
    angle = 2.0 * np.pi * turns_per_second * t
    return Reference.from_samples(0.7 * np.cos(angle), 0.7 * np.sin(angle) + 0.01, H)


def leaving_the_ring(samples: int, leaves_at: int) -> Reference:
    """Along x from 0.5 m at y = 0.05 m, reaching x = 1.8 m at sample ``leaves_at`` (the ring's edge a little before)."""
    x = 0.5 + 1.3 * np.arange(samples) / (leaves_at - 0.5)
    return Reference.from_samples(x, np.full(samples, 0.05), H)


def digest(run: RunResult) -> str:
    """The run's samples, length and status in 16 hex digits: equal digests are equal runs, bit for bit."""
    hasher = hashlib.sha256(run.columns().tobytes())
    hasher.update(f"{len(run)} {run.status}".encode())
    return hasher.hexdigest()[:16]


def outcome(run: Callable[[], RunResult]) -> RunResult:
    """The run, or the partial run its error carries."""
    try:
        return run()
    except SimulationError as error:
        assert error.partial is not None
        return error.partial


# The runs whose digests, made by the code before chunked integration (commit 8a2eaa9), are in DIGESTS.
CASES: dict[str, Callable[[], RunResult]] = {
    **{f"euler {n}": (lambda n=n: simulate(ARM, circle(n), 100.0, solver="euler")) for n in SIZES},
    **{f"rk4 {n}": (lambda n=n: simulate(ARM, circle(n), 100.0, solver="rk4")) for n in SIZES},
    "euler 300000": lambda: simulate(ARM, circle(300_000, 2.0), 100.0, solver="euler"),
    "euler leaves the ring near 20001": lambda: outcome(
        lambda: simulate(ARM, leaving_the_ring(30_000, 20_001), 100.0, solver="euler")
    ),
    "rk4 leaves the ring near 9000": lambda: outcome(
        lambda: simulate(ARM, leaving_the_ring(12_000, 9_000), 100.0, solver="rk4")
    ),
    # Just beyond the stability limits: the runs diverge after more than a chunk of steps.
    "euler unstable K h = 2.001": lambda: outcome(lambda: simulate(ARM, circle(50_000), 100.0, 2001.0, "euler")),
    "rk4 unstable K h = 2.7854": lambda: outcome(lambda: simulate(ARM, circle(50_000), 100.0, 2785.4, "rk4")),
    "euler overflowing gain": lambda: outcome(lambda: simulate(ARM, circle(20_000), 100.0, 1e308, "euler")),
    "rk4 start offset": lambda: simulate(ARM, circle(20_000), 100.0, solver="rk4", start_offset=(0.01, -0.02)),
}


def in_pieces(solver: str, samples: int, piece: int) -> RunResult:
    """A run advanced ``piece`` samples at a time, as the window's animation does."""
    simulator = Simulator(ARM, circle(samples), 100.0, solver=solver)
    while not simulator.finished:
        simulator.advance(piece)
    return simulator.result()


CASES["euler in pieces of 7777"] = lambda: in_pieces("euler", 30_000, 7777)
CASES["rk4 in pieces of 3"] = lambda: in_pieces("rk4", 5_000, 3)
DIGESTS = {
    "euler 16384": "c470bc887aa9865d",  # 16384 samples, ok
    "euler 16386": "ee82995a5cbedfc4",  # 16386 samples, ok
    "euler 8192": "6eb4f3aac8c02938",  # 8192 samples, ok
    "euler 8194": "4a3dbb977ee0fef6",  # 8194 samples, ok
    "rk4 16384": "ad6c69f4f4affc30",  # 16384 samples, ok
    "rk4 16386": "fe4df0857a95a89e",  # 16386 samples, ok
    "rk4 8192": "eed67b75643544a8",  # 8192 samples, ok
    "rk4 8194": "302eecd77dcd08e3",  # 8194 samples, ok
    "euler 1": "00545db1cb41bad3",  # 1 sample, ok
    "euler 100003": "7bf9c363969f9ec2",  # 100003 samples, ok
    "euler 16385": "b682523f95002b0e",  # 16385 samples, ok
    "euler 2": "701d08d813abe5de",  # 2 samples, ok
    "euler 3": "697d3ebe6052904e",  # 3 samples, ok
    "euler 300000": "3afd92986c817d0b",  # 300000 samples, ok
    "euler 4096": "29d71e24f3001aac",  # 4096 samples, ok
    "euler 4097": "8543d80e202a143c",  # 4097 samples, ok
    "euler 4098": "b1629305a3817325",  # 4098 samples, ok
    "euler 65537": "124304abf6856409",  # 65537 samples, ok
    "euler 8193": "3344d079d8970bd6",  # 8193 samples, ok
    "euler in pieces of 7777": "8479d0c86f5756b7",  # 30000 samples, ok
    "euler leaves the ring near 20001": "744ea3c29456bf1b",  # 19990 samples, POINT_NOT_REACHABLE_ERROR
    "euler overflowing gain": "685621b88ba26b7f",  # 2 samples, UNSTABLE_INTEGRATION_ERROR
    "euler unstable K h = 2.001": "71c37d2aa54c6b7f",  # 11548 samples, UNSTABLE_INTEGRATION_ERROR
    "rk4 1": "00545db1cb41bad3",  # 1 sample, ok
    "rk4 100003": "f67dbd6f6ebcfc60",  # 100003 samples, ok
    "rk4 16385": "13c5673f5a3a569e",  # 16385 samples, ok
    "rk4 2": "4f7de596ebbfc28c",  # 2 samples, ok
    "rk4 3": "304fe615ae401eab",  # 3 samples, ok
    "rk4 4096": "9e78de5a7ec73ed9",  # 4096 samples, ok
    "rk4 4097": "cda76c5e376baa31",  # 4097 samples, ok
    "rk4 4098": "d1274d124de0e07d",  # 4098 samples, ok
    "rk4 65537": "774115b3909b97a7",  # 65537 samples, ok
    "rk4 8193": "e18758b114c3f927",  # 8193 samples, ok
    "rk4 in pieces of 3": "ecc74b2e702834b6",  # 5000 samples, ok
    "rk4 leaves the ring near 9000": "4b6c10ee4bbc53f5",  # 8995 samples, POINT_NOT_REACHABLE_ERROR
    "rk4 start offset": "1b552009590984e0",  # 20000 samples, ok
    "rk4 unstable K h = 2.7854": "0b0a60c142d8b8a6",  # 22456 samples, UNSTABLE_INTEGRATION_ERROR
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_runs_are_bit_for_bit_what_they_were_before_chunking(case: str) -> None:
    assert digest(CASES[case]()) == DIGESTS[case]


def test_runs_are_bit_for_bit_the_loop_over_the_whole_run() -> None:
    """Against :func:`integrate` over the whole reference in one go (the loop as it ran before chunks)."""
    reference = circle(3 * CHUNK_STEPS + 5, 1.0)
    for solver in ("euler", "rk4"):
        run = simulate(ARM, reference, 100.0, solver=solver)
        q1, q2, singular = integrate(
            solver, ARM, 10.0, H, *ARM.inverse(float(reference.x[0]), float(reference.y[0])), *lists(reference)
        )
        assert not singular and run.ok
        assert np.array_equal(run.q1[1:], q1) and np.array_equal(run.q2[1:], q2)


def lists(reference: Reference) -> tuple[list[float], list[float], list[float], list[float]]:
    return reference.x.tolist(), reference.y.tolist(), reference.vx.tolist(), reference.vy.tolist()


def traced(make: Callable[[], object]) -> tuple[object, int, int]:
    """What ``make`` returns, the peak bytes allocated while it ran, and the bytes still allocated after it."""
    gc.collect()
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        made = make()
        after, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return made, peak - before, after - before


def test_a_long_run_peaks_under_120_bytes_a_sample(monkeypatch: pytest.MonkeyPatch) -> None:
    """Its reference's arrays counted in; the code before chunks took 273 B a sample more."""
    # Smaller chunks, so a run short enough to trace (tracemalloc sees every float) is long beside them.
    monkeypatch.setattr(simulator_module, "CHUNK_STEPS", 512)
    simulate(ARM, circle(1000), 100.0, solver="euler")  # first-use allocations (imports, caches) out of the count
    samples = 20_000  # 39 chunks: what a chunk holds weighs under 1 B a sample
    reference = circle(samples)
    held = sum(column.nbytes for column in (reference.t, reference.x, reference.y, reference.vx, reference.vy))
    run, peak, _ = traced(lambda: simulate(ARM, reference, 100.0, solver="euler"))
    assert isinstance(run, RunResult) and run.ok and len(run) == samples
    # The reference's five arrays (40 B a sample), the run's six (48 B) and a chunk of floats; the
    # code before chunks made the whole reference and the new angles lists of floats, 273 B a sample more.
    assert (held + peak) / samples <= 120


def test_nothing_of_a_run_stays_allocated_once_it_is_dropped() -> None:
    simulate(ARM, circle(1000), 100.0, solver="euler")
    reference = circle(20_000)
    _, _, kept = traced(lambda: len(simulate(ARM, reference, 100.0, solver="euler")))
    # Before, the reference kept its samples as lists for the next run: 128 B a sample, 2.6 MB here. What numpy
    # keeps of its own differs by version (10.6 kB with numpy 1.25): the bound sits 40x under the regression.
    assert kept < 64_000
    assert not any(isinstance(value, list) for value in vars(reference).values())


def test_a_run_that_ends_early_keeps_only_its_own_samples() -> None:
    reference = leaving_the_ring(200_000, 1_001)
    with pytest.raises(SimulationError) as caught:
        simulate(ARM, reference, 100.0, solver="euler")
    partial = caught.value.partial
    assert partial is not None and len(partial) == 1000
    # Its columns are its own 1,000 samples, not views of arrays made for 200,000.
    for name in ("t", "q1", "dy"):
        column = getattr(partial, name)
        assert (column.base if column.base is not None else column).nbytes <= 8 * 1000 * 6


def test_summaries_are_computed_once_and_survive_with_status(monkeypatch: pytest.MonkeyPatch) -> None:
    run = simulate(ARM, circle(10_000), 100.0, solver="euler")
    first = (run.max_error, run.max_abs_dx, run.max_abs_dy)
    assert first[0] > 0.0 and first[1] > 0.0 and first[2] > 0.0

    def no_pass_over_the_samples(*_: object, **__: object) -> None:
        raise AssertionError("a summary went over the samples again")

    # Every summary is a numpy max over the samples: none may run again, on the run or on a copy of it.
    monkeypatch.setattr(np, "max", no_pass_over_the_samples)
    stopped = run.with_status("stopped", "Stopped by the user.")
    assert (run.max_error, run.max_abs_dx, run.max_abs_dy) == first
    assert (stopped.max_error, stopped.max_abs_dx, stopped.max_abs_dy) == first
    assert stopped.status == "stopped" and run.status == "ok"
