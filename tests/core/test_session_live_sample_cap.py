"""A live run ended by the sample cap replays as it ran: the refused sample is recorded, the same status and samples."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from core import LiveSimulator, RunResult, SimulationError
from core.checks import MAX_RUN_SAMPLES
from core.session import RunRecord, RunReplay, Session, replay_run, session_from_json, session_to_json
from tests.common import ARM
from tests.fuzz.strategies import fuzz_settings


def capped_run(
    h: float, pushes: list[tuple[float, float, float]], advances: list[float], beyond: float
) -> LiveSimulator:
    """A live run of ``pushes`` (advanced to each of ``advances`` after the push before it), then a push ``beyond`` the cap."""
    live = LiveSimulator(ARM, vmax=5.0, h=h)
    live.start(0.0, 1.0, 0.3)
    for (t, x, y), until in zip(pushes, advances, strict=True):
        live.push(t, x, y)
        try:
            live.advance_to(until)
        except SimulationError:
            break  # ended on its way (out of the ring): the refused push below is refused as a finished run
    try:
        live.push((MAX_RUN_SAMPLES + beyond) * h, 1.0, 0.3)
    except SimulationError as error:
        assert isinstance(error.partial, RunResult)
    return live


def assert_replays(live: LiveSimulator) -> RunResult:
    """The run, its replay in one go, in pieces and through a saved session: the same samples and status."""
    run = live.finish()
    record = RunRecord.from_live_simulator(live, run)
    again = replay_run(record)
    assert again.status == run.status and again.message == run.message
    assert again.same_as(run), (len(again), len(run))
    pieces = RunReplay(record)
    while not pieces.step(7):
        pass
    assert pieces.result is not None and pieces.result.same_as(run)
    reopened = session_from_json(session_to_json(Session(runs=(record,))))
    assert replay_run(reopened.runs[0]).same_as(run)
    assert reopened.runs[0].summary is not None and reopened.runs[0].summary.matches(again)
    return run


def test_a_run_ended_by_the_sample_cap_replays_its_arg_error() -> None:
    live = LiveSimulator(ARM, vmax=10.0, h=1e-3)
    live.start(0.0, 1.0, 0.3)
    live.push(0.5, 1.0, 0.35)
    live.advance_to(0.25)
    try:
        live.push(1e6, 1.0, 0.3)  # 1e9 samples at h = 1e-3: refused, the run ends
    except SimulationError as error:
        assert error.code == "ARG_ERROR" and "10,000,000" in error.message
    run = assert_replays(live)
    assert run.status == "ARG_ERROR"
    # Stepped to the last accepted sample (0.5 s), wherever advance_to had got: 501 samples.
    assert len(run) == 501 and run.t[-1] == 0.5
    assert live.cursor_samples[-1, 0] == 1e6  # the refused sample is part of the record


def test_a_capped_run_ends_at_the_same_sample_however_advanced() -> None:
    pushes = [(0.1, 1.0, 0.32), (0.2, 1.02, 0.34)]
    early = capped_run(1e-3, pushes, [0.0, 0.0], beyond=1.0).finish()
    late = capped_run(1e-3, pushes, [0.1, 0.2], beyond=1.0).finish()
    assert early.same_as(late) and len(early) == 201


@fuzz_settings(15)
@given(
    h=st.sampled_from([1e-4, 1e-3, 1.7e-3, 1e-2]),
    steps=st.lists(
        st.tuples(st.floats(0.001, 0.05), st.floats(-0.5, 0.8), st.floats(-0.5, 0.5), st.floats(0.0, 1.0)),
        max_size=5,
    ),
    beyond=st.sampled_from([1.0, 2.5, 1e3, 1e300]),
)
def test_any_live_run_at_the_sample_cap_replays_bit_for_bit(
    h: float, steps: list[tuple[float, float, float, float]], beyond: float
) -> None:
    times = np.cumsum([gap for gap, *_ in steps]).tolist()
    pushes = [(t, x, y) for t, (_gap, x, y, _share) in zip(times, steps, strict=True)]
    # Advanced to anywhere up to the sample just pushed: the end of the run must not depend on it.
    advances = [t * share for t, (*_, share) in zip(times, steps, strict=True)]
    live = capped_run(h, pushes, advances, beyond)
    run = assert_replays(live)
    assert run.failed
