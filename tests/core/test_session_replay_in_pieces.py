"""RunReplay in pieces gives replay_run's run bit for bit: given, drawn and live records, ended by errors or Stop too."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from core.session import RunRecord, RunReplay, replay_run
from tests.core.helpers import L1, L2, assert_identical, live_cursor

SETTINGS = dict(l1=L1, l2=L2, vmax=1.0, h=0.001)


def flicked_cursor() -> np.ndarray:
    """``live_cursor`` whose last sample jumps 0.3 m: released far behind, the run catches up after it."""
    cursor = live_cursor(8.0)
    cursor[-1, 2] += 0.3
    return cursor


FLICK_RELEASED = flicked_cursor()[-1, 0]
RECORDS = {
    "given": RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 12.0, **SETTINGS),
    # Stopped by the user after 4,321 samples: the replay stops there too.
    "given stopped": replace(RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 12.0, **SETTINGS), stopped_after=4_321),
    "given too fast": RunRecord.given("0.6*cos(3*t)", "0.6*sin(3*t)", 0.0, 5.0, **SETTINGS),
    "drawn": RunRecord.stroke([0.0, 1.0, 2.0, 3.5], [1.2, 1.0, 0.6, 0.0], [0.0, 0.5, 0.9, 1.1], **SETTINGS),
    "drawn retimed": RunRecord.stroke([0.0, 0.1, 0.2], [1.2, 0.6, 0.0], [0.0, 0.9, 1.1], retime_vmax=1.0, **SETTINGS),
    "live": RunRecord.live(live_cursor(8.0), **SETTINGS),
    "live leaving the ring": RunRecord.live(live_cursor(8.0, leave_ring=True), **SETTINGS),
    "live following the edge": RunRecord.live(live_cursor(8.0, leave_ring=True), edge="follow", **SETTINGS),
    "live not started": RunRecord.live([[0.0, 3.0, 0.0], [0.1, 3.0, 0.1]], **SETTINGS),
    "live catching up": RunRecord.live(flicked_cursor(), catch_up=True, **SETTINGS),
    # Stop 0.2 s into the catch-up (sample 0.2 / h after the release's).
    "live catch-up stopped": replace(
        RunRecord.live(flicked_cursor(), catch_up=True, **SETTINGS), stopped_after=round(FLICK_RELEASED / 0.001) + 201
    ),
    "live catching up outside the ring": RunRecord.live(
        live_cursor(8.0, leave_ring=True), edge="follow", catch_up=True, **SETTINGS
    ),
}


@pytest.mark.parametrize("name", sorted(RECORDS))
@pytest.mark.parametrize("piece", [1, 2, 97, 5_000])
def test_a_replay_in_pieces_is_replay_run_bit_for_bit(name, piece):
    record = RECORDS[name]
    replay = RunReplay(record)
    pieces = 0
    while not replay.step(piece):
        pieces += 1
        assert pieces < 100_000
    assert replay.done and replay.result is not None
    assert_identical(replay.result, replay_run(record))
    assert replay.samples == len(replay.result)


def test_the_records_end_as_meant():
    """The cases above cover what they say: errors, Stop and a live run that never started."""
    statuses = {name: replay_run(record).status for name, record in RECORDS.items()}
    assert statuses["given"] == statuses["drawn"] == statuses["live"] == "ok"
    assert statuses["given stopped"] == "stopped"
    assert len(replay_run(RECORDS["given stopped"])) == 4_321
    assert statuses["given too fast"] == "MAX_SPEED_EXCEEDED_ERROR"
    assert statuses["live leaving the ring"] == "POINT_NOT_REACHABLE_ERROR"
    assert statuses["live following the edge"] == "ok"
    assert statuses["live not started"] == "FIRST_POINT_NOT_REACHABLE_ERROR"
    assert len(replay_run(RECORDS["live"])) > 7_000
    # The catch-up goes 5/K = 0.5 s past the release (the lag is too large to fall below 1e-6 m by then).
    assert len(replay_run(RECORDS["live catching up"])) == round(FLICK_RELEASED / 0.001) + 501
    assert statuses["live catch-up stopped"] == "stopped"
    assert len(replay_run(RECORDS["live catch-up stopped"])) == RECORDS["live catch-up stopped"].stopped_after
    assert statuses["live catching up outside the ring"] == "ok"
