"""What several tests of core share: bit-for-bit comparison, records through a file, drawn strokes, a custom law."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from core import COLUMNS, RunResult
from core.law import (
    ResolvedRate,
)
from core.session import (
    RunRecord,
    Session,
    load_session,
    save_session,
)
from tests.common import ARM

L1, L2 = ARM.l1, ARM.l2


def assert_identical(replayed: RunResult, original: RunResult) -> None:
    """Same samples bit for bit (tobytes also tells -0.0 from 0.0), same status and message."""
    assert len(replayed) == len(original)
    for name in COLUMNS:
        assert np.array_equal(getattr(replayed, name), getattr(original, name)), name
        assert getattr(replayed, name).tobytes() == getattr(original, name).tobytes(), name
    assert (replayed.status, replayed.message) == (original.status, original.message)
    assert (replayed.mode, replayed.l1, replayed.l2, replayed.vmax, replayed.h) == (
        original.mode,
        original.l1,
        original.l2,
        original.vmax,
        original.h,
    )
    assert (replayed.gain, replayed.solver, replayed.elbow) == (original.gain, original.solver, original.elbow)


def through_file(tmp_path: Path, record: RunRecord) -> RunRecord:
    """The record after a save and a load, checked equal to what was saved."""
    path = tmp_path / "session.json"
    save_session(path, Session(runs=(record,)))
    loaded = load_session(path)
    assert loaded.runs[0] == record
    return loaded.runs[0]


# --------------------------------------------------------------------------- drawn strokes
def drawn_stroke(seed: int, points: int = 80) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mouse events at jittery 60 Hz-ish times, with a few repeated timestamps, along an arc."""
    rng = np.random.default_rng(seed)
    steps = rng.uniform(0.004, 0.03, points - 1)
    steps[rng.choice(points - 1, 4, replace=False)] = 0.0
    times = 12.5 + np.concatenate(([0.0], np.cumsum(steps)))  # app clocks do not start at 0
    angle = np.linspace(-0.5, 1.2, points) + rng.normal(0, 0.01, points)
    radius = 1.2 + rng.normal(0, 0.01, points)
    return times, radius * np.cos(angle), radius * np.sin(angle)


class HalfResolvedRate:
    """A law of a caller's own: half resolved rate's joint rates (the error then dies out as e^(-Kt/2))."""

    spec = "half-resolved-rate"

    def rate(self, arm, q, x_ref, v_ref, gain):
        return 0.5 * ResolvedRate().rate(arm, q, x_ref, v_ref, gain)

    def defined_at(self, arm, q):
        return ResolvedRate().defined_at(arm, q)


VERSION_1 = Path(__file__).parent / "data" / "twolink-0.1-session.json"


def live_cursor(seconds: float, leave_ring: bool = False) -> np.ndarray:
    """Cursor samples at about 60 Hz with uneven gaps, a jump faster than vmax, and (if asked) a way out of the ring."""
    t = np.cumsum(np.r_[0.0, np.tile([0.013, 0.021, 0.016], int(seconds * 60 / 3))])
    x = 1.0 + 0.2 * np.sin(t)
    y = 0.3 * np.sin(2.0 * t)
    y[len(t) // 2 :] += 0.4  # faster than vmax: the arm falls behind, then catches up
    if leave_ring:
        x[-len(t) // 4 :] = 2.5
    return np.column_stack((t, x, y))
