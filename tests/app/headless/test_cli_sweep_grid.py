"""`twolink sweep` with two varied parameters: the grid's rows in order, each against simulate, and its messages."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from app.headless.cli import main
from core import COLUMNS, Arm, Reference, read_csv
from core.law import DampedLeastSquares
from core.summary import SUMMARY_COLUMNS
from tests.app.headless.helpers import CIRCLE, alone, assert_row_is, rows_of


def test_a_gain_by_h_grid_shows_eulers_limit(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    summary, runs = tmp_path / "grid.csv", tmp_path / "runs.csv"
    arguments = ["sweep", *CIRCLE, "--gain", "100:1000:4", "--h", "0.001,0.002,0.004", "--solver", "euler",
                 "--out", str(summary), "--runs", str(runs)]  # fmt: skip
    assert main(arguments) == 3  # the cells past K h = 2 fail
    out, err = capsys.readouterr()
    assert out.startswith("12 runs of gain × h: ")
    rows = rows_of(summary)
    assert list(rows[0]) == ["run", "gain", "h", *SUMMARY_COLUMNS]
    gains, steps = np.linspace(100.0, 1000.0, 4).tolist(), [0.001, 0.002, 0.004]
    cells = [(gain, h) for gain in gains for h in steps]  # each gain with every h
    assert [(float(row["gain"]), float(row["h"])) for row in rows] == cells
    assert [row["run"] for row in rows] == [str(k) for k in range(1, 13)]
    for row, run, (gain, h) in zip(rows, read_csv(runs), cells, strict=True):
        reference = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.5, h)
        expected = alone(Arm(1.0, 0.8), reference, vmax=100.0, gain=gain, solver="euler")
        assert_row_is(row, expected)
        for name in COLUMNS:
            assert np.array_equal(getattr(run, name), getattr(expected, name)), name
        assert (row["status"] == "UNSTABLE_INTEGRATION_ERROR") == (gain * h > 2.0), (gain, h)
    first = next(k for k, (gain, h) in enumerate(cells) if gain * h > 2.0)
    assert f"the first run {first + 1} (gain = {cells[first][0]}, h = {cells[first][1]})" in err


def test_a_grid_follows_the_options_order(tmp_path: Path) -> None:
    summary = tmp_path / "grid.csv"
    # Given as --damping then --gain, the grid is still gain (first in the options' order) × damping.
    assert main(["sweep", *CIRCLE, "--damping", "0.01,0.1", "--gain", "5,10", "--out", str(summary)]) == 0
    rows = rows_of(summary)
    assert list(rows[0])[:3] == ["run", "gain", "damping"]
    cells = [(5.0, 0.01), (5.0, 0.1), (10.0, 0.01), (10.0, 0.1)]
    reference = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.5, 0.001)
    for row, (gain, damping) in zip(rows, cells, strict=True):
        assert (float(row["gain"]), float(row["damping"])) == (gain, damping)
        assert_row_is(row, alone(Arm(1.0, 0.8), reference, vmax=100.0, gain=gain, law=DampedLeastSquares(damping)))
    assert main(["sweep", *CIRCLE, "--gain", "5,10", "--elbow", "up,down", "--out", str(summary)]) == 0
    assert [(row["gain"], row["elbow"]) for row in rows_of(summary)] == [
        ("5.0", "up"), ("5.0", "down"), ("10.0", "up"), ("10.0", "down")
    ]  # fmt: skip


def test_three_varied_parameters_are_a_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    arguments = ["sweep", *CIRCLE, "--gain", "1,2", "--vmax", "1,2", "--dx0=0,0.1", "--out", str(tmp_path / "s.csv")]
    assert main(arguments) == 2
    assert "sweep one or two parameters at a time: --gain, --vmax and --dx0 have several values" in (
        capsys.readouterr().err
    )
    assert not (tmp_path / "s.csv").exists()
