"""Save -> load -> replay gives every run back bit for bit: given, loaded CSV, drawn stroke and live runs."""

from __future__ import annotations

import contextlib
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core import LiveSimulator, Reference, RunResult, SimulationError, simulate
from core.session import (
    CursorInput,
    RecordedOutcome,
    RunRecord,
    SamplesInput,
    Session,
    Stroke,
    load_session,
    replay_run,
    replay_session,
    save_session,
    session_from_json,
    session_to_json,
)
from tests.common import ARM
from tests.core.helpers import L1, L2, assert_identical, drawn_stroke, through_file


def offline_result(record: RunRecord) -> RunResult:
    """What the app computes for an offline record (errors keep their partial run)."""
    p = record.parameters
    try:
        return simulate(p.arm(), record.reference(), p.vmax, p.gain, p.solver, p.elbow, record.mode)
    except SimulationError as error:
        assert error.partial is not None
        return error.partial


# --------------------------------------------------------------------------- given signal
@pytest.mark.parametrize("solver", ["rk4", "euler"])
def test_given_expression_run_replays_bit_for_bit(tmp_path: Path, solver: str) -> None:
    record = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001, solver=solver)
    original = simulate(
        ARM, Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, 0.001), 1.0, solver=solver
    )
    record = record.with_summary(original)
    loaded = through_file(tmp_path, record)
    replayed = replay_run(loaded)
    assert len(replayed) == 1101 and replayed.ok
    assert_identical(replayed, original)
    assert loaded.summary is not None and loaded.summary.matches(replayed)


def test_given_run_that_failed_replays_its_partial_run(tmp_path: Path) -> None:
    # 0.6 cos(10 t) moves at up to 6 m/s: over vmax = 1, the run stops part-way.
    record = RunRecord.given("0.6*cos(10*t)", "0.6*sin(10*t)", 0.0, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001)
    original = offline_result(record)
    assert original.status == "MAX_SPEED_EXCEEDED_ERROR" and len(original) > 0
    replayed = replay_run(through_file(tmp_path, record.with_summary(original)))
    assert_identical(replayed, original)


def test_given_run_starting_out_of_reach_replays_as_empty_failed(tmp_path: Path) -> None:
    """A first point outside the reachable ring: no samples and FIRST_POINT_NOT_REACHABLE_ERROR, through a file too."""
    record = RunRecord.given("2.5 + 0*t", "0*t", 0.0, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.01)
    replayed = replay_run(through_file(tmp_path, record))
    assert len(replayed) == 0
    assert replayed.status == "FIRST_POINT_NOT_REACHABLE_ERROR" and "outside the reachable ring" in replayed.message


def test_given_run_with_a_bad_expression_replays_with_its_error() -> None:
    """An expression that does not parse replays as an empty EXPRESSION_ERROR run, not an exception."""
    record = RunRecord.given("0.6*cos(t", "0*t", 0.0, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.01)
    replayed = replay_run(record)
    assert len(replayed) == 0 and replayed.status == "EXPRESSION_ERROR"


def test_loaded_csv_run_replays_bit_for_bit(tmp_path: Path) -> None:
    # Times of the form k * 0.013 and curve values with full 17-digit mantissas: nothing rounds nicely.
    t = np.arange(400) * 0.013 + 0.1
    x = 0.9 + 0.3 * np.cos(1.7 * t)
    y = 0.2 + 0.4 * np.sin(1.3 * t)
    csv_path = tmp_path / "reference.csv"
    csv_path.write_text(
        "t,x,y\n" + "".join(f"{a!r},{b!r},{c!r}\n" for a, b, c in zip(t.tolist(), x.tolist(), y.tolist(), strict=True)),
        encoding="utf-8",
    )
    reference = Reference.from_csv(csv_path)
    original = simulate(ARM, reference, 2.0, solver="euler")
    record = RunRecord.given_samples(
        reference.t, reference.x, reference.y, h=reference.h, l1=L1, l2=L2, vmax=2.0, solver="euler", name=csv_path.name
    ).with_summary(original)
    loaded = through_file(tmp_path, record)
    rebuilt = loaded.reference()
    assert rebuilt.h == reference.h
    for name in ("t", "x", "y", "vx", "vy"):
        assert getattr(rebuilt, name).tobytes() == getattr(reference, name).tobytes()
    assert_identical(replay_run(loaded), original)


def test_loaded_reference_of_the_window_round_trips(tmp_path: Path) -> None:
    reference = Reference.from_expression("1.2*cos(t/3)", "0.5*sin(t)", 0.0, 2.0, 0.01)
    session = Session(loaded_reference=SamplesInput.from_reference(reference, "circle.csv"))
    save_session(tmp_path / "s.json", session)
    restored = load_session(tmp_path / "s.json").loaded_reference
    assert restored is not None and restored.name == "circle.csv"
    assert restored.reference().t.tobytes() == reference.t.tobytes() and restored.reference().h == reference.h


@pytest.mark.parametrize("retime_vmax", [None, 0.5])
def test_drawn_stroke_run_replays_bit_for_bit(tmp_path: Path, retime_vmax: float | None) -> None:
    times, xs, ys = drawn_stroke(seed=3)
    record = RunRecord.stroke(times, xs, ys, l1=L1, l2=L2, vmax=0.5, h=0.001, retime_vmax=retime_vmax)
    reference = Reference.from_stroke(times, xs, ys, 0.001, retime_vmax=retime_vmax)
    try:
        original = simulate(ARM, reference, 0.5, mode="OFFLINE_MANUAL")
    except SimulationError as error:
        original = error.partial
    # Without retiming the hand is faster than vmax = 0.5 m/s; retimed, the run completes.
    assert original.ok == (retime_vmax is not None)
    loaded = through_file(tmp_path, record.with_summary(original))
    replayed = replay_run(loaded)
    assert replayed.mode == "OFFLINE_MANUAL"
    assert_identical(replayed, original)
    assert loaded.summary.matches(replayed)


# --------------------------------------------------------------------------- live runs
def drive_live(
    path,
    edge: str = "stop",
    vmax: float = 1.0,
    h: float = 0.001,
    solver: str = "rk4",
    duration: float = 1.5,
    seed: int = 11,
    release: bool = False,
    stop_after: float | None = None,
) -> LiveSimulator:
    """Drive a live run as the app's frame loop does: a few mouse events per frame, then advance to the frame time.

    The frame clock runs a little ahead of the latest event, some events repeat a
    timestamp, and events keep coming for a while after an error (the app ends the run
    on its next frame). With ``release`` the cursor is let go at the end and the catch-up
    advanced frame by frame (and stopped ``stop_after`` s after the release, if given).
    """
    rng = np.random.default_rng(seed)
    simulator = LiveSimulator(ARM, vmax, h, solver=solver, edge=edge)
    simulator.start(0.0, *path(0.0))
    event_time = 0.0
    frames_after_error = 0
    while event_time < duration and frames_after_error < 2:
        for _ in range(int(rng.integers(0, 4))):
            event_time += float(rng.choice([0.0, rng.uniform(0.001, 0.012)]))
            simulator.push(event_time, *path(event_time))
        try:
            simulator.advance_to(event_time + float(rng.uniform(0.0, 0.01)))
        except SimulationError:
            frames_after_error += 1
    if release:
        simulator.release()
        frame_time = event_time
        with contextlib.suppress(SimulationError):
            while simulator.catching_up and (stop_after is None or frame_time < event_time + stop_after):
                frame_time += float(rng.uniform(0.005, 0.02))
                simulator.advance_to(frame_time)
        if stop_after is not None:
            simulator.stop()
    simulator.finish()
    return simulator


def slow_circle(t: float) -> tuple[float, float]:
    return 1.2 * math.cos(0.8 * t), 1.2 * math.sin(0.8 * t)


def outward_spiral(t: float) -> tuple[float, float]:
    radius = 1.0 + 0.8 * t  # crosses the outer circle r = 1.8 at t = 1 s
    return radius * math.cos(t), radius * math.sin(t)


def fast_jump(t: float) -> tuple[float, float]:
    return (0.6, 0.0) if t < 0.3 else (1.2, 0.5)


LIVE_CASES = {
    "inside the ring": dict(path=slow_circle),
    "euler": dict(path=slow_circle, solver="euler", h=0.0005),
    "faster than vmax (saturates)": dict(path=fast_jump, vmax=0.5),
    "leaves the ring (stop)": dict(path=outward_spiral),
    "leaves the ring (follow)": dict(path=outward_spiral, edge="follow"),
}


@pytest.mark.parametrize("case", LIVE_CASES, ids=list(LIVE_CASES))
def test_live_run_replays_bit_for_bit(tmp_path: Path, case: str) -> None:
    simulator = drive_live(**LIVE_CASES[case])
    original = simulator.result()
    record = RunRecord.from_live_simulator(simulator)
    assert record.summary.matches(original)
    loaded = through_file(tmp_path, record)
    replayed = replay_run(loaded)
    assert_identical(replayed, original)
    assert replayed.edge == LIVE_CASES[case].get("edge", "stop")
    assert loaded.summary.matches(replayed)


def flick(t: float) -> tuple[float, float]:
    """At rest at (1, 0), then up to (1, 0.6) at 6 m/s from t = 0.3 s (released at 0.42 s, far behind)."""
    return 1.0, 6.0 * min(max(t - 0.3, 0.0), 0.1)


CATCH_UP_CASES = {
    "flick released far behind (the time bound ends it)": dict(path=flick, duration=0.42),
    "flick, rest, release (caught up below the tolerance)": dict(path=flick, duration=1.3),
    "euler": dict(path=flick, duration=0.42, solver="euler", h=0.0005),
    "released outside the ring (follow)": dict(path=outward_spiral, edge="follow", duration=1.2),
    "left the ring before the release (no catch-up)": dict(path=outward_spiral),
}


@pytest.mark.parametrize("case", CATCH_UP_CASES, ids=list(CATCH_UP_CASES))
def test_a_live_run_caught_up_after_release_replays_bit_for_bit(tmp_path: Path, case: str) -> None:
    simulator = drive_live(**CATCH_UP_CASES[case], release=True)
    original = simulator.result()
    record = RunRecord.from_live_simulator(simulator)
    cursor = simulator.cursor_samples
    if original.failed:
        assert not record.catch_up and original.t[-1] < cursor[-1, 0]
    else:
        assert record.catch_up and original.t[-1] > cursor[-1, 0]  # the samples go on past the release
    document = json.loads(session_to_json(Session(runs=(record,))))
    assert document["runs"][0].get("catch_up", False) is record.catch_up
    loaded = through_file(tmp_path, record)
    replayed = replay_run(loaded)
    assert_identical(replayed, original)
    assert loaded.summary.matches(replayed)


def test_the_catch_up_ends_by_the_rule_the_cases_say() -> None:
    from core.live import CATCH_UP_TOLERANCE

    bounded = drive_live(flick, duration=0.42, release=True)
    released = float(bounded.cursor_samples[-1, 0])
    run = bounded.result()
    assert run.ok and run.t[-1] == pytest.approx(released + 0.5, abs=0.001)
    assert run.error_norm[-1] > CATCH_UP_TOLERANCE
    caught = drive_live(flick, duration=1.3, release=True).result()
    assert caught.ok and caught.error_norm[-1] < CATCH_UP_TOLERANCE <= caught.error_norm[-2]


def test_a_catch_up_cut_short_by_stop_replays_up_to_the_stop(tmp_path: Path) -> None:
    simulator = drive_live(flick, duration=0.42, release=True, stop_after=0.2)
    stopped = simulator.finish()  # what stop() made
    assert stopped.status == "stopped" and "while the arm caught up" in stopped.message
    record = RunRecord.from_live_simulator(simulator, stopped)
    assert record.catch_up and record.stopped_after == len(stopped)
    released = float(simulator.cursor_samples[-1, 0])
    assert released + 0.15 < stopped.t[-1] < released + 0.25
    loaded = through_file(tmp_path, record)
    replayed = replay_run(loaded)
    assert_identical(replayed, stopped)
    assert loaded.summary.matches(replayed)


def test_a_live_record_without_catch_up_ends_at_its_release(tmp_path: Path) -> None:
    """Every live run saved before the catch-up existed: its file has no catch_up, and it replays as it was."""
    old = drive_live(flick, duration=0.42)  # driven as before: finished at the release
    record = RunRecord.from_live_simulator(old)
    assert not record.catch_up
    document = json.loads(session_to_json(Session(runs=(record,))))
    assert "catch_up" not in document["runs"][0]
    loaded = through_file(tmp_path, record)
    replayed = replay_run(loaded)
    assert_identical(replayed, old.result())
    assert loaded.summary.matches(replayed)
    assert replayed.t[-1] <= old.cursor_samples[-1, 0] and replayed.error_norm[-1] > 0.1
    # The same cursor samples caught up today run on past the release.
    from dataclasses import replace

    today = replay_run(replace(loaded, catch_up=True, summary=None))
    assert len(today) > len(replayed) + 400
    assert today.columns()[: len(replayed)].tobytes() == replayed.columns().tobytes()


def test_live_run_out_of_the_ring_replays_point_not_reachable(tmp_path: Path) -> None:
    """A cursor leaving the ring ends the run with POINT_NOT_REACHABLE_ERROR where it crossed, and it replays so."""
    simulator = drive_live(outward_spiral)
    assert simulator.result().status == "POINT_NOT_REACHABLE_ERROR"
    replayed = replay_run(through_file(tmp_path, RunRecord.from_live_simulator(simulator)))
    assert replayed.status == "POINT_NOT_REACHABLE_ERROR" and len(replayed) > 0
    assert replayed.t[-1] < 1.05  # it stopped where the cursor crossed r = 1.8 (about t = 1 s)


def test_live_run_in_follow_mode_keeps_going_inside_the_ring(tmp_path: Path) -> None:
    simulator = drive_live(outward_spiral, edge="follow")
    replayed = replay_run(through_file(tmp_path, RunRecord.from_live_simulator(simulator)))
    assert replayed.ok and replayed.t[-1] > 1.4
    radius = np.hypot(replayed.x, replayed.y)
    assert np.all(np.isfinite(radius)) and np.all(radius < L1 + L2)
    assert replayed.max_error > 0.1  # the cursor went far outside: the error says so


def test_a_live_record_by_hand_matches_one_from_the_simulator() -> None:
    """RunRecord.live of the cursor samples, with the summary, equals RunRecord.from_live_simulator."""
    simulator = drive_live(slow_circle, duration=0.3)
    by_hand = RunRecord.live(simulator.cursor_samples, l1=L1, l2=L2, vmax=1.0, h=0.001)
    assert by_hand.with_summary(simulator.result()) == RunRecord.from_live_simulator(simulator)


def test_live_run_starting_out_of_reach_replays_as_empty_failed() -> None:
    """A first point outside the reachable ring: no samples and FIRST_POINT_NOT_REACHABLE_ERROR, still an ONLINE run."""
    record = RunRecord.live([[0.0, 0.05, 0.0], [0.1, 0.5, 0.0]], l1=L1, l2=L2, vmax=1.0, h=0.001)
    replayed = replay_run(record)
    assert len(replayed) == 0 and replayed.status == "FIRST_POINT_NOT_REACHABLE_ERROR"
    assert replayed.mode == "ONLINE"


# --------------------------------------------------------------------------- whole sessions
def full_session() -> Session:
    given_record = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001)
    times, xs, ys = drawn_stroke(seed=5, points=30)
    stroke_record = RunRecord.stroke(times, xs, ys, l1=L1, l2=L2, vmax=1.0, h=0.001, retime_vmax=1.0)
    records = [given_record, stroke_record, RunRecord.from_live_simulator(drive_live(slow_circle, duration=0.5))]
    records[0] = records[0].with_summary(offline_result(records[0]))
    records[1] = records[1].with_summary(offline_result(records[1]))
    return Session(
        parameters={
            "mode": "OFFLINE_MANUAL",
            "plot_mode": "PLOT_NO_LINKS",
            "speed": math.inf,
            "retime": True,
            "x_expr": "0.5*cos(t) + 0.1 ",
            "y_expr": "sin(t)/2  # t",
            "tmin": -0.25,
            "tmax": 3.5,
        },
        runs=tuple(records),
        pending_strokes=(Stroke(times[:5], xs[:5], ys[:5]),),
    )


def test_whole_session_round_trips_and_replays(tmp_path: Path) -> None:
    session = full_session()
    path = tmp_path / "session.json"
    save_session(path, session)
    loaded = load_session(path)
    assert loaded == session
    assert dict(loaded.parameters) == dict(session.parameters)
    assert loaded.parameters["speed"] == math.inf and loaded.parameters["retime"] is True
    for record, replayed in zip(loaded.runs, replay_session(loaded), strict=True):
        assert record.summary.matches(replayed)
    # Saving what was loaded writes the same bytes: nothing drifts from one save to the next.
    save_session(tmp_path / "again.json", loaded)
    assert (tmp_path / "again.json").read_bytes() == path.read_bytes()


def test_session_text_is_json_with_a_version() -> None:
    import json

    document = json.loads(session_to_json(full_session()))
    assert document["format"] == "twolink-session" and document["version"] == 2
    assert [run["input"]["kind"] for run in document["runs"]] == ["expression", "stroke", "cursor"]


def test_empty_session_round_trips(tmp_path: Path) -> None:
    save_session(tmp_path / "empty.json", Session())
    loaded = load_session(tmp_path / "empty.json")
    assert loaded == Session() and loaded.runs == () and loaded.parameters["l1"] == 1.0


def test_session_with_run_appends() -> None:
    record = RunRecord.given("t", "0.5+0*t", 0.5, 1.0, l1=L1, l2=L2, vmax=2.0, h=0.01)
    assert Session().with_run(record).runs == (record,)


finite_floats = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=60, deadline=None)
@given(values=st.lists(st.tuples(finite_floats, finite_floats), min_size=1, max_size=20))
def test_any_finite_float_survives_the_file_exactly(values: list[tuple[float, float]]) -> None:
    # Subnormals, -0.0, 1e308 and 17-digit mantissas: repr() in JSON must give each one back.
    x = np.array([pair[0] for pair in values])
    y = np.array([pair[1] for pair in values])
    t = np.arange(len(values)) * 0.1
    record = RunRecord.live(np.column_stack((t, x, y)), l1=L1, l2=L2, vmax=1.0, h=0.001)
    restored = session_from_json(session_to_json(Session(runs=(record,)))).runs[0].input
    assert isinstance(restored, CursorInput)
    assert restored.x.tobytes() == x.tobytes() and restored.y.tobytes() == y.tobytes()


def test_summary_of_a_run() -> None:
    run = simulate(ARM, Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, 0.001), 1.0)
    summary = RecordedOutcome.of(run)
    assert (summary.samples, summary.status, summary.message) == (1101, "ok", "")
    assert summary.duration == pytest.approx(1.1) and summary.max_error < 1e-9
    assert not summary.matches(run.with_status("POINT_NOT_REACHABLE_ERROR", "out"))


def test_as_fast_as_possible_playback_is_null_in_the_file() -> None:
    import json

    session = Session(parameters={"speed": math.inf})
    assert json.loads(session_to_json(session))["parameters"]["speed"] is None
    assert session_from_json(session_to_json(session)).parameters["speed"] == math.inf
    assert Session(parameters={"speed": None}).parameters["speed"] == math.inf


def test_offline_run_stopped_by_the_user_replays_up_to_the_stop(tmp_path: Path) -> None:
    # The app's runner ends a run early on Stop and marks it "stopped": the replay stops at the same sample.
    from core import Simulator
    from core.vocabulary import RunStatus

    record = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001)
    simulator = Simulator(ARM, record.reference(), 1.0)
    simulator.advance(437)
    stopped = simulator.result().with_status(RunStatus.STOPPED, "Stopped by the user at t = 0.337 s.")
    recorded = record.with_summary(stopped)
    assert recorded.stopped_after == 438
    loaded = through_file(tmp_path, recorded)
    replayed = replay_run(loaded)
    assert_identical(replayed, stopped)
    assert loaded.summary.matches(replayed)


def test_only_offline_runs_and_catch_ups_have_stopped_after() -> None:
    """A live record takes stopped_after only with catch_up, and a given record refuses catch_up."""
    live = RunRecord.live([[0.0, 1.0, 0.0]], l1=L1, l2=L2, vmax=1.0, h=0.001)
    with pytest.raises(SimulationError, match="stopped_after"):
        RunRecord(live.mode, live.parameters, live.input, stopped_after=5)
    assert RunRecord(live.mode, live.parameters, live.input, stopped_after=5, catch_up=True).stopped_after == 5
    given = RunRecord.given("t", "0.5+0*t", 0.5, 1.0, l1=L1, l2=L2, vmax=2.0, h=0.01)
    with pytest.raises(SimulationError, match="catch_up"):
        RunRecord(given.mode, given.parameters, given.input, catch_up=True)


def test_run_numbers_round_trip_and_older_files_still_read(tmp_path: Path) -> None:
    """Files written before runs kept their numbers have none and still open."""
    import json
    from dataclasses import replace

    record = RunRecord.given("t", "0.5+0*t", 0.5, 1.0, l1=L1, l2=L2, vmax=2.0, h=0.01)
    session = Session(runs=(replace(record, number=4), replace(record, number=9), record))
    path = save_session(tmp_path / "numbered.json", session)
    document = json.loads(path.read_text(encoding="utf-8"))
    assert [run.get("number") for run in document["runs"]] == [4, 9, None]
    assert [run.number for run in load_session(path).runs] == [4, 9, None]
    # A file written before runs kept their numbers has none: it still opens.
    for run in document["runs"]:
        run.pop("number", None)
    (tmp_path / "older.json").write_text(json.dumps(document), encoding="utf-8")
    assert [run.number for run in load_session(tmp_path / "older.json").runs] == [None, None, None]


def test_a_run_number_is_a_positive_whole_number_used_once() -> None:
    from dataclasses import replace

    record = RunRecord.given("t", "0.5+0*t", 0.5, 1.0, l1=L1, l2=L2, vmax=2.0, h=0.01)
    with pytest.raises(SimulationError, match="number must be at least 1"):
        replace(record, number=0)
    with pytest.raises(SimulationError, match="runs\\[1\\].number repeats the number 2"):
        Session(runs=(replace(record, number=2), replace(record, number=2)))
