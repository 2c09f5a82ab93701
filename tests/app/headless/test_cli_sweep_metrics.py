"""`twolink sweep`'s summary columns for the study metrics: final |d|, the largest joint rate, settling to --tolerance."""

from __future__ import annotations

from pathlib import Path

import pytest

from app.headless.cli import main
from core import Arm
from core.summary import SUMMARY_COLUMNS
from tests.app.headless.helpers import CIRCLE, REFERENCE, alone, assert_row_is, rows_of


def test_the_summary_ends_with_the_new_metrics(tmp_path: Path) -> None:
    summary = tmp_path / "summary.csv"
    assert main(["sweep", *CIRCLE, "--gain", "2,20", "--dx0", "0.05", "--out", str(summary)]) == 0
    rows = rows_of(summary)
    assert list(rows[0]) == ["run", "gain", "status", "samples", "stop_time", "max_error", "rms_error",
                             "settling_time", "final_error", "max_joint_rate"]  # fmt: skip
    assert tuple(rows[0])[2:] == SUMMARY_COLUMNS
    for row, gain in zip(rows, (2.0, 20.0), strict=True):
        assert_row_is(row, alone(Arm(1.0, 0.8), REFERENCE, vmax=100.0, gain=gain, start_offset=(0.05, 0.0)))
    assert float(rows[1]["final_error"]) < float(rows[0]["final_error"])  # a higher gain closes the gap sooner


def test_settling_time_is_to_the_tolerance_given(tmp_path: Path) -> None:
    summary = tmp_path / "summary.csv"
    arguments = ["sweep", *CIRCLE, "--gain", "20,40", "--dx0", "0.05", "--tolerance", "1e-4", "--out", str(summary)]
    assert main(arguments) == 0
    for row, gain in zip(rows_of(summary), (20.0, 40.0), strict=True):
        run = alone(Arm(1.0, 0.8), REFERENCE, vmax=100.0, gain=gain, start_offset=(0.05, 0.0))
        assert_row_is(row, run, tolerance=1e-4)
        assert float(row["settling_time"]) > 0.0


@pytest.mark.parametrize("tolerance", ["0", "-1e-3", "nan"])
def test_a_bad_tolerance_is_refused_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], tolerance: str
) -> None:
    summary = tmp_path / "summary.csv"
    assert main(["sweep", *CIRCLE, "--gain", "1,2", f"--tolerance={tolerance}", "--out", str(summary)]) == 3
    assert "ARG_ERROR: the settling tolerance must be" in capsys.readouterr().err
    assert not summary.exists()
