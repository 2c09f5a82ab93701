"""`twolink simulate --start-offset DX DY` and `--start-q Q1 Q2`: the run the API makes, negative numbers included."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from app.headless.cli import main
from core import COLUMNS, Reference, RunResult, read_csv, simulate
from tests.common import ARM

LINE = ["--x", "0.6+0.1*t", "--y", "0.5-0.2*t", "--tmax", "1", "--h", "0.001"]


def expected(**start: tuple[float, float]) -> RunResult:
    """The run the API makes for :data:`LINE` with the CLI's defaults."""
    reference = Reference.from_expression("0.6+0.1*t", "0.5-0.2*t", 0.0, 1.0, 0.001)
    return simulate(ARM, reference, vmax=100.0, **start)


@pytest.mark.parametrize(
    ("options", "start"),
    [
        (["--start-offset", "-5e-2", "0.03"], {"start_offset": (-0.05, 0.03)}),
        (["--start-offset", "0.02", "-1e-2"], {"start_offset": (0.02, -0.01)}),
        (["--start-q", "0.3", "-1.7"], {"start_q": (0.3, -1.7)}),
        (["--start-q", "-2e-1", "-1.7", "--gain", "10"], {"start_q": (-0.2, -1.7)}),
    ],
)
def test_the_start_options_make_the_api_run(
    options: list[str], start: dict[str, tuple[float, float]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run.csv"
    assert main(["simulate", *LINE, *options, "--out", str(out)]) == 0, capsys.readouterr().err
    assert "1001 samples" in capsys.readouterr().out
    (run,) = read_csv(out)
    wanted = expected(**start)
    for name in COLUMNS:
        np.testing.assert_array_equal(getattr(run, name), getattr(wanted, name), err_msg=name)
    assert math.hypot(run.dx[0], run.dy[0]) > 0.009


def test_without_a_start_option_the_run_is_on_the_path(tmp_path: Path) -> None:
    out = tmp_path / "run.csv"
    assert main(["simulate", *LINE, "--out", str(out)]) == 0
    (run,) = read_csv(out)
    assert run.max_error < 1e-9


def test_both_start_options_are_bad_usage(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", *LINE, "--start-offset", "0.01", "0", "--start-q", "0.1", "-1"]) == 2
    assert "not allowed with argument" in capsys.readouterr().err


def test_a_start_option_needs_two_numbers(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", *LINE, "--start-offset", "0.01"]) == 2
    assert "expected 2 arguments" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--start-offset", "nan", "0"], "ARG_ERROR: start_offset dx0 must be a finite number, found nan."),
        (["--start-q", "0.1", "inf"], "ARG_ERROR: start_q q2 must be a finite number, found inf."),
        (["--start-offset", "2", "0"], "FIRST_POINT_NOT_REACHABLE_ERROR: The start point (2.6, 0.5)"),
        (["--start-q", "0.1", "0"], "SINGULAR_CONFIGURATION_ERROR: The start pose, joint angles"),
    ],
)
def test_a_refused_start_exits_3_with_its_code(
    options: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["simulate", *LINE, *options]) == 3
    err = capsys.readouterr().err
    assert err.startswith(f"twolink: {message}") and "Traceback" not in err
