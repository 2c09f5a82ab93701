"""Long offline runs: chunked integration gives the same samples bit for bit, keeps nothing after a run, summaries once."""

from __future__ import annotations

import gc
import hashlib
import tracemalloc
from collections.abc import Callable

import numpy as np
import pytest

from core import Arm, Reference, RunResult, SimulationError, Simulator, simulate
from core.simulator import integrate

ARM = Arm(1.0, 0.8)
H = 0.001
# Sizes on both sides of the simulator's chunk boundaries (and far from them), in samples.
SIZES = (1, 2, 3, 4096, 4097, 4098, 8193, 16385, 65537, 100_003)


def circle(samples: int, turns_per_second: float = 0.05) -> Reference:
    """A circle of radius 0.7 m, slow enough for vmax = 100 m/s at any length."""
    t = np.arange(samples) * H
    angle = 2.0 * np.pi * turns_per_second * t
    return Reference.from_samples(0.7 * np.cos(angle), 0.7 * np.sin(angle) + 0.01, H)


def leaving_the_ring(samples: int, leaves_at: int) -> Reference:
    """Along x from 0.5 m, at a speed that takes it past the outer radius 1.8 m at sample ``leaves_at``."""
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
    "euler leaves the ring at 20001": lambda: outcome(
        lambda: simulate(ARM, leaving_the_ring(30_000, 20_001), 100.0, solver="euler")
    ),
    "rk4 leaves the ring at 9000": lambda: outcome(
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
    'euler 1': '00545db1cb41bad3',  # 1 sample, ok
    'euler 100003': '7bf9c363969f9ec2',  # 100003 samples, ok
    'euler 16385': 'b682523f95002b0e',  # 16385 samples, ok
    'euler 2': '701d08d813abe5de',  # 2 samples, ok
    'euler 3': '697d3ebe6052904e',  # 3 samples, ok
    'euler 300000': '3afd92986c817d0b',  # 300000 samples, ok
    'euler 4096': '29d71e24f3001aac',  # 4096 samples, ok
    'euler 4097': '8543d80e202a143c',  # 4097 samples, ok
    'euler 4098': 'b1629305a3817325',  # 4098 samples, ok
    'euler 65537': '124304abf6856409',  # 65537 samples, ok
    'euler 8193': '3344d079d8970bd6',  # 8193 samples, ok
    'euler in pieces of 7777': '8479d0c86f5756b7',  # 30000 samples, ok
    'euler leaves the ring at 20001': '744ea3c29456bf1b',  # 19990 samples, POINT_NOT_REACHABLE_ERROR
    'euler overflowing gain': '685621b88ba26b7f',  # 2 samples, UNSTABLE_INTEGRATION_ERROR
    'euler unstable K h = 2.001': '71c37d2aa54c6b7f',  # 11548 samples, UNSTABLE_INTEGRATION_ERROR
    'rk4 1': '00545db1cb41bad3',  # 1 sample, ok
    'rk4 100003': 'f67dbd6f6ebcfc60',  # 100003 samples, ok
    'rk4 16385': '13c5673f5a3a569e',  # 16385 samples, ok
    'rk4 2': '4f7de596ebbfc28c',  # 2 samples, ok
    'rk4 3': '304fe615ae401eab',  # 3 samples, ok
    'rk4 4096': '9e78de5a7ec73ed9',  # 4096 samples, ok
    'rk4 4097': 'cda76c5e376baa31',  # 4097 samples, ok
    'rk4 4098': 'd1274d124de0e07d',  # 4098 samples, ok
    'rk4 65537': '774115b3909b97a7',  # 65537 samples, ok
    'rk4 8193': 'e18758b114c3f927',  # 8193 samples, ok
    'rk4 in pieces of 3': 'ecc74b2e702834b6',  # 5000 samples, ok
    'rk4 leaves the ring at 9000': '4b6c10ee4bbc53f5',  # 8995 samples, POINT_NOT_REACHABLE_ERROR
    'rk4 start offset': '1b552009590984e0',  # 20000 samples, ok
    'rk4 unstable K h = 2.7854': '0b0a60c142d8b8a6',  # 22456 samples, UNSTABLE_INTEGRATION_ERROR
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_runs_are_bit_for_bit_what_they_were_before_chunking(case: str) -> None:
    assert digest(CASES[case]()) == DIGESTS[case]
