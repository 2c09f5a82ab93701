"""The runs of a window: each with its number, the arm, parameters and reference it ran with, and its result (no Qt)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from functools import cached_property

from app.model.events import Event
from core import Arm, RunResult
from core.session import RunParameters, RunRecord
from core.vocabulary import FloatArray

Path = tuple[FloatArray, FloatArray]
"""``(x*, y*)``: the reference a run was asked to follow, as two arrays."""


@dataclass(eq=False)
class Run:
    """One run in the window.

    ``number`` is its number in the table, the results CSV and the session, never
    reused. ``record`` holds its exact inputs (what a session saves, and what
    Re-run replays). ``reference_path`` is the whole path it was asked to follow (a
    run that stopped early did not reach its end). ``exported`` is true once it is in
    a results CSV or a saved session.
    """

    number: int
    result: RunResult
    record: RunRecord | None = None
    reference_path: Path | None = None
    exported: bool = False

    @cached_property
    def arm(self) -> Arm | None:
        """The arm the run was computed with (``None`` for a result that does not say, e.g. one read from a CSV)."""
        l1, l2 = self.result.l1, self.result.l2
        return Arm(l1, l2) if math.isfinite(l1) and math.isfinite(l2) and l1 > 0 and l2 > 0 else None

    @property
    def parameters(self) -> RunParameters | None:
        """The arm and controller settings it ran with, as its record holds them."""
        return None if self.record is None else self.record.parameters

    @property
    def path(self) -> Path:
        """The path to draw as its reference: the whole one it was given, else the part its samples record."""
        if self.reference_path is not None:
            return self.reference_path
        return self.result.x_ref, self.result.y_ref


class RunList:
    """The runs in the order they were made; numbers are never reused, even after runs are removed.

    ``added`` carries the row of a new run (or of one put back), ``removing`` the rows about to be taken
    out and ``removed`` the rows taken out (both highest first), ``reset`` says every run was replaced,
    ``changed`` that runs' flags changed.
    """

    def __init__(self) -> None:
        self._runs: list[Run] = []
        self._next_number = 1
        self.added: Event[int] = Event()
        self.removing: Event[list[int]] = Event()
        self.removed: Event[list[int]] = Event()
        self.reset: Event[()] = Event()
        self.changed: Event[()] = Event()

    def __len__(self) -> int:
        return len(self._runs)

    def __iter__(self) -> Iterator[Run]:
        return iter(self._runs)

    def __getitem__(self, row: int) -> Run:
        return self._runs[row]

    @property
    def next_number(self) -> int:
        """The number the next run will get."""
        return self._next_number

    @property
    def numbers(self) -> list[int]:
        """The numbers of the runs, in table order."""
        return [run.number for run in self._runs]

    def by_number(self, number: int) -> Run | None:
        """The run numbered ``number``, or ``None``."""
        return next((run for run in self._runs if run.number == number), None)

    def row_of(self, number: int) -> int | None:
        """The row of the run numbered ``number``, or ``None``."""
        return next((row for row, run in enumerate(self._runs) if run.number == number), None)

    def chosen(self, numbers: Iterable[int]) -> list[Run]:
        """The runs with these numbers, in table order."""
        wanted = set(numbers)
        return [run for run in self._runs if run.number in wanted]

    def add(
        self,
        result: RunResult,
        record: RunRecord | None = None,
        reference_path: Path | None = None,
        exported: bool = False,
    ) -> Run:
        """Append a run under the next number; its record (if any) is numbered too."""
        number = self._next_number
        if record is not None and record.number != number:
            record = replace(record, number=number)
        run = Run(number, result, record, reference_path, exported)
        self._runs.append(run)
        self._next_number += 1
        self.added.emit(len(self._runs) - 1)
        return run

    def replace_all(self, runs: Iterable[Run]) -> None:
        """Every run replaced by ``runs`` (a session was opened); numbering goes on after the highest."""
        self._runs = list(runs)
        self._next_number = max((run.number for run in self._runs), default=0) + 1
        self.reset.emit()

    def remove(self, numbers: Iterable[int]) -> None:
        """Take out the runs with these numbers."""
        wanted = set(numbers)
        rows = [row for row, run in enumerate(self._runs) if run.number in wanted]
        if not rows:
            return
        rows.sort(reverse=True)
        self.removing.emit(rows)
        self._runs = [run for run in self._runs if run.number not in wanted]
        self.removed.emit(rows)

    def restore(self, removed: Iterable[tuple[int, Run]]) -> None:
        """Put back runs that were taken out, each the very object at the row it had (lowest row first).

        An undone delete: the runs keep their numbers, results, records and exported flags.
        Numbers are never reused, so none of theirs has been given to another run meanwhile.
        """
        for row, run in sorted(removed, key=lambda pair: pair[0]):
            row = min(row, len(self._runs))
            self._runs.insert(row, run)
            self._next_number = max(self._next_number, run.number + 1)
            self.added.emit(row)

    def mark_exported(self, numbers: Iterable[int] | None = None) -> None:
        """Remember that these runs (all when ``None``) are saved in a file."""
        wanted = None if numbers is None else set(numbers)
        for run in self._runs:
            if wanted is None or run.number in wanted:
                run.exported = True
        self.changed.emit()

    def unexported_count(self) -> int:
        """How many runs were never exported or saved."""
        return sum(1 for run in self._runs if not run.exported)

    def unexported_numbers(self) -> list[int]:
        """The numbers of the runs never exported or saved, in the table's order."""
        return [run.number for run in self._runs if not run.exported]
