"""An offline run computed ahead on a worker thread, its samples handed to the frame loop under a lock (no Qt).

After Qt has painted, the same Python float loop runs about twice as slowly in the painting
thread (issue 11), so the samples of an offline run are computed on a thread of their own:
the frame loop only takes the finished samples and plays or draws them. The worker owns its
:class:`core.Simulator` until it ends; the frame loop reads the simulator only after that.
"""

from __future__ import annotations

import gc
import threading

import numpy as np

from core import SampleBlock, SimulationError, Simulator
from core.results import COLUMNS

# Samples per chunk: tens of milliseconds of computing, so a Stop is obeyed that quickly, while the
# per-chunk cost (slicing the reference's lists, converting) stays far below 1% of the chunk's.
WORKER_CHUNK = 10_000


class _CollectionPause:
    """Python's cyclic garbage collector runs in whichever thread allocates when a threshold passes. A cycle
    holding a Qt object (a closed window's) collected on the worker would be destroyed off the GUI thread,
    which can crash Qt (pyqtgraph's GarbageCollector exists for this). So while any worker runs, automatic
    collection is off; the GUI thread turns it back on once it has seen the last worker end."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._workers = 0
        self._was_enabled = True

    def begin(self) -> None:
        with self._lock:
            if self._workers == 0:
                self._was_enabled = gc.isenabled()
                gc.disable()
            self._workers += 1

    def end(self) -> None:
        with self._lock:
            self._workers -= 1
            if self._workers == 0 and self._was_enabled:
                gc.enable()


_COLLECTION = _CollectionPause()


def collection_begin() -> None:
    """A worker thread of another kind (a study's) starts: automatic collection pauses while any worker runs."""
    _COLLECTION.begin()


def collection_end() -> None:
    """That worker has been seen to end, on the GUI thread: collection may run again once no worker runs."""
    _COLLECTION.end()


class WorkerOutcome:
    """How a worker thread ended, under its lock: a run's error, or a crash (a bug) to raise on the GUI thread."""

    #: What the thread computes, for the crash's message ("the run").
    computing = "the work"

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._error: SimulationError | None = None
        self._crash: BaseException | None = None

    @property
    def error(self) -> SimulationError | None:
        """The error that ended the work (``None`` while it goes, or when it finished or was cancelled)."""
        with self._lock:
            return self._error

    def raise_crash(self) -> None:
        """Raise, in the caller's thread, an unexpected exception that ended the worker (a bug, never a run's error)."""
        with self._lock:
            crash = self._crash
        if crash is not None:
            raise RuntimeError(f"computing {self.computing} on its worker thread failed") from crash


class ComputeAhead(WorkerOutcome):
    """Computes ``simulator`` to its end (or its error) on a daemon thread, a chunk at a time.

    Each chunk's rows are published under a lock; :meth:`take` hands out rows already
    published, so the frame loop never sees a half-written sample. :meth:`cancel` asks the
    thread to stop after its current chunk and waits for it.
    """

    computing = "the run"

    def __init__(self, simulator: Simulator, chunk: int = WORKER_CHUNK, latest_only: bool = False) -> None:
        if chunk < 1:
            raise ValueError(f"chunk must be at least 1 sample, got {chunk!r}")
        super().__init__()
        self.simulator = simulator
        self.chunk = chunk
        #: Publish only each chunk's last sample (a run with nothing drawn shows its progress and latest values):
        #: no copy of every row for a frame loop that would look at the last one.
        self.latest_only = latest_only
        self._cancelled = threading.Event()
        # Cleared while the playback is paused: the worker waits before its next chunk.
        self._go_on = threading.Event()
        self._go_on.set()
        # Published rows as (first sample index, (n, 7) array), oldest first; taken ones are dropped.
        # What the simulator holds already (its first sample, the start pose) is published at once.
        self._computed = len(simulator)
        self._blocks: list[tuple[int, np.ndarray]] = [(0, simulator.rows(0, self._computed))]
        self._done = False
        self._thread = threading.Thread(target=self._run, name="twolink-compute", daemon=True)
        self._collection_paused = False

    def start(self) -> None:
        """Start computing on the worker thread (automatic garbage collection pauses until it is seen to end)."""
        _COLLECTION.begin()
        self._collection_paused = True
        self._thread.start()

    def _seen_ended(self) -> None:
        """Called on the GUI thread once the worker thread has ended: collection may run again."""
        if self._collection_paused and not self._thread.is_alive():
            self._collection_paused = False
            _COLLECTION.end()

    @property
    def computed(self) -> int:
        """Samples computed and published so far."""
        with self._lock:
            return self._computed

    @property
    def done(self) -> bool:
        """True once the worker has ended (run finished, failed or cancelled): it no longer touches the simulator."""
        with self._lock:
            done = self._done
        if done:
            # The flag is set in the thread's last lines: wait for them, then collection may run again.
            self.join()
        return done

    def take(self, start: int, stop: int) -> SampleBlock:
        """Published samples ``start`` to ``stop`` (``stop`` at most :attr:`computed`); earlier rows are let go.

        With :attr:`latest_only`, only the samples published among them: each chunk's last one.
        """
        with self._lock:
            stop = min(stop, self._computed)
            pieces = []
            for first, rows in self._blocks:
                low, high = max(start, first), min(stop, first + len(rows))
                if low < high:
                    pieces.append(rows[low - first : high - first])
            # Rows before ``stop`` are never asked for again: the frame loop takes them in order.
            self._blocks = [(first, rows) for first, rows in self._blocks if first + len(rows) > stop]
        if not pieces:
            return SampleBlock.from_rows(np.empty((0, len(COLUMNS))))
        return SampleBlock.from_rows(pieces[0] if len(pieces) == 1 else np.concatenate(pieces))

    def hold(self) -> None:
        """Pause: compute nothing more after the chunk being computed until :meth:`go_on`."""
        self._go_on.clear()

    def go_on(self) -> None:
        """Resume computing after :meth:`hold`."""
        self._go_on.set()

    @property
    def held(self) -> bool:
        """True between :meth:`hold` and :meth:`go_on`."""
        return not self._go_on.is_set()

    def cancel(self) -> None:
        """Stop after the chunk being computed and wait for the thread (returns at once if it has ended)."""
        self._cancelled.set()
        self._go_on.set()  # a held worker wakes up to see it is cancelled
        self.join()

    def join(self, timeout: float | None = None) -> bool:
        """Wait for the worker to end (at most ``timeout`` seconds); True when it has."""
        if self._thread.is_alive():
            self._thread.join(timeout)
        self._seen_ended()
        return not self._thread.is_alive()

    def _run(self) -> None:
        simulator = self.simulator
        published = self._computed  # set before the thread started; only this thread changes it from here on
        error: SimulationError | None = None
        try:
            while not self._cancelled.is_set():
                self._go_on.wait()
                if self._cancelled.is_set():
                    break
                try:
                    simulator.advance(self.chunk)
                except SimulationError as raised:  # the run ended with it: its samples so far are kept
                    error = raised
                count = len(simulator)
                rows = simulator.rows(max(published, count - 1) if self.latest_only else published, count)
                with self._lock:
                    if len(rows):
                        self._blocks.append((count - len(rows), rows))
                    self._computed = published = count
                    self._error = error
                if error is not None or simulator.finished:
                    break
        except BaseException as crash:  # handed to the frame loop, which raises it where it can be seen
            with self._lock:
                self._crash = crash
        finally:
            with self._lock:
                self._done = True
