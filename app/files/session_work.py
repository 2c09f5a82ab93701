"""Opening a session and re-running runs: runs replayed a piece at a time from the event loop, with progress and Cancel."""

from __future__ import annotations

from collections.abc import Sequence

from PySide6.QtCore import QObject

from app.model import session_mapping
from app.model.jobs import Clock
from app.services.progress import SlicedWork
from core import RunResult
from core.session import RunRecord, RunReplay

# Each piece of a replay computes this many samples (a fraction of a frame), then the slice checks its budget.
REPLAY_SAMPLES_PER_PIECE = 5_000


class SlicedReplay(SlicedWork):
    """Replays ``records`` in order, a piece at a time, each exactly as :func:`core.session.replay_run` would.

    Subclasses say what each replayed run is for (:meth:`_run_replayed`) and what the
    outcome is (:meth:`_commit`). ``replayed`` counts the runs replayed so far.
    """

    def __init__(
        self, records: Sequence[RunRecord], clock: Clock, timer_name: str, parent: QObject | None = None
    ) -> None:
        super().__init__(clock, timer_name, parent)
        self.records = list(records)
        self.replayed = 0
        self._estimates = [max(1.0, session_mapping.estimated_samples(record)) for record in self.records]
        self._total = sum(self._estimates)
        self._estimated_done = 0.0
        self._replay: RunReplay | None = None

    @property
    def fraction(self) -> float:
        """Share of the estimated samples replayed so far."""
        if self.done or not self._total:
            return 1.0 if self.done else 0.0
        current = 0.0
        if self._replay is not None:
            current = min(float(self._replay.samples), self._estimates[self.replayed])
        return min(1.0, (self._estimated_done + current) / self._total)

    def _open(self) -> None:
        """Nothing to prepare: every run builds its simulator when its turn comes."""

    def _work_until(self, deadline: float) -> bool:
        while self.replayed < len(self.records):
            record = self.records[self.replayed]
            if self._replay is None:
                self._replay = RunReplay(record)
            if self._replay.step(REPLAY_SAMPLES_PER_PIECE):
                assert self._replay.result is not None
                self._run_replayed(self.replayed, record, self._replay.result)
                self._estimated_done += self._estimates[self.replayed]
                self.replayed += 1
                self._replay = None
            # At least one piece per slice, so the replay always moves on.
            if self.replayed < len(self.records) and self._clock() >= deadline:
                return False
        return True

    def _discard(self) -> None:
        # A cancelled replay's half-computed run goes; finished ones are the subclass's outcome.
        self._replay = None

    def _run_replayed(self, index: int, record: RunRecord, result: RunResult) -> None:
        """Take the replayed run of ``records[index]``."""
        raise NotImplementedError


class SessionReplay(SlicedReplay):
    """File → Open session…: replays every run of a session; the outcome is the list of :class:`app.session_mapping.RestoredRun`.

    Nothing in the window changes while it goes on: the window applies the outcome at the
    end, and a cancel leaves it as it was.
    """

    what = "Opening a session"

    def __init__(self, records: Sequence[RunRecord], clock: Clock, parent: QObject | None = None) -> None:
        super().__init__(records, clock, "sessionReplayTimer", parent)
        self.restored: list[session_mapping.RestoredRun] = []

    def _run_replayed(self, index: int, record: RunRecord, result: RunResult) -> None:
        run = session_mapping.restored_run(record, result)
        if run is not None:
            self.restored.append(run)

    def _commit(self) -> list[session_mapping.RestoredRun]:
        return self.restored


class RerunCheck(SlicedReplay):
    """Simulation → Re-run all runs: replays each run's record and compares it, bit for bit, with the run it made.

    ``runs`` pairs each run's number with its record and result; the outcome is the list
    of the numbers of the runs that came out different (also kept in ``differing``, for a
    report after a cancel).
    """

    what = "A re-run"

    def __init__(
        self, runs: Sequence[tuple[int, RunRecord, RunResult]], clock: Clock, parent: QObject | None = None
    ) -> None:
        super().__init__([record for _, record, _ in runs], clock, "rerunTimer", parent)
        self._runs = list(runs)
        self.differing: list[int] = []

    def _run_replayed(self, index: int, record: RunRecord, result: RunResult) -> None:
        number, _, original = self._runs[index]
        if not result.same_as(original):
            self.differing.append(number)

    def _commit(self) -> list[int]:
        return self.differing

    def report(self) -> str:
        """What the check found, for the status bar; after a cancel, how many of the runs it checked."""
        count, total = self.replayed, len(self.records)
        if count == total:
            found, each = f"Re-ran {count} run{'s' if count > 1 else ''}", "every one"
        else:
            found, each = f"Re-run cancelled: checked {count} of {total} runs", "each"
        if self.differing:
            return f"{found}: run {', '.join(str(number) for number in self.differing)} came out different"
        return f"{found}: {each} reproduced bit for bit" if count else found
