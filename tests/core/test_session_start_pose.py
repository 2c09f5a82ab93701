"""A run started off its path saves its start, and replays bit for bit; a file without a start reads as before."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from core import FileFormatError, LiveSimulator, Reference, RunResult, SimulationError, StartPose, simulate
from core.session import (
    FORMAT_VERSION,
    RunParameters,
    RunRecord,
    RunReplay,
    Session,
    load_session,
    replay_run,
    save_session,
    session_document,
    session_from_json,
    session_to_json,
)
from tests.common import ARM, ROOT
from tests.core.helpers import assert_identical, drawn_stroke, through_file

L1, L2 = ARM.l1, ARM.l2
EXAMPLE_SESSION = ROOT / "resources" / "examples" / "example_session.json"
STARTS = {
    "offset": StartPose(offset=(0.05, -0.03)),
    "joint angles": StartPose(q=(0.4, -1.7)),
}


def offline(record: RunRecord) -> RunResult:
    """The run as core computes it for ``record`` (an error keeps its partial run)."""
    p = record.parameters
    try:
        return simulate(
            p.arm(), record.reference(), p.vmax, p.gain, p.solver, p.elbow, record.mode, **p.start_keywords()
        )
    except SimulationError as error:
        assert error.partial is not None
        return error.partial


@pytest.mark.parametrize("solver", ["rk4", "euler"])
@pytest.mark.parametrize("start", list(STARTS.values()), ids=list(STARTS))
def test_a_given_run_off_the_path_replays_bit_for_bit(tmp_path: Path, start: StartPose, solver: str) -> None:
    record = RunRecord.given(
        "0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001, solver=solver, start=start
    )
    original = offline(record)
    assert original.ok and original.error_norm[0] > 0.01
    loaded = through_file(tmp_path, record.with_summary(original))
    assert loaded.parameters.start == start
    replayed = replay_run(loaded)
    assert_identical(replayed, original)
    assert loaded.summary is not None and loaded.summary.matches(replayed)


def test_the_start_is_what_sets_a_replay_off_the_path() -> None:
    """The same record without a start replays on the path; with an offset its first error is the offset."""
    record = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001)
    on_path = replay_run(record)
    off_path = replay_run(
        RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001, start=STARTS["offset"])
    )
    assert on_path.max_error < 1e-9 and off_path.dx[0] == pytest.approx(0.05, abs=1e-12)


def test_csv_and_stroke_runs_off_the_path_replay_bit_for_bit(tmp_path: Path) -> None:
    reference = Reference.from_expression("1.2*cos(t/3)", "0.5*sin(t)", 0.0, 2.0, 0.01)
    samples = RunRecord.given_samples(
        reference.t,
        reference.x,
        reference.y,
        l1=L1,
        l2=L2,
        vmax=2.0,
        h=0.01,
        name="c.csv",
        start=STARTS["joint angles"],
    )
    times, xs, ys = drawn_stroke(seed=5)
    stroke = RunRecord.stroke(times, xs, ys, l1=L1, l2=L2, vmax=0.5, h=0.001, retime_vmax=0.5, start=STARTS["offset"])
    for record in (samples, stroke):
        original = offline(record)
        assert len(original) > 1 and original.error_norm[0] > 0.01
        assert_identical(replay_run(through_file(tmp_path, record.with_summary(original))), original)


def drive_live(start: StartPose, duration: float = 0.8) -> LiveSimulator:
    """A live run along a slow arc, frames at about 60 Hz with the clock a little ahead of the events."""
    rng = np.random.default_rng(7)
    live = LiveSimulator(ARM, 1.0, 0.001, **start.keywords())
    live.start(0.0, 1.2, 0.0)
    t = 0.0
    while t < duration:
        t += float(rng.uniform(0.005, 0.02))
        live.push(t, 1.2 * math.cos(0.8 * t), 1.2 * math.sin(0.8 * t))
        live.advance_to(t + float(rng.uniform(0.0, 0.01)))
    live.finish()
    return live


@pytest.mark.parametrize("start", list(STARTS.values()), ids=list(STARTS))
def test_a_live_run_off_the_path_replays_bit_for_bit(tmp_path: Path, start: StartPose) -> None:
    live = drive_live(start)
    original = live.result()
    record = RunRecord.from_live_simulator(live, original)
    assert record.parameters.start == start and original.ok and original.error_norm[0] > 0.01
    loaded = through_file(tmp_path, record)
    assert_identical(replay_run(loaded), original)
    # In pieces too, as the window replays a session.
    replay = RunReplay(loaded)
    while not replay.step(50):
        pass
    assert replay.result is not None
    assert_identical(replay.result, original)


@pytest.mark.parametrize(
    ("start", "code", "samples"),
    [
        (StartPose(offset=(2.0, 0.0)), "FIRST_POINT_NOT_REACHABLE_ERROR", 0),
        (StartPose(q=(0.1, 0.0)), "SINGULAR_CONFIGURATION_ERROR", 1),
    ],
)
def test_a_refused_start_replays_as_the_same_failed_run(
    tmp_path: Path, start: StartPose, code: str, samples: int
) -> None:
    record = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001, start=start)
    original = offline(record)
    assert original.status == code and len(original) == samples
    assert_identical(replay_run(through_file(tmp_path, record.with_summary(original))), original)
    live = LiveSimulator(ARM, 1.0, 0.001, **start.keywords())
    with pytest.raises(SimulationError):
        live.start(0.0, 0.6, 0.0)
    if not live.started:
        return  # a live run that never began has no cursor samples to record, off the path or not
    live_record = RunRecord.from_live_simulator(live)
    replayed = replay_run(through_file(tmp_path, live_record))
    assert replayed.status == code and len(replayed) == samples


# --------------------------------------------------------------------------- the file
def run_parameters_document(record: RunRecord) -> dict[str, object]:
    parameters = session_document(Session(runs=(record,)))["runs"][0]["parameters"]
    assert isinstance(parameters, dict)
    return parameters


def test_the_start_is_written_only_when_set() -> None:
    on_path = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001)
    assert "start" not in run_parameters_document(on_path)
    offset = RunRecord.given(
        "0.6*cos(t)", "0.6*sin(t)", 0.0, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001, start=STARTS["offset"]
    )
    assert run_parameters_document(offset)["start"] == {"offset": [0.05, -0.03]}
    joints = RunRecord.given(
        "0.6*cos(t)", "0.6*sin(t)", 0.0, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001, start=STARTS["joint angles"]
    )
    assert run_parameters_document(joints)["start"] == {"q": [0.4, -1.7]}
    assert session_document(Session(runs=(joints,)))["version"] == FORMAT_VERSION == 2


def test_a_file_without_a_start_reads_as_before() -> None:
    session = load_session(EXAMPLE_SESSION)
    assert session.runs and all(record.parameters.start is None for record in session.runs)
    assert session_to_json(session_from_json(session_to_json(session))) == session_to_json(session)
    assert '"start"' not in session_to_json(session)


def test_a_null_start_is_a_start_on_the_path() -> None:
    document = json.loads(EXAMPLE_SESSION.read_text(encoding="utf-8"))
    document["runs"][0]["parameters"]["start"] = None
    assert session_from_json(json.dumps(document)).runs[0].parameters.start is None


def test_the_start_keeps_every_digit(tmp_path: Path) -> None:
    start = StartPose(q=(math.pi / 7, -math.e / 2))
    record = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.1, l1=L1, l2=L2, vmax=1.0, h=0.001, start=start)
    assert through_file(tmp_path, record).parameters.start == start


@pytest.mark.parametrize(
    ("start", "message"),
    [
        ("offset", r'runs\[0\]\.parameters\.start must be \{"offset": \[dx0, dy0\]\} or \{"q": \[q1, q2\]\}'),
        ({"offset": [0.1]}, r"runs\[0\]\.parameters\.start\.offset must hold two numbers, found 1"),
        ({"q": [0.1, "x"]}, r"runs\[0\]\.parameters\.start\.q\[1\] must be a number"),
        ({"q": [0.1, 1e999]}, r"runs\[0\]\.parameters\.start\.q\[1\] must be a finite number"),
        ({"offset": [0.1, 0.0], "q": [0.1, 0.2]}, r"runs\[0\]\.parameters\.start must be"),
        ({"angles": [0.1, 0.2]}, r"runs\[0\]\.parameters\.start must be"),
    ],
)
def test_a_bad_start_is_a_file_format_error_naming_it(start: object, message: str) -> None:
    document = json.loads(EXAMPLE_SESSION.read_text(encoding="utf-8"))
    document["runs"][0]["parameters"]["start"] = start
    with pytest.raises(FileFormatError, match=message):
        session_from_json(json.dumps(document))


def test_run_parameters_take_only_a_start_pose() -> None:
    with pytest.raises(SimulationError, match="start must be a StartPose or null"):
        RunParameters(1.0, 0.8, 1.0, 0.001, start=(0.1, 0.2))  # type: ignore[arg-type]
    assert RunParameters.of(1.0, 0.8, 1.0, 0.001, start=STARTS["offset"]).start_keywords() == {
        "start_offset": (0.05, -0.03)
    }


def test_a_session_with_starts_saves_and_loads(tmp_path: Path) -> None:
    records = tuple(
        RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.2, l1=L1, l2=L2, vmax=1.0, h=0.001, start=start)
        for start in (None, *STARTS.values())
    )
    save_session(tmp_path / "s.json", Session(runs=records))
    assert load_session(tmp_path / "s.json").runs == records
