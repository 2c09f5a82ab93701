"""`twolink sweep --law`, `--damping`, `--alpha`: one law for every run, or a sweep of its parameter."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from app.headless.cli import main
from core import Arm, Reference, read_csv
from core.law import DampedLeastSquares, JacobianTranspose
from tests.app.headless.helpers import CIRCLE, REFERENCE, alone, assert_row_is, rows_of, twolink
from tests.common import ARM

# Into the origin of an equal-link arm and held there: the arm folds flat at t = 1 s, where J^-1 does not exist.
FOLDED = ["--l1", "1", "--l2", "1", "--x", "maximum(0.5*(1-t), 1e-12)", "--y", "0*t", "--tmax", "1.49", "--h", "0.01"]
FOLDED_REFERENCE = Reference.from_expression("maximum(0.5*(1-t), 1e-12)", "0*t", 0.0, 1.49, 0.01)


def test_a_sweep_through_the_folded_pose_needs_dls_to_finish(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Resolved rate stops every run with SINGULAR_CONFIGURATION_ERROR; --law dls:0.05 runs each to the end."""
    stopped, damped = tmp_path / "rr.csv", tmp_path / "dls.csv"
    assert main(["sweep", *FOLDED, "--gain", "100,150", "--out", str(stopped)]) == 3
    assert (
        "2 of 2 runs failed, the first run 1 (gain = 100.0) with SINGULAR_CONFIGURATION_ERROR"
        in capsys.readouterr().err
    )
    assert [row["status"] for row in rows_of(stopped)] == ["SINGULAR_CONFIGURATION_ERROR"] * 2
    assert main(["sweep", *FOLDED, "--gain", "100,150", "--law", "dls:0.05", "--out", str(damped)]) == 0
    assert capsys.readouterr().out.startswith("2 runs of gain: 2 ok;")
    for row, gain in zip(rows_of(damped), (100.0, 150.0), strict=True):
        assert_row_is(row, alone(Arm(1.0, 1.0), FOLDED_REFERENCE, vmax=100.0, gain=gain, law="dls:0.05"))
        assert int(row["samples"]) == 150


def test_a_damping_sweep_gives_one_row_per_value_in_its_column(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """λ = 0 is resolved rate and stops at the fold; each row is that damping's run alone."""
    summary = tmp_path / "summary.csv"
    assert main(["sweep", *FOLDED, "--gain", "150", "--damping", "0:0.1:5", "--out", str(summary)]) == 3
    out, err = capsys.readouterr()
    assert out.startswith("5 runs of damping: 1 SINGULAR_CONFIGURATION_ERROR, 4 ok;")
    assert "the first run 1 (damping = 0.0) with SINGULAR_CONFIGURATION_ERROR" in err  # λ = 0 is resolved rate
    rows = rows_of(summary)
    assert list(rows[0]) == ["run", "damping", "status", "samples", "stop_time", "max_error", "rms_error",
                             "settling_time", "final_error", "max_joint_rate"]  # fmt: skip
    values = np.linspace(0.0, 0.1, 5).tolist()
    assert [float(row["damping"]) for row in rows] == values and [row["run"] for row in rows] == list("12345")
    for row, damping in zip(rows, values, strict=True):
        run = alone(Arm(1.0, 1.0), FOLDED_REFERENCE, vmax=100.0, gain=150.0, law=DampedLeastSquares(damping))
        assert_row_is(row, run)


def test_an_alpha_sweep_runs_the_transpose_law_as_simulate_does(tmp_path: Path) -> None:
    """Its summary rows and its runs CSV are those of each run alone."""
    summary, runs = tmp_path / "summary.csv", tmp_path / "runs.csv"
    arguments = ["sweep", *CIRCLE, "--gain", "5", "--alpha", "0.5,2", "--out", str(summary), "--runs", str(runs)]
    assert main(arguments) == 0
    rows = rows_of(summary)
    assert [row["alpha"] for row in rows] == ["0.5", "2.0"]
    for row, written, alpha in zip(rows, read_csv(runs), (0.5, 2.0), strict=True):
        run = alone(ARM, REFERENCE, vmax=100.0, gain=5.0, law=JacobianTranspose(alpha))
        assert_row_is(row, run)
        assert np.array_equal(written.q1, run.q1) and np.array_equal(written.dy, run.dy)


def test_one_damping_value_is_the_law_of_a_sweep_of_the_gain(tmp_path: Path) -> None:
    summary = tmp_path / "summary.csv"
    assert main(["sweep", *FOLDED, "--gain", "10:150:3", "--damping", "0.05", "--out", str(summary)]) == 0
    rows = rows_of(summary)
    assert "damping" not in rows[0] and [float(row["gain"]) for row in rows] == [10.0, 80.0, 150.0]
    for row in rows:
        assert_row_is(row, alone(Arm(1.0, 1.0), FOLDED_REFERENCE, vmax=100.0, gain=float(row["gain"]),
                                 law="dls:0.05"))  # fmt: skip


@pytest.mark.parametrize(
    ("options", "said"),
    [
        (["--law", "transpose:20", "--damping", "0.01,0.1"], "--damping gives λ of damped least squares (it sets "
         "the law): leave out --law transpose:20"),
        (["--law", "dls:0.05", "--damping", "0.01,0.1"], "leave out --law dls:0.05"),
        (["--law", "resolved-rate", "--alpha", "1"], "--alpha gives α of the transpose law (it sets the law)"),
        (["--damping", "0.05", "--alpha", "1"], "--damping sweeps λ of damped least squares and --alpha α of the "
         "transpose law: give one"),
        (["--damping", "0.01,0.1", "--gain", "1,2", "--h", "0.001,0.002"], "sweep one or two parameters at a "
         "time: --gain, --h and --damping have several values"),
        (["--alpha", "1:2"], "'1:2' is not a list of values"),
    ],
)  # fmt: skip
def test_law_options_that_contradict_each_other_are_usage_errors(
    options: list[str], said: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["sweep", *CIRCLE, *options, "--out", str(tmp_path / "s.csv")]) == 2
    err = capsys.readouterr().err
    assert said in err and "Traceback" not in err and not (tmp_path / "s.csv").exists()


@pytest.mark.parametrize(
    ("options", "said"),
    [
        (["--law", "newton"], "twolink: ARG_ERROR: law must be one of resolved-rate, dls:λ, transpose:α"),
        (["--law", "dls:x"], "twolink: ARG_ERROR: the parameter of law 'dls' must be a number"),
        (["--damping=0.1,-1"], "twolink: ARG_ERROR: run 2 of 2: the damping λ must be at least 0 m, found -1."),
        (["--alpha", "0"], "twolink: ARG_ERROR: the transpose gain α must be greater than 0"),
    ],
)
def test_a_law_or_value_that_is_refused_is_one_arg_error_line(
    options: list[str], said: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["sweep", *CIRCLE, *options, "--out", str(tmp_path / "s.csv")]) == 3
    err = capsys.readouterr().err
    assert err.startswith(said) and err.count("\n") == 1, err
    assert not (tmp_path / "s.csv").exists()


def test_a_damping_sweep_and_its_usage_error_in_a_real_process(tmp_path: Path) -> None:
    done = twolink("sweep", *FOLDED, "--gain", "150", "--damping", "0.05,0.1", "--out", "s.csv", cwd=tmp_path)
    assert done.returncode == 0 and done.stdout.startswith("2 runs of damping: 2 ok;"), done.stderr
    assert [(row["damping"], row["samples"]) for row in rows_of(tmp_path / "s.csv")] == [
        ("0.05", "150"),
        ("0.1", "150"),
    ]
    refused = twolink("sweep", *FOLDED, "--law", "transpose:1", "--damping", "0.05", "--out", "t.csv", cwd=tmp_path)
    assert refused.returncode == 2 and "leave out --law transpose:1" in refused.stderr
    assert "Traceback" not in refused.stderr and refused.stderr.count("\n") == 2  # usage line and the error
