"""Strokes drawn and not yet run, each with its check before run for the panel's current settings (no Qt)."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from app.model import session_mapping
from app.model.parameters import Parameters
from app.model.runs import Path
from app.model.stroke_check import Start, StrokeCheck, check_stroke
from core import Arm, Reference, SimulationError
from core.inputs import Stroke
from core.session import RunRecord


@dataclass
class PendingStroke:
    """A stroke drawn and not yet run, with its check before run for the settings in ``key``."""

    stroke: Stroke
    check: StrokeCheck | None = None
    key: tuple[object, ...] | None = None


@dataclass(frozen=True)
class QueuedRun:
    """An offline run waiting its turn: the reference it will follow, the record that rebuilds it, and the path drawn
    for it; a stroke's run also keeps the pending stroke it was (a Stop puts back the strokes not yet run).

    ``reference`` is ``None`` when the stroke cannot be made into one; ``problem`` says why, and its run is a row
    with that error and no samples.
    """

    reference: Reference | None
    record: RunRecord
    stroke: PendingStroke | None = None
    problem: SimulationError | None = None

    @property
    def path(self) -> Path:
        """What the run is drawn following: its reference, or the stroke as drawn when it has none."""
        if self.reference is not None:
            return self.reference.x, self.reference.y
        assert self.stroke is not None
        return self.stroke.stroke.xs, self.stroke.stroke.ys


class PendingStrokes:
    """The strokes Run will simulate, in the order they were drawn."""

    def __init__(self) -> None:
        self._items: list[PendingStroke] = []

    def __len__(self) -> int:
        return len(self._items)

    def __iter__(self) -> Iterator[PendingStroke]:
        return iter(self._items)

    @property
    def strokes(self) -> tuple[Stroke, ...]:
        """The strokes themselves."""
        return tuple(item.stroke for item in self._items)

    @property
    def checks(self) -> list[StrokeCheck | None]:
        """Each stroke checked as Run would replay it (``None``: fields invalid, or it cannot be run)."""
        return [item.check for item in self._items]

    def add(self, stroke: Stroke) -> PendingStroke:
        """One more stroke (checked at the next :meth:`check`)."""
        item = PendingStroke(stroke)
        self._items.append(item)
        return item

    def replace(self, strokes: Iterable[Stroke]) -> None:
        """These strokes instead of the ones drawn (none: they were all run, or cleared)."""
        self._items = [PendingStroke(stroke) for stroke in strokes]

    def restore(self, items: Iterable[PendingStroke]) -> None:
        """Exactly these pending strokes, the very objects (an undo or a redo puts back what an edit took)."""
        self._items = list(items)

    def check(self, arm: Arm | None, parameters: Parameters) -> None:
        """Check each stroke for ``arm`` and ``parameters`` (``arm`` is ``None`` while fields are invalid)."""
        if arm is None:
            for item in self._items:
                item.check, item.key = None, None
            return
        start = Start(parameters.start.pose(), parameters.elbow)
        key = (arm.l1, arm.l2, parameters.vmax, parameters.h, parameters.retime, start)
        for item in self._items:
            # Kept while the stroke and these settings are: other fields changing need no new check.
            if item.key != key:
                stroke = item.stroke
                try:
                    item.check = check_stroke(
                        stroke.times, stroke.xs, stroke.ys, arm, parameters.vmax, parameters.h, parameters.retime, start
                    )
                except SimulationError:
                    item.check = None  # no reference can be made of it: its run will be a row saying why
                item.key = key

    def queue(self, parameters: Parameters) -> list[QueuedRun]:
        """Each stroke as a run to make, with the reference checked before Run (the one that runs); a stroke that
        cannot be a reference is queued too, with its problem, so that it becomes a row saying why."""
        queue = []
        for item in self._items:
            record = session_mapping.stroke_record(parameters, item.stroke)
            reference = item.check.reference if item.check is not None else None
            try:
                queue.append(QueuedRun(reference if reference is not None else record.reference(), record, item))
            except SimulationError as error:
                queue.append(QueuedRun(None, record, item, error))
        return queue
