"""Edits the user can take back (no Qt): a drawn stroke, a deletion of runs, Clear, and what a Run did with the drawn
strokes; each undone and redone exactly.

:class:`Edits` gives the window the model's commands that make an edit — drawing a stroke
(:meth:`Edits.draw`), :meth:`Edits.delete_selected` and :meth:`Edits.clear` — and reports each edit
through ``made``, with the edit of each Run in Draw then simulate once its runs are made; the window's
undo stack (``app/window/undo.py``) keeps them and calls :meth:`Edit.undo` and :meth:`Edit.redo`. An edit
holds the very objects it took out or put in — the pending strokes (with their checks), the runs
(number, result, record, reference, exported flag) with their rows, the selection — so undoing puts
back those objects, bit for bit, and redoing takes them out again. Neither calls a command of the
model, so neither makes a new edit.

An edit stays valid while only the undo stack changes what it refers to. A Run takes the pending
strokes, but it is an edit too: undoing it puts them back, so the edits before it apply again.
Opening a session replaces every run and stroke: ``outdated`` says no edit applies any more.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

from app.model.batch import Batch
from app.model.events import Event
from app.model.runs import Run
from app.model.strokes import PendingStroke
from app.model.window import WindowModel
from core.inputs import Stroke

CLEAR_TEXT = "Clear"
DRAW_TEXT = "Draw stroke"

SelectionState = tuple[tuple[int, ...], int | None]
"""The selected run numbers and the one in focus, as ``WindowModel.selection`` holds them."""


class Edit(ABC):
    """One edit, made already: :meth:`undo` reverses it exactly, :meth:`redo` makes it again."""

    #: What the edit is, for "Undo …" and "Redo …": "Draw stroke", "Delete run 3", "Clear", "Run 2 strokes".
    text: str
    #: What the status bar says once it is made ("Deleted run 3"); ``None``: the model's own message stays.
    made_text: str | None = None

    @abstractmethod
    def undo(self) -> None:
        """Put the window back as it was before the edit."""

    @abstractmethod
    def redo(self) -> None:
        """Make the edit again, on the window as the undo left it."""


class StrokesEdit(Edit):
    """The pending strokes went from ``before`` to ``after``; Clear also took the ``selection``."""

    def __init__(
        self,
        model: WindowModel,
        text: str,
        before: Sequence[PendingStroke],
        after: Sequence[PendingStroke],
        selection: SelectionState | None = None,
    ) -> None:
        self.model = model
        self.text = text
        self.before = tuple(before)
        self.after = tuple(after)
        self.selection = selection
        if text == CLEAR_TEXT:
            self.made_text = "Cleared the strokes not yet run and the canvas; the runs stay in the table"

    def undo(self) -> None:
        show_strokes(self.model, self.before)
        if self.selection is not None:
            self.model.select(*self.selection)

    def redo(self) -> None:
        show_strokes(self.model, self.after)
        if self.selection is not None:
            self.model.select(())


def show_strokes(model: WindowModel, strokes: Sequence[PendingStroke]) -> None:
    """Make ``strokes`` the pending strokes, checked for the panel's settings now, and show them."""
    model.pending.restore(strokes)
    model.pending.check(model.validation.arm if model.validation.ok else None, model.parameters)
    model.inputs_changed.emit()
    model.pending_changed.emit()
    model.state_changed.emit()


class StrokesRun(Edit):
    """A Run in Draw then simulate took the pending strokes ``before`` and made the runs in ``made`` (each with its
    row) of them, leaving ``after`` pending (the strokes a Stop put back)."""

    def __init__(
        self,
        model: WindowModel,
        before: Sequence[PendingStroke],
        after: Sequence[PendingStroke],
        made: Sequence[tuple[int, Run]],
    ) -> None:
        self.model = model
        self.before = tuple(before)
        self.after = tuple(after)
        self.made = tuple(sorted(made, key=lambda pair: pair[0]))
        ran = len(self.before) - len(self.after)
        self.text = f"Run {ran} stroke{'s' if ran != 1 else ''}"

    @property
    def numbers(self) -> tuple[int, ...]:
        """The numbers of the runs the Run made, in table order."""
        return tuple(run.number for _, run in self.made)

    def undo(self) -> None:
        self.model.select(())
        self.model.runs.remove(self.numbers)
        show_strokes(self.model, self.before)

    def redo(self) -> None:
        show_strokes(self.model, self.after)
        self.model.runs.restore(self.made)
        self.model.select(self.numbers)


class RunsDeleted(Edit):
    """The runs in ``removed`` (each with the row it had) were deleted while selected, ``focus`` in focus."""

    def __init__(self, model: WindowModel, removed: Sequence[tuple[int, Run]], focus: int | None) -> None:
        self.model = model
        self.removed = tuple(sorted(removed, key=lambda pair: pair[0]))
        self.focus = focus
        self.text = deletion_text(self.numbers)
        self.made_text = deletion_text(self.numbers, "Deleted")

    @property
    def numbers(self) -> tuple[int, ...]:
        """The numbers of the deleted runs, in table order."""
        return tuple(run.number for _, run in self.removed)

    def undo(self) -> None:
        self.model.runs.restore(self.removed)
        self.model.select(self.numbers, self.focus)

    def redo(self) -> None:
        self.model.select(())
        self.model.runs.remove(self.numbers)


def deletion_text(numbers: Sequence[int], verb: str = "Delete") -> str:
    """What deleting these runs is called (``verb``: "Deleted" once it is done).

    Example:
        >>> deletion_text([3]), deletion_text([2, 5]), deletion_text(range(1, 9), "Deleted")
        ('Delete run 3', 'Delete runs 2, 5', 'Deleted 8 runs')
    """
    numbers = list(numbers)
    if len(numbers) == 1:
        return f"{verb} run {numbers[0]}"
    if len(numbers) <= 4:
        return f"{verb} runs {', '.join(str(number) for number in numbers)}"
    return f"{verb} {len(numbers)} runs"


class Edits:
    """The window model's commands that make an edit the user can take back; ``made`` carries each edit made.

    ``outdated`` says no edit applies any more (an opened session replaced the runs and strokes).
    """

    def __init__(self, model: WindowModel) -> None:
        self.model = model
        self.made: Event[Edit] = Event()
        self.outdated: Event[()] = Event()
        model.batch_finished.connect(self._ran)
        model.runs.reset.connect(self.outdated.emit)

    @property
    def allowed(self) -> bool:
        """Whether an edit may be undone or redone now: not while a run goes or runs are being replayed."""
        return not self.model.is_running and not self.model.replaying

    def draw(self, stroke: Stroke) -> bool:
        """The button was released, ending ``stroke`` (:meth:`WindowModel.released`, whose answer this returns)."""
        model = self.model
        count = len(model.pending)
        answer = model.released(stroke)
        if len(model.pending) == count + 1:
            after = tuple(model.pending)
            self.made.emit(StrokesEdit(model, DRAW_TEXT, after[:-1], after))
        return answer

    def _ran(self, batch: Batch) -> None:
        """A Run took the pending strokes: once its runs are made, Undo takes them back and puts the strokes back."""
        if not batch.taken:
            return
        numbers = set(batch.numbers)
        made = [(row, run) for row, run in enumerate(self.model.runs) if run.number in numbers]
        self.made.emit(StrokesRun(self.model, batch.taken, tuple(self.model.pending), made))

    def clear(self) -> None:
        """Clear (:meth:`WindowModel.clear`): the strokes and the selection it takes come back with Undo."""
        model = self.model
        before = tuple(model.pending)
        selection = (model.selection.numbers, model.selection.focus)
        model.clear()
        cleared = not len(model.pending) and not model.selection.numbers
        if cleared and (before or selection[0]):
            self.made.emit(StrokesEdit(model, CLEAR_TEXT, before, (), selection))

    def delete_selected(self) -> None:
        """Delete the selected runs (:meth:`WindowModel.delete_selected`): Undo puts them back where they were."""
        model = self.model
        numbers = set(model.selection.numbers)
        removed = [(row, run) for row, run in enumerate(model.runs) if run.number in numbers]
        focus = model.selection.focus
        model.delete_selected()
        if removed and all(model.runs.by_number(run.number) is None for _, run in removed):
            self.made.emit(RunsDeleted(model, removed, focus))
