"""Fuzz the CSV readers with mangled files: the example reference CSV for Reference.from_csv, a results CSV for read_csv."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given

from core import Arm, Reference, read_csv, read_numbered_csv, simulate, write_csv
from tests.common import ROOT
from tests.fuzz.contract import assert_finite_reference, assert_finite_run, outcome, refused
from tests.fuzz.mangling import mangled_csv
from tests.fuzz.strategies import fuzz_settings

REFERENCE_CSV = ROOT / "resources" / "examples" / "circle_reference.csv"
FUZZ = fuzz_settings(60)
_names = itertools.count()


def results_csv_bytes() -> bytes:
    """A valid results CSV: two short runs numbered 3 and 7, as the window writes them."""
    arm = Arm(1.0, 0.8)
    runs = [
        simulate(arm, Reference.from_samples([1.0, 1.01, 1.02, 1.03], [0.0, 0.01, 0.02, 0.03], 0.01), vmax=5.0),
        simulate(arm, Reference.from_samples([0.9, 0.9, 0.91], [0.3, 0.31, 0.31], 0.02), vmax=5.0, solver="euler"),
    ]
    from tempfile import TemporaryDirectory

    with TemporaryDirectory() as folder:
        return write_csv(Path(folder) / "runs.csv", runs, [3, 7]).read_bytes()


RESULTS_CSV = results_csv_bytes()


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("mangled-csv")


def test_the_originals_read(folder: Path) -> None:
    assert_finite_reference(Reference.from_csv(REFERENCE_CSV))
    path = folder / "results.csv"
    path.write_bytes(RESULTS_CSV)
    assert [number for number, _ in read_numbered_csv(path)] == [3, 7]


@FUZZ
@given(mangled_csv(REFERENCE_CSV.read_bytes()))
def test_mangled_reference_csv(folder: Path, data: bytes) -> None:
    path = folder / f"reference-{next(_names)}.csv"
    path.write_bytes(data)
    reference = outcome(Reference.from_csv, path)
    if refused(reference):
        assert reference.code == "FILE_FORMAT_ERROR", reference.error
        return
    assert_finite_reference(reference)
    # What reads must also run: the example path, at whatever step the file now has (checked and refused if absurd).
    run = outcome(simulate, Arm(1.0, 0.8), reference, 5.0) if len(reference) <= 5000 else None
    if run is not None and not refused(run):
        assert_finite_run(run, increasing=True)


@FUZZ
@given(mangled_csv(RESULTS_CSV))
def test_mangled_results_csv(folder: Path, data: bytes) -> None:
    path = folder / f"results-{next(_names)}.csv"
    path.write_bytes(data)
    numbered = outcome(read_numbered_csv, path)
    plain = outcome(read_csv, path)
    if refused(numbered):
        assert numbered.code == "FILE_FORMAT_ERROR", numbered.error
        assert refused(plain) and plain.code == numbered.code
        return
    assert not refused(plain) and len(plain) == len(numbered)
    for number, run in numbered:
        assert isinstance(number, int)
        assert_finite_run(run)
    for (_, run), same in zip(numbered, plain, strict=True):
        np.testing.assert_array_equal(run.columns(), same.columns())
