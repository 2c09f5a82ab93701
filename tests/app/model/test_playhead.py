"""The playhead without Qt: seeking, stepping, playing at a speed, and the rates it shows against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.model.playhead import Playhead
from app.model.runs import RunList
from core import Arm, Reference, RunResult, simulate
from core.derived import RateTracker, rates, sample_at
from core.results import SampleBlock


@pytest.fixture
def run():
    t = np.arange(0.0, 2.0005, 0.001)
    result = simulate(Arm(1.0, 0.8), Reference(t, 0.6 * np.cos(t), 0.6 * np.sin(t), h=0.001), vmax=1.0)
    return RunList().add(result)


def test_a_run_is_shown_at_its_end_and_seeking_clamps(run):
    playhead = Playhead()
    moves = []
    playhead.moved.connect(lambda: moves.append(playhead.index))
    playhead.show(run)
    assert playhead.index == len(run.result) - 1 and playhead.time == run.result.t[-1]
    playhead.seek(0.5)
    assert playhead.index == 500 and playhead.time == 0.5
    playhead.seek(0.50049)
    assert playhead.index == 500
    playhead.seek(-3.0)
    assert playhead.index == 0 and playhead.time == 0.0
    playhead.seek(math.nan)
    assert playhead.index == 0
    playhead.seek_fraction(2.0)
    assert playhead.at_end
    assert moves == [2000, 500, 500, 0, 2000]


def test_steps_and_big_steps_stop_playing(run):
    playhead = Playhead()
    playhead.show(run)
    playhead.toggle_playing()
    assert playhead.playing and playhead.time == 0.0  # from the end, play starts over
    playhead.step(3)
    assert not playhead.playing and playhead.index == 3
    playhead.big_step(1)
    assert playhead.index == 3 + 20
    playhead.big_step(-1)
    playhead.step(-100)
    assert playhead.index == 0


def test_playing_moves_by_real_time_times_speed_until_the_end(run):
    playhead = Playhead()
    playhead.show(run)
    playhead.seek(0.0)
    playhead.speed = 0.5
    ended = []
    playhead.playing_changed.connect(ended.append)
    playhead.toggle_playing()
    playhead.advance(1.0)
    assert playhead.time == 0.5 and playhead.index == 500
    playhead.advance(10.0)
    assert playhead.at_end and not playhead.playing and ended == [True, False]
    playhead.advance(1.0)
    assert playhead.at_end


def test_no_run_or_an_empty_one_shows_nothing():
    playhead = Playhead()
    playhead.show(RunList().add(RunResult.empty()))
    assert playhead.run is None
    playhead.seek(1.0)
    playhead.step(1)
    playhead.toggle_playing()
    assert not playhead.playing and playhead.index == 0


def test_rates_in_blocks_equal_the_rates_of_the_whole_run(run):
    result = run.result
    whole = rates(result)
    tracker = RateTracker()
    pieces = []
    for start in range(0, len(result), 333):
        rows = result.columns()[start : start + 333]
        pieces.append(tracker.push(SampleBlock.from_rows(rows)))
    for name in ("t", "q1_rate", "q2_rate", "vx", "vy"):
        np.testing.assert_array_equal(np.concatenate([getattr(piece, name) for piece in pieces]), getattr(whole, name))
    # The circle at 1 rad/s of radius 0.6: the tip moves at 0.6 m/s, and vx = -0.6 sin t (one step late).
    np.testing.assert_allclose(np.hypot(whole.vx, whole.vy), 0.6, rtol=1e-3)
    np.testing.assert_allclose(whole.vx, -0.6 * np.sin(whole.t - 0.0005), atol=1e-6)


def test_sample_at_is_the_last_sample_at_or_before():
    t = np.array([0.0, 0.1, 0.2])
    assert [sample_at(t, when) for when in (-1.0, 0.0, 0.05, 0.1, 0.19, 0.2, 5.0)] == [0, 0, 0, 1, 1, 2, 2]
    with pytest.raises(ValueError):
        sample_at(np.empty(0), 0.0)


def test_a_run_is_shown_at_a_time_it_covers_else_at_its_end(run):
    playhead = Playhead()
    playhead.show(run, at=0.5)
    assert (playhead.index, playhead.time) == (500, 0.5) and not playhead.at_end
    playhead.show(run, at=0.50049)
    assert (playhead.index, playhead.time) == (500, 0.50049)
    for outside in (-0.1, 2.5, math.nan):
        playhead.show(run, at=outside)
        assert playhead.at_end and playhead.time == run.result.t[-1], outside
