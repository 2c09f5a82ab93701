"""What several tests of the command line share: the twolink command in a subprocess, rows of its CSVs."""

from __future__ import annotations

import contextlib
import csv
import io
import math
import subprocess
import sys
from pathlib import Path

from app.headless.cli import main
from core import Arm, Reference, RunResult, SimulationError, simulate
from core.summary import SUMMARY_COLUMNS, summarize
from tests.common import ROOT

ENV = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "QT_QPA_PLATFORM": "offscreen"}


CIRCLE = ["--x", "0.6*cos(t)", "--y", "0.6*sin(t)", "--tmax", "0.5"]


REFERENCE = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.5, 0.001)


def alone(arm: Arm, reference: Reference, **keywords: object) -> RunResult:
    try:
        return simulate(arm, reference, **keywords)  # type: ignore[arg-type]
    except SimulationError as error:
        assert isinstance(error.partial, RunResult)
        return error.partial


def rows_of(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def assert_row_is(row: dict[str, str], run: RunResult, tolerance: float | None = None) -> None:
    """A summary line against simulate's run: the same status and sample count, the figures to the bit."""
    summary = summarize(run, tolerance)
    assert row["status"] == str(run.status) and int(row["samples"]) == len(run)
    for name in SUMMARY_COLUMNS[2:]:
        expected = getattr(summary, name)
        assert (math.isnan(expected) and row[name] == "nan") or float(row[name]) == expected, name


def twolink(*arguments: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """Run `python -m app ...` as a user would, in its own process."""
    return subprocess.run(
        [sys.executable, "-m", "app", *arguments], cwd=cwd, capture_output=True, text=True, timeout=120, env=ENV
    )


def twolink_in_process(*arguments: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """What :func:`twolink` returns, from the command's ``main`` called in this process, in ``cwd``.

    For the further cases of an exit code whose first case runs as a process of its own: the same exit
    code, stdout and stderr, without starting Python again for each.
    """
    out, err = io.StringIO(), io.StringIO()
    with contextlib.chdir(cwd), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(arguments))
    return subprocess.CompletedProcess(["twolink", *arguments], code, out.getvalue(), err.getvalue())
