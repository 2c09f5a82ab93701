"""What a run is given: formulas, samples, a stroke drawn with the mouse, or the cursor samples of a live run."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from core import fields
from core.checks import number_array, positive_number
from core.errors import ArgError
from core.fields import InvalidField
from core.reference import RETIME_MARGIN, Reference, sample_count
from core.vocabulary import FloatArray, Mode


@dataclass(frozen=True)
class ExpressionInput:
    """A given signal typed as formulas in ``t``, sampled on ``tmin:h:tmax`` (``h`` from the run's parameters)."""

    kind: ClassVar[str] = "expression"
    x_expr: str
    y_expr: str
    tmin: float
    tmax: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "x_expr", fields.text(self.x_expr, "x_expr"))
        object.__setattr__(self, "y_expr", fields.text(self.y_expr, "y_expr"))
        object.__setattr__(self, "tmin", fields.number(self.tmin, "tmin"))
        object.__setattr__(self, "tmax", fields.number(self.tmax, "tmax"))
        if not self.tmax > self.tmin:
            raise InvalidField("tmax", f"must be greater than tmin ({self.tmin!r}), found {self.tmax!r}.")

    def reference(self, h: float) -> Reference:
        """The reference the run followed (raises EXPRESSION_ERROR for a bad formula)."""
        return Reference.from_expression(self.x_expr, self.y_expr, self.tmin, self.tmax, h)

    def sample_count(self, h: float) -> int:
        """How many samples ``tmin:h:tmax`` has."""
        return sample_count(self.tmin, self.tmax, h)


@dataclass(frozen=True, eq=False)
class SamplesInput:
    """A given signal as samples ``t, x, y`` with step ``h``: a loaded reference CSV, or xs/ys from a script."""

    kind: ClassVar[str] = "samples"
    t: FloatArray
    x: FloatArray
    y: FloatArray
    h: float
    name: str = ""

    def __post_init__(self) -> None:
        for axis in ("t", "x", "y"):
            object.__setattr__(self, axis, fields.samples(getattr(self, axis), axis))
        object.__setattr__(self, "h", fields.number(self.h, "h", positive=True))
        object.__setattr__(self, "name", fields.text(self.name, "name"))
        fields.same_length("", t=self.t, x=self.x, y=self.y)
        fields.increasing(self.t, "t", strictly=True)

    __eq__ = fields.equal_fields
    __hash__ = None  # type: ignore[assignment]

    @classmethod
    def from_reference(cls, reference: Reference, name: str = "") -> SamplesInput:
        """The samples of a reference (e.g. one read by ``Reference.from_csv``), exactly.

        Its ``t, x, y`` only: a feed-forward speed given to the reference (``Reference.from_workspace``)
        is not kept, and :meth:`reference` takes the forward difference again.
        """
        return cls(reference.t, reference.x, reference.y, reference.h, name)

    def reference(self) -> Reference:
        """The reference, bit for bit the one these samples were taken from."""
        return Reference(t=self.t, x=self.x, y=self.y, h=self.h, source="csv" if self.name else "samples")


@dataclass(frozen=True, eq=False)
class Stroke:
    """A stroke drawn with the mouse: every point the mouse reported and its time (seconds, non-decreasing).

    The window records one per drag; :meth:`reference` resamples it at the run's step,
    so it replays at the speed it was drawn.

    Example:
        >>> stroke = Stroke([0.0, 0.2], [0.5, 0.7], [0.0, 0.0])
        >>> len(stroke), stroke.reference(0.1).x.round(6).tolist()
        (2, [0.5, 0.6, 0.7])
    """

    kind: ClassVar[str] = "stroke"
    times: FloatArray
    xs: FloatArray
    ys: FloatArray

    def __post_init__(self) -> None:
        for axis in ("times", "xs", "ys"):
            object.__setattr__(self, axis, fields.samples(getattr(self, axis), axis))
        fields.same_length("", times=self.times, xs=self.xs, ys=self.ys)
        fields.increasing(self.times, "times", strictly=False)
        with np.errstate(over="ignore"):
            if not np.isfinite(self.times[-1] - self.times[0]):
                raise InvalidField("times", "span more seconds than a number can hold.")

    __eq__ = fields.equal_fields
    __hash__ = None  # type: ignore[assignment]

    def __len__(self) -> int:
        return int(self.times.size)

    @property
    def duration(self) -> float:
        """Seconds from the first point to the last (0 for a click)."""
        return float(self.times[-1] - self.times[0])

    def reference(self, h: float, retime_vmax: float | None = None) -> Reference:
        """The stroke resampled at ``h`` (and retimed to ``retime_vmax``), as the run follows it."""
        return Reference.from_stroke(self.times, self.xs, self.ys, h, retime_vmax=retime_vmax)

    def duration_bound(self, retime_vmax: float | None) -> float:
        """An upper bound of the resampled stroke's duration in seconds (retiming only stretches it).

        ``inf`` when retiming stretches it beyond any number (a ``retime_vmax`` near 0): too long for any run.
        """
        duration = self.duration
        if retime_vmax is not None and self.xs.size > 1:
            retime_vmax = positive_number("retime_vmax", retime_vmax, "m/s")
            with np.errstate(over="ignore"):  # points at both ends of the float range: no bound but inf
                travel = np.maximum(np.abs(np.diff(self.xs)), np.abs(np.diff(self.ys)))
                duration += float(np.sum(travel)) / (retime_vmax * RETIME_MARGIN)
        return duration


@dataclass(frozen=True, eq=False)
class CursorInput:
    """Every cursor sample pushed into a live run, ``(t, x, y)``; the first is the start point."""

    kind: ClassVar[str] = "cursor"
    t: FloatArray
    x: FloatArray
    y: FloatArray

    def __post_init__(self) -> None:
        for axis in ("t", "x", "y"):
            object.__setattr__(self, axis, fields.samples(getattr(self, axis), axis))
        fields.same_length("", t=self.t, x=self.x, y=self.y)
        # LiveSimulator ignores a push at the previous sample's time, so its record never has one.
        fields.increasing(self.t, "t", strictly=True)

    __eq__ = fields.equal_fields
    __hash__ = None  # type: ignore[assignment]

    @classmethod
    def from_array(cls, samples: np.ndarray[Any, Any] | Sequence[Sequence[float]]) -> CursorInput:
        """From an ``(n, 3)`` array of ``t, x, y`` rows, e.g. ``LiveSimulator.cursor_samples``."""
        try:
            table = number_array("cursor samples", samples)
        except ArgError:
            raise InvalidField("cursor samples", "must be rows of three numbers t, x, y.") from None
        if table.ndim != 2 or table.shape[1] != 3:
            raise InvalidField("cursor samples", f"must be rows of three numbers t, x, y; found shape {table.shape}.")
        return cls(table[:, 0].copy(), table[:, 1].copy(), table[:, 2].copy())

    def path(self) -> tuple[FloatArray, FloatArray]:
        """``(x*, y*)`` of every cursor sample: what the live run was asked to follow."""
        return self.x, self.y


RunInput = ExpressionInput | SamplesInput | Stroke | CursorInput
InputKind = type[ExpressionInput] | type[SamplesInput] | type[Stroke] | type[CursorInput]
INPUT_KINDS_BY_MODE: dict[Mode, tuple[InputKind, ...]] = {
    Mode.GIVEN: (ExpressionInput, SamplesInput),
    Mode.DRAWN: (Stroke,),
    Mode.LIVE: (CursorInput,),
}


def input_kinds(mode: Mode) -> str:
    """The kinds of input a run of ``mode`` takes, in words: ``expression or samples``."""
    return " or ".join(str(kind.kind) for kind in INPUT_KINDS_BY_MODE[mode])
