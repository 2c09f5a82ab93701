"""Sessions written by twolink 0.1 (format version 1) still open and replay, and say why a run comes out different."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from app.headless.cli import main
from core.session import CHANGES_SINCE, FORMAT_VERSION, load_session, save_session
from tests.core.helpers import VERSION_1


def test_the_fixture_is_a_version_1_file_as_twolink_0_1_wrote_it() -> None:
    document = json.loads(VERSION_1.read_text(encoding="utf-8"))
    assert document["version"] == 1 and document["generator"] == "twolink 0.1.0"
    assert FORMAT_VERSION == 2 and 1 in CHANGES_SINCE


def test_replaying_a_version_1_file_names_why_run_1_differs(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """twolink replay runs all five runs, and its one warning names MATLAB's colon."""
    assert main(["replay", str(VERSION_1)]) == 0
    captured = capsys.readouterr()
    assert len(captured.out.splitlines()) == 5
    warnings = captured.err.splitlines()
    # Run 1 is Example 1 on -0.1:0.001:1, whose samples moved to MATLAB's colon (values a few
    # ulp apart); the others (a CSV's samples, a stroke, two live runs) replay bit for bit.
    assert len(warnings) == 1, captured.err
    assert warnings[0].startswith("twolink: warning: run 1 differs from the recorded run")
    assert "saved by twolink 0.1" in warnings[0] and "MATLAB's colon" in warnings[0] and "q1 2π off" in warnings[0]
    assert "Traceback" not in captured.err


def test_a_version_1_file_is_saved_again_as_version_2(tmp_path: Path) -> None:
    session = load_session(VERSION_1)
    assert session.version == 1 and len(session.runs) == 5
    again = save_session(tmp_path / "again.json", session)
    assert json.loads(again.read_text(encoding="utf-8"))["version"] == FORMAT_VERSION
    assert load_session(again).version == FORMAT_VERSION


def test_a_version_1_files_live_runs_still_end_at_their_release() -> None:
    """Saved before the catch-up existed: no catch_up in the file, and the replay ends where the run did."""
    from dataclasses import replace

    from core.inputs import CursorInput
    from core.session import replay_run

    document = json.loads(VERSION_1.read_text(encoding="utf-8"))
    live_documents = [run for run in document["runs"] if run["mode"] == "ONLINE"]
    assert len(live_documents) == 2 and all("catch_up" not in run for run in live_documents)
    live_runs = [record for record in load_session(VERSION_1).runs if record.mode == "ONLINE"]
    for record in live_runs:
        assert not record.catch_up and isinstance(record.input, CursorInput)
        replayed = replay_run(record)
        assert record.summary is not None and record.summary.matches(replayed)
        assert replayed.t[-1] <= record.input.t[-1] + 1e-9 * record.parameters.h
        # Both ended lagging (|δ| 0.03 m and 0.12 m): caught up by today's rule they would run 0.5 s longer.
        assert replayed.error_norm[-1] > 0.01
        assert len(replay_run(replace(record, catch_up=True))) == len(replayed) + 500
