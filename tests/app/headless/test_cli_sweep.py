"""`twolink sweep` end to end: the summary CSV and the runs CSV against simulate run by run, exit codes, progress."""

from __future__ import annotations

import os
import pty
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from app.headless.cli import main
from core import COLUMNS, Arm, Reference, read_csv
from tests.app.headless.helpers import CIRCLE, ENV, REFERENCE, alone, assert_row_is, rows_of, twolink


def test_a_gain_sweep_checked_against_simulate_run_by_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    summary_csv, runs_csv = tmp_path / "summary.csv", tmp_path / "runs.csv"
    code = main(["sweep", *CIRCLE, "--gain", "1:3000:7", "--solver", "euler", "--out", str(summary_csv),
                 "--runs", str(runs_csv)])  # fmt: skip
    assert code == 3  # two gains are beyond Euler's stability limit (K h > 2): those runs failed
    out, err = capsys.readouterr()
    assert out.startswith("7 runs of gain: 5 ok, 2 UNSTABLE_INTEGRATION_ERROR; max |d| ")
    assert "2 of 7 runs failed, the first run 6 (gain = 2500.1666666666665)" in err
    rows = rows_of(summary_csv)
    runs = read_csv(runs_csv)
    gains = np.linspace(1.0, 3000.0, 7)
    assert [float(row["gain"]) for row in rows] == gains.tolist() and [row["run"] for row in rows] == list("1234567")
    for row, run, gain in zip(rows, runs, gains, strict=True):
        expected = alone(Arm(1.0, 0.8), REFERENCE, vmax=100.0, gain=gain, solver="euler")
        assert_row_is(row, expected)
        assert len(run) == len(expected)
        for name in COLUMNS:
            assert np.array_equal(getattr(run, name), getattr(expected, name)), name


@pytest.mark.parametrize(
    ("option", "values", "keywords"),
    [
        ("--vmax", "0.7,1", [{"vmax": 0.7}, {"vmax": 1.0}]),
        ("--l1", "0.9:1.1:3", [{"l1": 0.9}, {"l1": 1.0}, {"l1": 1.1}]),
        ("--l2", "0.5,0.7", [{"l2": 0.5}, {"l2": 0.7}]),
        ("--elbow", "up,down", [{"elbow": "up"}, {"elbow": "down"}]),
        ("--dx0", "-0.1:0.1:3", [{"start_offset": (-0.1, 0.0)}, {"start_offset": (0.0, 0.0)}, {"start_offset": (0.1, 0.0)}]),
        ("--dy0", "0.05", [{"start_offset": (0.0, 0.05)}]),
        ("--h", "0.001,0.002", [{"h": 0.001}, {"h": 0.002}]),
    ],
)  # fmt: skip
def test_each_sweepable_parameter(tmp_path: Path, option: str, values: str, keywords: list[dict[str, object]]) -> None:
    summary_csv = tmp_path / "summary.csv"
    assert main(["sweep", *CIRCLE, option, values, "--out", str(summary_csv)]) == 0
    rows = rows_of(summary_csv)
    assert len(rows) == len(keywords)
    for row, settings in zip(rows, keywords, strict=True):
        settings = dict(settings)
        arm = Arm(float(settings.pop("l1", 1.0)), float(settings.pop("l2", 0.8)))  # type: ignore[arg-type]
        h = float(settings.pop("h", 0.001))  # type: ignore[arg-type]
        reference = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.5, h)
        assert_row_is(row, alone(arm, reference, **{"vmax": 100.0, **settings}))
    if len(keywords) > 1:
        assert option.lstrip("-") in rows[0]


def test_a_reference_file_and_rk4(tmp_path: Path) -> None:
    path = tmp_path / "ref.csv"
    path.write_text("t,x,y\n" + "".join(f"{k * 0.01!r},{0.6 + 0.001 * k!r},0.1\n" for k in range(50)))
    summary_csv = tmp_path / "summary.csv"
    assert main(["sweep", "--reference", str(path), "--gain", "5,50", "--out", str(summary_csv)]) == 0
    reference = Reference.from_csv(path)
    for row, gain in zip(rows_of(summary_csv), (5.0, 50.0), strict=True):
        assert_row_is(row, alone(Arm(1.0, 0.8), reference, vmax=100.0, gain=gain))


def test_exit_codes_and_messages_in_a_process_of_its_own(tmp_path: Path) -> None:
    done = twolink("sweep", *CIRCLE, "--gain", "1,10", "--out", "s.csv", cwd=tmp_path)
    assert done.returncode == 0 and done.stderr == ""  # piped: no progress line
    assert done.stdout.startswith("2 runs of gain: 2 ok")
    usage = twolink("sweep", *CIRCLE, "--gain", "1:100", "--out", "s.csv", cwd=tmp_path)
    assert usage.returncode == 2 and "start:stop:count" in usage.stderr and "Traceback" not in usage.stderr
    three = twolink("sweep", *CIRCLE, "--gain", "1,2", "--vmax", "1,2", "--l1=1,1.1", "--out", "s.csv", cwd=tmp_path)
    assert three.returncode == 2
    assert "one or two parameters at a time: --gain, --vmax and --l1 have several values" in three.stderr
    before = (tmp_path / "s.csv").read_bytes()
    refused = twolink("sweep", *CIRCLE, "--gain=-1,2", "--out", "s.csv", cwd=tmp_path)
    assert refused.returncode == 3 and "ARG_ERROR: run 1 of 2: gain must be greater than 0" in refused.stderr
    assert (tmp_path / "s.csv").read_bytes() == before  # a refused sweep leaves the earlier file as it was
    missing = twolink("sweep", *CIRCLE, "--gain", "1,2", cwd=tmp_path)
    assert missing.returncode == 2 and "--out" in missing.stderr
    with_file = twolink("sweep", "--reference", "r.csv", "--h", "0.001,0.002", "--out", "s.csv", cwd=tmp_path)
    assert with_file.returncode == 2 and "--h comes from the reference file" in with_file.stderr


def test_a_progress_line_on_a_terminal(tmp_path: Path) -> None:
    main_side, child_side = pty.openpty()
    done = subprocess.run(
        [sys.executable, "-m", "app", "sweep", *CIRCLE, "--gain", "1:50:40", "--out", "s.csv"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=child_side,
        timeout=120,
        env=ENV,
    )
    os.close(child_side)
    shown = b""
    while True:
        try:
            chunk = os.read(main_side, 4096)
        except OSError:  # the terminal's other end is closed: all read
            break
        if not chunk:
            break
        shown += chunk
    os.close(main_side)
    assert done.returncode == 0
    text = shown.decode()
    assert "\rtwolink sweep: 2 of 40 runs" in text and text.rstrip().endswith("40 of 40 runs")
    assert len(rows_of(tmp_path / "s.csv")) == 40
