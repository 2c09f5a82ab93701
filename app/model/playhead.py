"""The playhead of a finished run: the time shown, play and pause at a chosen speed, steps of one sample (no Qt).

The canvas, the time plots' cursor and the readouts all show the run at :attr:`Playhead.index`;
the scrub bar sets the time, plays and steps. A run just selected is shown at its end, as before
there was a playhead; while a selection is edited (runs added to it or taken from it) the time
scrubbed to stays, so compared runs are seen at one moment.
"""

from __future__ import annotations

import math

from app.model.events import Event
from app.model.runs import Run
from core.derived import sample_at

#: Playback speeds offered, in simulated seconds per second.
SPEEDS: tuple[float, ...] = (0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0)
#: A Shift-step moves this share of the run (a plain step moves one sample).
BIG_STEP_SHARE = 0.01


class Playhead:
    """Which finished run is scrubbed, at what time, and whether it plays.

    ``moved`` says the time (or the run) changed; ``playing_changed`` that play started or ended.
    """

    def __init__(self) -> None:
        self._run: Run | None = None
        self._time = 0.0
        self._index = 0
        self._playing = False
        self.speed = 1.0
        self.moved: Event[()] = Event()
        self.playing_changed: Event[bool] = Event()

    @property
    def run(self) -> Run | None:
        """The run scrubbed, or ``None`` (no run in focus, or one with no samples)."""
        return self._run

    @property
    def time(self) -> float:
        """The time shown (s)."""
        return self._time

    @property
    def index(self) -> int:
        """The sample shown: the last one at or before :attr:`time`."""
        return self._index

    @property
    def playing(self) -> bool:
        """True while the run plays."""
        return self._playing

    @property
    def span(self) -> tuple[float, float]:
        """The run's first and last time (``(0, 0)`` without a run)."""
        if self._run is None:
            return 0.0, 0.0
        t = self._run.result.t
        return float(t[0]), float(t[-1])

    @property
    def at_end(self) -> bool:
        """True when the last sample is shown."""
        return self._run is None or self._index == len(self._run.result) - 1

    def show(self, run: Run | None, at: float | None = None) -> None:
        """Scrub ``run`` (``None`` for none), shown at time ``at`` when the run covers it, else at its last sample; playing stops."""
        self._set_playing(False)
        self._run = run if run is not None and len(run.result) else None
        if self._run is None:
            self._time, self._index = 0.0, 0
        else:
            t = self._run.result.t
            if at is not None and float(t[0]) <= at <= float(t[-1]):
                self._time, self._index = at, sample_at(t, at)
            else:
                self._time, self._index = float(t[-1]), t.size - 1
        self.moved.emit()

    def seek(self, time: float) -> None:
        """Show the run at ``time``, clamped to the run."""
        if self._run is None or math.isnan(time):
            return
        start, end = self.span
        time = min(max(time, start), end)
        index = sample_at(self._run.result.t, time)
        if time != self._time or index != self._index:
            self._time, self._index = time, index
            self.moved.emit()

    def seek_fraction(self, fraction: float) -> None:
        """Show the run at ``fraction`` (0 to 1) of its span."""
        start, end = self.span
        self.seek(start + min(max(fraction, 0.0), 1.0) * (end - start))

    @property
    def fraction(self) -> float:
        """How far through its span the time shown is (0 to 1)."""
        start, end = self.span
        return 0.0 if end <= start else (self._time - start) / (end - start)

    def step(self, samples: int) -> None:
        """Show the sample ``samples`` after (before, when negative) the one shown; playing stops."""
        self._set_playing(False)
        if self._run is None:
            return
        t = self._run.result.t
        index = min(max(self._index + samples, 0), t.size - 1)
        if index != self._index:
            self._index, self._time = index, float(t[index])
            self.moved.emit()

    def big_step(self, direction: int) -> None:
        """Step by :data:`BIG_STEP_SHARE` of the run's samples (at least one) in ``direction`` (±1)."""
        if self._run is not None:
            self.step(direction * max(1, round(BIG_STEP_SHARE * len(self._run.result))))

    def toggle_playing(self) -> None:
        """Play (from the start when at the end) or pause."""
        if self._run is None:
            return
        if not self._playing and self.at_end:
            self.seek(self.span[0])
        self._set_playing(not self._playing)

    def pause(self) -> None:
        """Stop playing, staying at the time shown."""
        self._set_playing(False)

    def advance(self, wall_seconds: float) -> None:
        """While playing: move on by ``wall_seconds`` of real time at :attr:`speed`; pauses at the end."""
        if not self._playing or self._run is None:
            return
        end = self.span[1]
        self.seek(self._time + wall_seconds * self.speed)
        if self._time >= end:
            self._set_playing(False)

    def _set_playing(self, playing: bool) -> None:
        if playing != self._playing:
            self._playing = playing
            self.playing_changed.emit(playing)
