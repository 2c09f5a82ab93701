"""`twolink replay session.json --out results.csv`: headless, exact, with the CLI's exit codes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from app.headless.cli import main
from core import COLUMNS, LiveSimulator, Reference, read_csv, read_numbered_csv, simulate
from core.session import RunRecord, Session, save_session
from tests.common import ARM, ROOT

REPOSITORY = ROOT


def example_1_record() -> RunRecord:
    record = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, l1=1.0, l2=0.8, vmax=1.0, h=0.001)
    return record.with_summary(simulate(ARM, record.reference(), 1.0))


def live_record() -> RunRecord:
    simulator = LiveSimulator(ARM, vmax=1.0, h=0.001)
    simulator.start(0.0, 1.0, 0.2)
    for frame in range(1, 31):
        simulator.push(frame / 60, 1.0 + frame * 0.005, 0.2)
        simulator.advance_to(frame / 60)
    simulator.finish()
    return RunRecord.from_live_simulator(simulator)


@pytest.fixture
def session_file(tmp_path: Path) -> Path:
    path = tmp_path / "session.json"
    save_session(path, Session(runs=(example_1_record(), live_record())))
    return path


def test_replay_writes_a_csv_identical_to_core_simulate(session_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "results.csv"
    completed = subprocess.run(
        [sys.executable, "-m", "app", "replay", str(session_file), "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=REPOSITORY,
        timeout=120,
    )
    assert completed.returncode == 0, completed.stderr
    lines = completed.stdout.splitlines()
    assert len(lines) == 2
    assert lines[0].startswith("run 1: OFFLINE_GIVEN, 1101 samples") and "status ok" in lines[0]
    assert lines[1].startswith("run 2: ONLINE")
    assert completed.stderr == ""  # no "differs from the recorded run" warning
    given_run, live_run = read_csv(out)
    expected = simulate(ARM, Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, 0.001), 1.0)
    for name in COLUMNS:
        assert np.array_equal(getattr(given_run, name), getattr(expected, name)), name
    assert len(live_run) == live_record().summary.samples


def test_replay_imports_no_qt(session_file: Path, tmp_path: Path) -> None:
    script = (
        "import sys\n"
        "from app.headless.cli import main\n"
        f"code = main(['replay', {str(session_file)!r}, '--out', {str(tmp_path / 'r.csv')!r}])\n"
        "qt = sorted(m for m in sys.modules if m.split('.')[0] in ('PySide6', 'pyqtgraph', 'shiboken6'))\n"
        "print(code, qt)\n"
    )
    completed = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, cwd=REPOSITORY, timeout=120
    )
    assert completed.stdout.strip().splitlines()[-1] == "0 []", completed.stderr


def test_replay_of_a_corrupt_session_exits_3_with_the_code(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "twolink-session", "version": 1, "runs": [', encoding="utf-8")
    out = tmp_path / "results.csv"
    assert main(["replay", str(broken), "--out", str(out)]) == 3
    assert "FILE_FORMAT_ERROR" in capsys.readouterr().err
    assert not out.exists()


def test_replay_of_a_missing_session_exits_3(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["replay", str(tmp_path / "nowhere.json")]) == 3
    assert "FILE_ERROR" in capsys.readouterr().err


def test_replay_into_a_missing_folder_exits_3(
    session_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    assert main(["replay", str(session_file), "--out", str(tmp_path / "no" / "results.csv")]) == 3
    assert "FILE_ERROR" in capsys.readouterr().err


def test_replay_without_a_session_is_a_usage_error(capsys: pytest.CaptureFixture) -> None:
    assert main(["replay"]) == 2
    assert "usage" in capsys.readouterr().err


def test_replay_says_when_a_run_no_longer_matches_its_record(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    record = example_1_record()
    tampered = record.with_summary(simulate(ARM, record.reference(), 1.0).with_status("MAX_SPEED_EXCEEDED_ERROR", "x"))
    path = tmp_path / "s.json"
    save_session(path, Session(runs=(tampered,)))
    assert main(["replay", str(path)]) == 0
    assert "run 1 differs from the recorded run" in capsys.readouterr().err


def test_replay_of_an_empty_session(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    path = tmp_path / "empty.json"
    save_session(path, Session())
    out = tmp_path / "results.csv"
    assert main(["replay", str(path), "--out", str(out)]) == 0
    assert "no runs" in capsys.readouterr().out
    assert out.read_text(encoding="utf-8").splitlines() == ["run,t,q1,q2,x,y,dx,dy"]


def test_simulate_subcommand_still_works(tmp_path: Path) -> None:
    out = tmp_path / "sim.csv"
    code = main(
        [
            "simulate",
            "--x",
            "0.6*cos(t)",
            "--y",
            "0.6*sin(t)",
            "--tmin",
            "-0.1",
            "--tmax",
            "1",
            "--vmax",
            "1",
            "--out",
            str(out),
        ]
    )
    assert code == 0 and len(read_csv(out)[0]) == 1101


def test_replay_keeps_the_run_numbers_the_window_gave(tmp_path: Path) -> None:
    from dataclasses import replace

    path = tmp_path / "numbered.json"
    save_session(path, Session(runs=(replace(example_1_record(), number=5), replace(live_record(), number=7))))
    out = tmp_path / "results.csv"
    assert main(["replay", str(path), "--out", str(out)]) == 0
    assert [number for number, _ in read_numbered_csv(out)] == [5, 7]


@pytest.mark.parametrize(
    ("edit", "phrase"),
    [
        (lambda document: document["parameters"].update(speed=10**400), "speed"),  # was OverflowError
        (lambda document: document["parameters"].update(l1=1e200, l2=1e200), "l1"),  # was OverflowError
        (lambda document: document["parameters"].update(l1=1e-170, l2=1e-170), "l1"),  # was ZeroDivisionError
        (lambda document: document["runs"][0]["summary"].update(max_error=10**400), "max_error"),
        (lambda document: document["runs"][0]["parameters"].update(h="0.001"), "h"),
        (lambda document: document["runs"][0]["input"].update(tmax=None), "tmax"),
    ],
)
def test_replay_of_absurd_values_is_one_line_naming_the_field(
    edit, phrase: str, session_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    import json

    document = json.loads(session_file.read_text(encoding="utf-8"))
    edit(document)
    session_file.write_text(json.dumps(document), encoding="utf-8")
    assert main(["replay", str(session_file), "--out", str(tmp_path / "out.csv")]) == 3
    err = capsys.readouterr().err
    assert err.startswith("twolink: FILE_FORMAT_ERROR: ") and err.count("\n") == 1, err
    assert phrase in err and len(err) < 500 and "Traceback" not in err
    assert not (tmp_path / "out.csv").exists()


def test_a_study_value_beyond_the_floats_is_a_file_format_error(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """twolink replay exits 3 with one line naming the value, not an OverflowError."""
    import json

    from core.session import session_document
    from core.study import Study, StudyRecord

    base = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0, 0.1, l1=1.0, l2=0.8, vmax=1.0, h=0.01)
    document = session_document(Session(studies=(StudyRecord(Study(base, "gain", (1.0,))),)))
    document["studies"][0]["values"] = [10**400]  # Python's json reads it as an int: was OverflowError, exit 4
    path = tmp_path / "study.json"
    path.write_text(json.dumps(document), encoding="utf-8")
    assert main(["replay", str(path), "--out", str(tmp_path / "out.csv")]) == 3
    err = capsys.readouterr().err
    assert err.startswith("twolink: FILE_FORMAT_ERROR: ") and "values[0] is too large to be a number" in err, err
    assert err.count("\n") == 1 and len(err) < 500
