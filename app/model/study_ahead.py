"""A study's runs computed on a worker thread, their summaries handed to the window under a lock (no Qt).

A batch step has a cost of its own whatever its width (numpy's per-call overhead, for every sample
of the runs): a step of 24 RK4 runs of 1,101 samples takes as long as the window can wait before a
click on Cancel is answered (``benchmarks/bench_study.py``). On a thread of its own a study takes
wide steps, and the window answers Cancel at once: it keeps the runs published so far and lets
the thread finish the step it is in, whose runs are dropped.
"""

from __future__ import annotations

import sys
import threading

from app.model.worker import WorkerOutcome, collection_begin, collection_end
from core import SimulationError
from core.batch import release_spare_memory
from core.study import StudyRun
from core.summary import RunSummary

#: While a study's thread runs, Python hands the GIL between threads this often (s) rather than every 5 ms: the
#: window's thread waits for it after each call into Qt, dozens of times a repaint or a click.
SWITCH_SECONDS = 0.0005


class _QuickerSwitching:
    """The interpreter's switch interval at :data:`SWITCH_SECONDS` while any study's thread runs, as it was after."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._threads = 0
        self._was = sys.getswitchinterval()

    def begin(self) -> None:
        with self._lock:
            if self._threads == 0:
                self._was = sys.getswitchinterval()
                sys.setswitchinterval(min(self._was, SWITCH_SECONDS))
            self._threads += 1

    def end(self) -> None:
        with self._lock:
            self._threads -= 1
            if self._threads == 0:
                sys.setswitchinterval(self._was)


_SWITCHING = _QuickerSwitching()


class StudyAhead(WorkerOutcome):
    """Steps ``run`` on a daemon thread until it is done or cancelled: ``first`` runs, then ``runs`` at a time.

    The thread owns ``run`` until it ends; :meth:`take` hands out the summaries published so
    far. :meth:`cancel` asks the thread to stop after its current step and returns at once;
    :meth:`seen_ended` (on the GUI thread) says whether it has, and lets garbage collection
    run again once it has (and the interpreter switches threads as before).
    """

    computing = "the study"

    def __init__(self, run: StudyRun, first: int, runs: int) -> None:
        super().__init__()
        self.run = run
        self._first, self._runs = max(1, first), max(1, runs)
        self._cancelled = threading.Event()
        self._summaries: list[RunSummary] = []
        self._finished = False
        self._thread = threading.Thread(target=self._work, name="twolink-study", daemon=True)
        self._collection_paused = False

    def start(self) -> None:
        """Start the thread (automatic garbage collection pauses until it is seen to end)."""
        collection_begin()
        _SWITCHING.begin()
        self._collection_paused = True
        self._thread.start()

    def take(self) -> tuple[list[RunSummary], bool]:
        """The summaries published so far (a copy), and whether the thread has finished the study or failed."""
        with self._lock:
            return list(self._summaries), self._finished

    def cancel(self) -> None:
        """Stop after the step being computed; returns at once (see :meth:`seen_ended`)."""
        self._cancelled.set()

    def seen_ended(self) -> bool:
        """True once the thread has ended; the first time it is seen so (on the GUI thread), collection may run."""
        if self._thread.is_alive():
            return False
        if self._collection_paused:
            self._collection_paused = False
            collection_end()
            _SWITCHING.end()
        return True

    def join(self) -> None:
        """Wait for the thread to end (a step at most after :meth:`cancel`)."""
        if self._thread.is_alive():
            self._thread.join()
        self.seen_ended()

    def _work(self) -> None:
        run, width = self.run, self._first
        try:
            while not self._cancelled.is_set():
                done = run.step(width)
                with self._lock:
                    self._summaries.extend(run.summaries[len(self._summaries) :])
                    self._finished = done
                if done:
                    break
                width = self._runs
        except SimulationError as error:
            with self._lock:
                self._error, self._finished = error, True
        except BaseException as crash:  # handed to the GUI thread, which raises it where it can be seen
            with self._lock:
                self._crash, self._finished = crash, True
        finally:
            if not run.done:
                release_spare_memory()  # a cancelled study: the slices' shared table goes
