"""`twolink simulate` end to end: exit codes 0, 2 and 3, the summary line, and the CSV it writes (partial runs too)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from app.__main__ import main as app_main
from app.headless.cli import main
from core import COLUMNS, Arm, Reference, __version__, read_csv, simulate
from tests.app.headless.helpers import twolink, twolink_in_process

EXAMPLE_1 = [
    "--x",
    "0.6*cos(t)",
    "--y",
    "0.6*sin(t)",
    "--tmin",
    "-0.1",
    "--tmax",
    "1",
    "--h",
    "0.001",
    "--vmax",
    "1",
    "--l1",
    "1",
    "--l2",
    "0.8",
]


def test_success_exit_0_and_the_csv_matches_the_api(tmp_path: Path) -> None:
    out = tmp_path / "example1.csv"
    done = twolink("simulate", *EXAMPLE_1, "--out", str(out), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
    summary = done.stdout.strip().splitlines()
    assert len(summary) == 1 and summary[0].startswith("1101 samples, max |dx| ")
    assert "status ok" in summary[0] and summary[0].endswith(" ms")
    (run,) = read_csv(out)
    reference = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1, 0.001)
    expected = simulate(Arm(1.0, 0.8), reference, vmax=1.0)
    for name in COLUMNS:
        np.testing.assert_array_equal(getattr(run, name), getattr(expected, name), err_msg=name)


def test_reference_file_input(tmp_path: Path) -> None:
    reference = tmp_path / "ref.csv"
    t = np.arange(101) * 0.01
    lines = ["t,x,y"] + [f"{ti!r},{1.0 + 0.1 * ti!r},{0.2 * ti!r}" for ti in t.tolist()]
    reference.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out = tmp_path / "out.csv"
    assert (
        main(["simulate", "--reference", str(reference), "--solver", "euler", "--elbow", "down", "--out", str(out)])
        == 0
    )
    (run,) = read_csv(out)
    assert len(run) == 101 and run.q2[0] > 0


@pytest.mark.parametrize(
    "arguments",
    [
        ["simulate"],
        ["simulate", "--x", "t", "--y", "t"],  # no --tmax
        ["simulate", "--x", "t", "--y", "t", "--tmax", "1", "--reference", "ref.csv"],
        ["simulate", "--x", "t", "--y", "t", "--tmax", "soon"],
        ["simulate", "--x", "t", "--y", "t", "--tmax", "1", "--solver", "midpoint"],
        ["simulate", "--bogus"],
    ],
)
def test_bad_usage_exit_2(arguments: list[str], tmp_path: Path) -> None:
    done = twolink(*arguments, cwd=tmp_path)
    assert done.returncode == 2
    assert "usage:" in done.stderr
    assert list(tmp_path.iterdir()) == []


def test_bad_usage_returns_2_in_process(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "--x", "t", "--y", "t"]) == 2
    assert main(["simulate", "--x", "t", "--y", "t", "--tmax", "1", "--reference", "r.csv"]) == 2
    assert "--reference" in capsys.readouterr().err


def test_simulation_error_exit_3_writes_the_partial_run(tmp_path: Path) -> None:
    out = tmp_path / "partial.csv"
    done = twolink(
        "simulate",
        "--x",
        "1.205 + t",
        "--y",
        "0*t",
        "--tmax",
        "1",
        "--h",
        "0.01",
        "--vmax",
        "10",
        "--out",
        str(out),
        cwd=tmp_path,
    )
    assert done.returncode == 3
    assert done.stderr.startswith("twolink: POINT_NOT_REACHABLE_ERROR: Point (1.805, 0.000) at t = 0.6 s")
    assert "60 samples" in done.stdout and "status POINT_NOT_REACHABLE_ERROR" in done.stdout
    (run,) = read_csv(out)
    assert len(run) == 60 and run.t[-1] == pytest.approx(0.59)
    assert np.all(np.isfinite(run.columns()))


@pytest.mark.parametrize(
    "arguments, code",
    [
        (["--x", "2.1 + 0*t", "--y", "0*t", "--tmax", "1"], "FIRST_POINT_NOT_REACHABLE_ERROR"),
        (["--x", "1 + 0.5*t**2", "--y", "0*t", "--tmax", "1", "--vmax", "0.5"], "MAX_SPEED_EXCEEDED_ERROR"),
        (["--x", "__import__('os').system('touch pwned')", "--y", "t", "--tmax", "1"], "EXPRESSION_ERROR"),
        (["--x", "log(t)", "--y", "t", "--tmax", "1"], "INFINITE_SIGNAL_ERROR"),
        (["--x", "t", "--y", "t", "--tmax", "1", "--h", "0"], "ARG_ERROR"),
        (["--x", "t", "--y", "t", "--tmax", "1", "--l1", "-1"], "ARG_ERROR"),
        (["--reference", "missing.csv"], "FILE_ERROR"),
        (["--x", "1 + 0*t", "--y", "0*t", "--tmax", "1", "--out", "no/such/folder/out.csv"], "FILE_ERROR"),
    ],
)
def test_error_codes_exit_3(arguments: list[str], code: str, tmp_path: Path) -> None:
    # Exit 3 as a process of its own: test_simulation_error_exit_3_writes_the_partial_run and the next test.
    done = twolink_in_process("simulate", *arguments, cwd=tmp_path)
    assert done.returncode == 3, done.stderr
    assert done.stderr.startswith(f"twolink: {code}: ")
    assert not (tmp_path / "pwned").exists()


def test_reference_file_format_error_names_the_line(tmp_path: Path) -> None:
    (tmp_path / "ref.csv").write_text("t,x,y\n0,1,0\n0.1,1,zero\n", encoding="utf-8")
    done = twolink("simulate", "--reference", "ref.csv", cwd=tmp_path)
    assert done.returncode == 3
    assert "FILE_FORMAT_ERROR" in done.stderr and "line 3" in done.stderr


def test_negative_numbers_in_e_notation_are_numbers_not_options(tmp_path: Path) -> None:
    """``--tmin -1e-3`` used to be "expected one argument" while ``--tmin -0.001`` worked."""
    out = tmp_path / "run.csv"
    arguments = ["--x", "1 + 0.1*t", "--y", "0*t", "--tmax", "0.1", "--h", "1e-3", "--out", str(out)]
    assert main(["simulate", *arguments, "--tmin", "-1e-3"]) == 0
    (run,) = read_csv(out)
    assert run.t[0] == -0.001 and len(run) == 102
    assert main(["simulate", *arguments, "--tmin=-1E-3"]) == 0
    assert main(["simulate", *arguments, "--tmin", "-.5e-1"]) == 0
    assert read_csv(out)[0].t[0] == -0.05


@pytest.mark.parametrize(
    "arguments, code",
    [
        (["--x", "t", "--y", "t", "--tmax", "1", "--h", "1e-320"], "ARG_ERROR"),  # was OverflowError
        # A 400-digit literal is inf as a float, like 1e400: the signal is not finite (was OverflowError).
        (["--x", "1" * 400, "--y", "0.5", "--tmax", "1"], "INFINITE_SIGNAL_ERROR"),
        (["--x", "1 + 0*t", "--y", "0*t", "--tmax", "1e300"], "ARG_ERROR"),  # 1e303 samples
        (["--x", "1 + 0*t", "--y", "0*t", "--tmax", "1", "--l1", "1e200", "--l2", "1e200"], "ARG_ERROR"),
        (["--x", "1 + 0*t", "--y", "0*t", "--tmax", "1", "--out", "bad\x00name.csv"], "FILE_ERROR"),
    ],
)
def test_absurd_options_are_one_line_with_a_code_no_traceback(
    arguments: list[str], code: str, capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", *arguments]) == 3
    err = capsys.readouterr().err
    assert err.startswith(f"twolink: {code}: ") and err.count("\n") == 1, err
    assert len(err) < 400 and "Traceback" not in err


def test_a_bug_is_one_line_asking_for_a_report_not_a_traceback(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import app.headless.cli

    def broken(*_: object) -> int:
        raise KeyError("oops")

    monkeypatch.setattr(app.headless.cli, "_run_simulate", broken)
    assert main(["simulate", "--x", "t", "--y", "t", "--tmax", "1"]) == app.headless.cli.EXIT_INTERNAL_ERROR
    err = capsys.readouterr().err
    assert err == "twolink: INTERNAL_ERROR: KeyError: 'oops'. Please report this.\n"


FOLDED = ["--l1", "1", "--l2", "1", "--x", "maximum(0.5*(1-t), 1e-12)", "--y", "0*t", "--tmax", "1.49", "--h", "0.01"]


def test_law_dls_runs_through_the_pose_where_resolved_rate_stops(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Resolved rate exits 3 with SINGULAR_CONFIGURATION_ERROR; --law dls:0.05 runs all 150 samples."""
    # Into the origin of an equal-link arm and held there: the arm folds flat, where J^-1 does not exist.
    assert main(["simulate", *FOLDED, "--gain", "150", "--out", str(tmp_path / "rr.csv")]) == 3
    assert "SINGULAR_CONFIGURATION_ERROR" in capsys.readouterr().err
    assert main(["simulate", *FOLDED, "--gain", "150", "--law", "dls:0.05", "--out", str(tmp_path / "dls.csv")]) == 0
    assert "150 samples" in capsys.readouterr().out
    (stopped,), (damped,) = read_csv(tmp_path / "rr.csv"), read_csv(tmp_path / "dls.csv")
    assert len(stopped) == 101 and len(damped) == 150


@pytest.mark.parametrize(
    ("law", "said"),
    [
        ("newton", "law must be one of resolved-rate, dls:λ, transpose:α"),
        ("dls:-1", "the damping λ must be at least 0"),
    ],
)
def test_a_law_option_that_cannot_be_read_is_arg_error_exit_3(law: str, said: str, tmp_path: Path) -> None:
    done = twolink_in_process("simulate", *EXAMPLE_1, "--law", law, cwd=tmp_path)
    assert (
        done.returncode == 3
        and done.stderr.startswith(f"twolink: ARG_ERROR: {said}")
        and "Traceback" not in done.stderr
    )


@pytest.mark.parametrize(("kernel", "said"), [("python", "kernels: Python (TWOLINK_KERNEL=python)"), ("", "kernels: ")])
def test_version_says_which_kernels_run_the_laws(kernel, said, capsys, monkeypatch) -> None:
    monkeypatch.setenv("TWOLINK_KERNEL", kernel)
    assert app_main(["--version"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"twolink {__version__}" and lines[1].startswith(said)
    if kernel == "" and importlib.util.find_spec("numba") is not None:
        assert lines[1].startswith("kernels: compiled (numba ")


def test_version_with_an_unknown_kernel_exits_3_saying_why(capsys, monkeypatch) -> None:
    monkeypatch.setenv("TWOLINK_KERNEL", "fast")
    assert app_main(["--version"]) == 3
    assert "twolink: ARG_ERROR: TWOLINK_KERNEL must be 'python' or 'compiled'" in capsys.readouterr().err
