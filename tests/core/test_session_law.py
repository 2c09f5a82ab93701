"""A run's control law is saved with it (only when it is not resolved rate) and replays bit for bit."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from core import FileFormatError, LiveSimulator, simulate
from core.law import DampedLeastSquares, JacobianTranspose, ResolvedRate
from core.session import RunRecord, Session, load_session, replay_run, save_session, session_document
from tests.common import ARM
from tests.core.helpers import assert_identical, drawn_stroke, through_file

PANEL = {"l1": 1.0, "l2": 0.8, "vmax": 100.0, "h": 0.001, "gain": 10.0}


def saved_parameters(record: RunRecord) -> dict[str, object]:
    return session_document(Session(runs=(record,)))["runs"][0]["parameters"]


@pytest.mark.parametrize("law", [DampedLeastSquares(0.05), JacobianTranspose(20.0)], ids=lambda law: law.spec)
def test_a_given_run_saves_its_law_and_replays_bit_for_bit(tmp_path: Path, law) -> None:
    record = RunRecord.given("0.7*cos(10*t)", "0.7*sin(10*t)+0.01", 0.0, 0.3, **PANEL, law=law.spec)
    assert record.parameters.law == law and saved_parameters(record)["law"] == law.spec
    loaded = through_file(tmp_path, record)
    original = simulate(ARM, record.reference(), 100.0, 10.0, law=law)
    replayed = replay_run(loaded)
    assert_identical(replayed, original)
    assert replayed.law == law


def test_a_damped_least_squares_stroke_replays_bit_for_bit(tmp_path: Path) -> None:
    times, xs, ys = drawn_stroke(3)
    record = RunRecord.stroke(times, xs, ys, **PANEL, law="dls:0.05")
    loaded = through_file(tmp_path, record)
    assert_identical(replay_run(loaded), replay_run(record))
    assert replay_run(loaded).law == DampedLeastSquares(0.05)


def test_a_live_run_of_another_law_replays_bit_for_bit(tmp_path: Path) -> None:
    """Recorded from its simulator, with its law."""
    live = LiveSimulator(ARM, vmax=1.0, h=0.001, law="transpose:20")
    live.start(0.0, 1.2, 0.0)
    for k in range(1, 200):
        live.push(k * 0.002, 1.2 * np.cos(0.01 * k), 1.2 * np.sin(0.01 * k))
    run = live.finish()
    record = RunRecord.from_live_simulator(live, run)
    assert record.parameters.law == JacobianTranspose(20.0)
    assert_identical(replay_run(through_file(tmp_path, record)), run)


def test_a_resolved_rate_run_is_saved_without_a_law() -> None:
    """Written as runs were before the law could be chosen."""
    record = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.1, **PANEL)
    assert record.parameters.law == ResolvedRate()
    assert "law" not in saved_parameters(record)


@pytest.mark.parametrize(
    ("law", "said"),
    [("newton", "runs[0].parameters.law is not a law: law must be one of"), (3, "runs[0].parameters.law must be text")],
)
def test_an_unreadable_law_is_a_file_format_error_naming_it(tmp_path: Path, law: object, said: str) -> None:
    """A session whose law cannot be read does not load, and the message says what is wrong with the field."""
    path = tmp_path / "s.json"
    save_session(path, Session(runs=(RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.1, **PANEL, law="dls:0.1"),)))
    document = json.loads(path.read_text())
    document["runs"][0]["parameters"]["law"] = law
    path.write_text(json.dumps(document))
    with pytest.raises(FileFormatError) as raised:
        load_session(path)
    assert said in raised.value.message


def test_a_study_runs_its_base_runs_law() -> None:
    from core.session import Study
    from core.study import StudyRun
    from core.summary import summarize

    base = RunRecord.given("0.7*cos(10*t)", "0.7*sin(10*t)+0.01", 0.0, 0.2, **PANEL, law="dls:0.05")
    gains = (5.0, 20.0)
    run = StudyRun(Study(base, "gain", gains))
    while not run.step(10):
        pass
    for gain, summary in zip(gains, run.summaries, strict=True):
        alone = simulate(ARM, base.reference(), 100.0, gain, law="dls:0.05")
        assert summary == summarize(alone)


def test_a_law_of_the_callers_own_cannot_go_into_a_record() -> None:
    from core.fields import InvalidField
    from tests.core.helpers import HalfResolvedRate

    with pytest.raises(InvalidField, match="law is a law of the caller's own"):
        RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.1, **PANEL, law=HalfResolvedRate())
