"""`twolink sweep` holds the references of one slice at a time, never the whole sweep's: memory bounded by the slice."""

from __future__ import annotations

import tracemalloc
import weakref
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

import app.headless.cli
import app.headless.sweep
from app.headless.cli import main
from core import Reference
from tests.fuzz.strategies import fuzz_settings

CIRCLE = ["--x", "0.6*cos(t)", "--y", "0.6*sin(t)+0.6", "--solver", "euler"]


@contextmanager
def counted_references() -> Iterator[list[int]]:
    """While inside, each reference a formula makes is counted: the list gets how many are alive at each new one."""
    alive: weakref.WeakSet[Reference] = weakref.WeakSet()
    counts: list[int] = []
    made = Reference.from_expression.__func__  # type: ignore[attr-defined]

    def counting(cls: type[Reference], *args: object) -> Reference:
        reference = made(cls, *args)
        alive.add(reference)
        counts.append(len(alive))
        return reference

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(Reference, "from_expression", classmethod(counting))
        yield counts


def sweep(folder: Path, steps: str, tmax: str, slice_bytes: int) -> bytes:
    """The summary CSV of a sweep of h over ``steps`` in slices of ``slice_bytes``."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(app.headless.sweep, "SLICE_BYTES", slice_bytes)
        out = folder / "summary.csv"
        assert main(["sweep", *CIRCLE, "--tmax", tmax, "--h", steps, "--out", str(out)]) == 0
    return out.read_bytes()


def test_a_sweep_of_40_steps_holds_the_references_of_one_slice(tmp_path: Path) -> None:
    # 0.5 s at h = 0.001 to 0.01: 501 to 51 samples; 100 kB slices hold one run at first (136 B a run and sample).
    with counted_references() as counts:
        sweep(tmp_path, "0.001:0.01:40", "0.5", 100_000)
    assert len(counts) == 40  # each once: the first, made to check the formulas, serves its slice too
    # The slice's references, the first one (kept for the whole sweep) and the one being made.
    assert max(counts) <= longest_slice("0.001:0.01:40", "0.5", 100_000) + 2 < 20


def longest_slice(steps: str, tmax: str, slice_bytes: int) -> int:
    """How many runs the longest slice of that sweep has."""
    parser = app.headless.cli.build_parser()
    args = parser.parse_args(["sweep", *CIRCLE, "--tmax", tmax, "--h", steps, "--out", "unused.csv"])
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(app.headless.sweep, "SLICE_BYTES", slice_bytes)
        return max(len(part) for part in app.headless.sweep._slices(app.headless.sweep._plan(args, parser), False))


def test_memory_of_a_sweep_of_h_is_bounded_by_its_slice(tmp_path: Path) -> None:
    # 100 steps of 0.0001 to 0.001 s over 0.4 s: 4 MB of references in all, slices of 400 kB.
    slice_bytes = 400_000
    tracemalloc.start()
    try:
        sweep(tmp_path, "1e-4:1e-3:100", "0.4", slice_bytes)
        _now, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    # The slice's 400 kB and the simulate loop's lists of floats; before, all the references at once (5.7 MB).
    assert peak < 2_000_000, f"{peak / 1e6:.1f} MB"


@fuzz_settings(15)
@given(
    steps=st.lists(st.sampled_from([0.001, 0.002, 0.0025, 0.005, 0.01]), min_size=2, max_size=8),
    slice_bytes=st.integers(1, 200_000),
)
def test_any_slicing_gives_the_same_summary_holding_one_slice(
    tmp_path_factory: pytest.TempPathFactory, steps: list[float], slice_bytes: int
) -> None:
    folder = tmp_path_factory.mktemp("sweep")
    listed = ",".join(repr(h) for h in steps)
    whole = sweep(folder, listed, "0.2", 10**12)
    with counted_references() as counts:
        sliced = sweep(folder, listed, "0.2", slice_bytes)
    assert sliced == whole
    assert max(counts) <= longest_slice(listed, "0.2", slice_bytes) + 2
