"""One run as the frame loop drives it: an offline playback at a speed, or a live run fed by the cursor (no Qt).

Time always comes from a clock the caller passes in; the jobs never read the wall clock.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import Protocol

from app.model.worker import WORKER_CHUNK, ComputeAhead
from core import LiveSimulator, RunResult, RunStatus, SampleBlock, SimulationError, Simulator
from core.results import COLUMNS

Clock = Callable[[], float]
"""Seconds from an arbitrary origin, never decreasing (``time.perf_counter`` or a test's own)."""

# Work is done in chunks of this many steps, checking the budget between chunks.
CHUNK_STEPS = 1000
# A held cursor with no move event for this long is resting. Mice report every 1-17 ms
# while moving; claiming "still here" at every frame instead would squeeze each move into
# the few milliseconds between the frame and the next event, a false burst of speed that
# vmax clips (about 1.5 cm of lag at 0.6 m/s with a 125 Hz mouse).
REST_AFTER = 0.05


class Job(Protocol):
    """One run as the loop sees it: advance with the clock, hand over new samples, end with a result."""

    def advance(self, now: float, clock: Clock, budget: float) -> None: ...

    def take_new_samples(self) -> SampleBlock: ...

    @property
    def finished(self) -> bool: ...

    def result(self) -> RunResult: ...

    def stop(self, now: float) -> RunResult: ...


class PlaybackJob:
    """An offline run (given signal or drawn stroke) played at ``speed`` times real time; ``math.inf``: as fast as possible."""

    def __init__(self, simulator: Simulator, speed: float) -> None:
        if not speed > 0:
            raise ValueError(f"playback speed must be positive, got {speed!r}")
        self.simulator = simulator
        self.speed = speed
        self._wall_origin = math.nan
        self._paused_at: float | None = None
        self._handed_over = 0
        self.max_lag = 0.0
        """Largest delay, in wall seconds, of the computed state behind where the clock says it should be."""
        self.fell_behind = False
        """True once computing could not keep up with the playback speed."""
        self._stopped: RunResult | None = None
        self._worker: ComputeAhead | None = None
        # With a worker: samples the clock has reached and the worker has computed, ready to hand over.
        self._ready = 0

    def compute_ahead(self, chunk: int = WORKER_CHUNK, latest_only: bool = False) -> None:
        """Compute the run on a worker thread from now on; the frame loop then only hands out what it computed
        (with ``latest_only``, each chunk's last sample: for a run with nothing drawn)."""
        if self._worker is None and not self.finished:
            self._worker = ComputeAhead(self.simulator, chunk, latest_only)
            # What was computed before (the start pose, at least) is shown and kept, as without a worker.
            self._ready = self._worker.computed
            if self._paused_at is not None:
                self._worker.hold()
            self._worker.start()

    @property
    def threaded(self) -> bool:
        """True when the run is computed on a worker thread."""
        return self._worker is not None

    @property
    def computed(self) -> int:
        """Samples computed so far (by the worker, ahead of what was played, when there is one)."""
        return len(self.simulator) if self._worker is None else self._worker.computed

    @property
    def simulated_time(self) -> float:
        """Time of the latest computed sample (s); with a worker, of the latest one played."""
        latest = len(self.simulator) if self._worker is None else self._ready
        return float(self.simulator.reference.t[max(0, latest - 1)])

    @property
    def finished(self) -> bool:
        if self._stopped is not None:
            return True
        worker = self._worker
        if worker is None:
            return self.simulator.finished
        return worker.done and self._ready >= worker.computed and worker.error is None

    def begin(self, now: float) -> None:
        """Start the playback clock: reference time ``tmin`` is now."""
        self._wall_origin = now

    def pause(self, now: float) -> None:
        """Hold the playback clock (and the worker computing ahead, if any)."""
        if self._paused_at is None:
            self._paused_at = now
            if self._worker is not None:
                self._worker.hold()

    def resume(self, now: float) -> None:
        """Let the playback clock run again from where it was held."""
        if self._paused_at is not None:
            self._wall_origin += now - self._paused_at
            self._paused_at = None
            if self._worker is not None:
                self._worker.go_on()

    def advance(self, now: float, clock: Clock, budget: float) -> None:
        """Compute the samples the clock has reached, within ``budget`` seconds; raises the run's SimulationError."""
        if self.finished or self._paused_at is not None:
            return
        if math.isnan(self._wall_origin):
            self.begin(now)
        simulator = self.simulator
        reference = simulator.reference
        if math.isinf(self.speed):
            wanted = len(reference)
        else:
            target_time = reference.tmin + (now - self._wall_origin) * self.speed
            wanted = min(len(reference), int(math.floor((target_time - reference.tmin) / reference.h + 1e-9)) + 1)
        if self._worker is not None:
            self._take_computed(wanted)
            return
        deadline = now + budget
        while len(simulator) < wanted and not simulator.finished:
            before = len(simulator)
            simulator.advance(min(CHUNK_STEPS, wanted - len(simulator)))
            if len(simulator) == before or clock() >= deadline:
                break
        if len(simulator) < wanted and not simulator.finished:
            self._fall_behind(wanted - len(simulator))

    def _fall_behind(self, lag_samples: int) -> None:
        """Computing is ``lag_samples`` short of the clock: play on from here rather than rushing to catch up later."""
        if math.isinf(self.speed):
            return
        lag = lag_samples * self.simulator.reference.h / self.speed
        self.max_lag = max(self.max_lag, lag)
        self.fell_behind = True
        self._wall_origin += lag

    def _take_computed(self, wanted: int) -> None:
        """With a worker: make ready what the clock has reached and the worker has computed; raise the run's error
        once every sample before it is ready."""
        worker = self._worker
        assert worker is not None
        worker.raise_crash()
        done = worker.done  # read before the count: a done worker's count is final
        available = worker.computed
        self._ready = max(self._ready, min(wanted, available))
        if self._ready < wanted and not done:
            self._fall_behind(wanted - self._ready)
        error = worker.error
        if done and error is not None and self._ready >= available:
            raise error

    def take_new_samples(self) -> SampleBlock:
        """Samples computed since the previous call, exactly as the core computed them."""
        if self._worker is not None:
            start, self._handed_over = self._handed_over, self._ready
            return self._worker.take(start, self._ready)
        start, stop = self._handed_over, len(self.simulator)
        self._handed_over = stop
        return SampleBlock.from_rows(self.simulator.rows(start, stop))

    def result(self) -> RunResult:
        """The run as computed so far (or as stopped)."""
        if self._stopped is not None:
            return self._stopped
        if self._worker is not None:
            self._worker.join()  # asked for once it is done: the simulator is the frame loop's again
        return self.simulator.result()

    def cancel(self) -> None:
        """Stop the worker, if any, and wait for it (the window is closing); nothing is kept."""
        if self._worker is not None:
            self._worker.cancel()

    def stop(self, now: float) -> RunResult:
        """End the run early, keeping what was computed (with a worker: what was played, or all at full speed)."""
        if self._stopped is None and self._worker is not None:
            self._stopped = self._stop_worker()
        if self._stopped is None:
            if self.simulator.finished:
                self._stopped = self.simulator.result()
            else:
                partial = self.simulator.result()
                self._stopped = partial.with_status(
                    RunStatus.STOPPED, f"Stopped by the user at t = {self.simulated_time:.4g} s."
                )
        return self._stopped

    def _stop_worker(self) -> RunResult:
        worker = self._worker
        assert worker is not None
        worker.cancel()
        if math.isinf(self.speed):
            # Nothing is played as it goes: everything computed is kept (and handed over at once).
            self._ready = worker.computed
        simulator = self.simulator
        if simulator.finished and self._ready >= len(simulator):
            return simulator.result()
        kept = self._ready
        partial = simulator.result()
        if kept < len(partial):
            # Computed ahead of the playback: the run ends where the user saw it stop.
            partial = replace(partial, **{name: getattr(partial, name)[:kept] for name in COLUMNS})
        time = float(simulator.reference.t[max(0, kept - 1)])
        return partial.with_status(RunStatus.STOPPED, f"Stopped by the user at t = {time:.4g} s.")


class LiveJob:
    """A live-follow run: the cursor is pushed as it moves (and while it rests), and the arm is advanced to the clock.

    After the release the arm goes on with the clock, the cursor held at the release point,
    until the core's catch-up ends (:meth:`core.LiveSimulator.release`): the user watches it
    catch up. :meth:`complete` computes the rest at once; :meth:`stop` cuts it short.
    """

    def __init__(self, simulator: LiveSimulator) -> None:
        self.simulator = simulator
        self._cursor = (math.nan, math.nan)
        self._origin = math.nan
        self._last_push = -math.inf
        self._release_time: float | None = None
        self._handed_over = 0
        self._result: RunResult | None = None
        self.max_lag = 0.0
        """Largest delay, in seconds, of the simulated time behind the clock at the end of a frame while held."""
        self.lags: list[float] = []
        """That delay at the end of each frame while held (one float a frame, for percentiles)."""

    @property
    def finished(self) -> bool:
        return self._result is not None

    @property
    def released(self) -> bool:
        """True once the button was released (the run may still be catching up)."""
        return self._release_time is not None

    @property
    def simulated_time(self) -> float:
        """Time of the latest computed sample, from the press (s)."""
        return self.simulator.time

    def begin(self, now: float, x: float, y: float) -> None:
        """Place the arm at the inverse kinematics of the pressed point; raises FIRST_POINT_NOT_REACHABLE_ERROR.

        The run's time starts at 0 at the press: clock readings are shifted by ``now``.
        """
        self.simulator.start(0.0, x, y)
        self._origin = now
        self._cursor = (x, y)
        self._last_push = 0.0
        self._last_event = 0.0

    def cursor_moved(self, t: float, x: float, y: float) -> None:
        """A cursor sample from a mouse event."""
        if self.finished or self.released:
            return
        self._push(t, x, y)
        self._last_event = self._last_push

    def release(self, t: float, x: float, y: float) -> None:
        """The button was released at ``(x, y)``: the arm goes on toward it, with the clock, until it has caught up."""
        if self.finished or self.released:
            return
        self._let_go(t, x, y)
        self.simulator.release()

    def _let_go(self, t: float, x: float, y: float) -> None:
        self._push(t, x, y)
        self._release_time = self._last_push

    def _push(self, t: float, x: float, y: float) -> None:
        # Event times come from the same monotonic clock as frames; max() guards equal readings.
        t = max(t - self._origin, self._last_push)
        try:
            self.simulator.push(t, x, y)
        except SimulationError:
            # A mouse event must never raise: the run has ended with this error, which the
            # next frame's advance reports (and a run already over ignores later moves).
            return
        self._cursor = (x, y)
        self._last_push = t

    def advance(self, now: float, clock: Clock, budget: float) -> None:
        """Step the arm up to the cursor's latest sample, first pushing a resting cursor at ``now``; raises SimulationError.

        The core steps only up to the last pushed time, so a cursor at rest is pushed
        where it is at every frame: the arm keeps catching up while the hand is still.
        """
        if self.finished:
            return
        elapsed = now - self._origin
        if self._release_time is None:
            if elapsed - self._last_event >= REST_AFTER:
                self._push(now, *self._cursor)
            target = self._last_push
        else:
            # Released: the arm catches up with the clock (the core holds x* at the release point).
            target = max(elapsed, self._release_time)
        simulator = self.simulator
        deadline = now + budget
        chunk = CHUNK_STEPS * simulator.h
        caught_up = self._whole_steps_until(target) < 1
        while not caught_up:
            before = len(simulator)
            simulator.advance_to(min(target, simulator.time + chunk))
            # The core rounds times to its grid (a step a hair past the last pushed time waits
            # for the next push); no progress means no whole step is left before the target.
            caught_up = len(simulator) == before or self._whole_steps_until(target) < 1
            if clock() >= deadline:
                break
        if not self.released or simulator.catching_up:
            # Behind the clock, while held or while catching up.
            lag = target - simulator.time if self.released else elapsed - simulator.time
            self.max_lag = max(self.max_lag, lag)
            if not self.released:
                self.lags.append(lag)
        if self._release_time is not None and not simulator.catching_up:
            # Caught up (or its time bound reached); a stop while held never released the core.
            self._result = simulator.finish()

    def _whole_steps_until(self, target: float) -> int:
        return int(math.floor((target - self.simulator.time) / self.simulator.h + 1e-9))

    def take_new_samples(self) -> SampleBlock:
        """Samples computed since the previous call."""
        stop = len(self.simulator)
        rows = self.simulator.rows(self._handed_over, stop)
        self._handed_over = stop
        return SampleBlock.from_rows(rows)

    def result(self) -> RunResult:
        """The run so far (the finished run once released and caught up)."""
        return self._result if self._result is not None else self.simulator.result()

    def complete(self) -> tuple[RunResult, SimulationError | None]:
        """Compute the rest of a released run's catch-up at once (a new press is waiting); the run and its error.

        The same run as one watched to its end: the catch-up depends on the pushed samples alone.
        """
        if self._result is None:
            self._result = self.simulator.finish()
        return self._result, self.simulator.error

    def stop(self, now: float) -> RunResult:
        """Stop (Esc): while held, end the run at the cursor now (no catch-up); while catching up, end it where it is."""
        if self._result is None:
            if not self.released:
                self._let_go(now, *self._cursor)
            try:
                self._result = self.simulator.stop()
            except SimulationError as error:  # stop() keeps errors in the status; this is a safety net
                self._result = error.partial if error.partial is not None else self.simulator.result()
        return self._result
