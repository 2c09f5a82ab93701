"""The example script and data files in resources/examples work as shipped."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from core import Reference
from core.session import load_session, replay_run
from resources.examples import report_examples

EXAMPLES = Path(report_examples.__file__).resolve().parent
REPOSITORY = EXAMPLES.parents[1]


def test_report_examples_headless_runs_example_1() -> None:
    completed = subprocess.run(
        [sys.executable, "-m", "resources.examples.report_examples", "--headless"],
        capture_output=True,
        text=True,
        cwd=REPOSITORY,
        timeout=120,
    )
    assert completed.returncode == 0, completed.stderr
    assert "Example 1 (OFFLINE_GIVEN, NO_PLOT): 1 run(s): 1101 samples" in completed.stdout


def test_example_1_function_returns_the_original_shapes() -> None:
    outputs = report_examples.example_1()
    assert [len(column) for column in outputs] == [1] * 7
    assert all(column[0].shape == (1101,) for column in outputs)


def test_example_reference_csv_loads() -> None:
    reference = Reference.from_csv(EXAMPLES / "circle_reference.csv")
    assert len(reference) == 101 and reference.h == pytest.approx(0.02)


def test_example_session_loads_and_replays_like_its_records() -> None:
    session = load_session(EXAMPLES / "example_session.json")
    assert [record.mode for record in session.runs] == [
        "OFFLINE_GIVEN",
        "OFFLINE_GIVEN",
        "OFFLINE_MANUAL",
        "ONLINE",
        "ONLINE",
    ]
    loaded = session.loaded_reference
    csv_reference = Reference.from_csv(EXAMPLES / "circle_reference.csv")
    assert loaded is not None and np.array_equal(loaded.t, csv_reference.t) and loaded.h == csv_reference.h
    for record in session.runs:
        replayed = replay_run(record)
        # Close rather than exact: the shipped file must survive harmless changes to the core's arithmetic.
        assert (len(replayed), replayed.status) == (record.summary.samples, record.summary.status)
        assert replayed.max_error == pytest.approx(record.summary.max_error, rel=1e-6, abs=1e-12)
