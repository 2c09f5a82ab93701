"""The runs table's optional parameter columns (law, solver, gain, h, vmax, l1, l2, start): which exist, which are shown,
and each run's cell text (no Qt)."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

from app.model.events import Event
from app.model.law_choice import law_text
from app.model.parameters import SOLVER_LABELS
from app.model.runs import Run
from core.session import RunParameters
from core.start import StartPose

#: What a cell shows for a run whose parameters are not known (one read from a results CSV).
UNKNOWN = "—"


def start_text(start: StartPose | None) -> str:
    """A run's start pose in a few words: ``on path``, ``offset (0.05, 0)`` (m) or ``q (1.571, -0.7854)`` (rad).

    Example:
        >>> start_text(StartPose(offset=(0.05, -0.02)))
        'offset (0.05, -0.02)'
    """
    if start is None:
        return "on path"
    if start.offset is not None:
        return f"offset ({start.offset[0]:.4g}, {start.offset[1]:.4g})"
    assert start.q is not None
    return f"q ({start.q[0]:.4g}, {start.q[1]:.4g})"


@dataclass(frozen=True)
class ParameterColumn:
    """One optional column: its key (in the settings), header, header tooltip, widest text (for its width), and cell."""

    key: str
    header: str
    tip: str
    widest: str
    text: Callable[[RunParameters], str]
    numeric: bool = True


PARAMETER_COLUMNS: tuple[ParameterColumn, ...] = (
    ParameterColumn(
        "law", "Law",
        "The control law: resolved rate (J⁻¹), damped least squares (its damping λ in metres) "
        "or Jacobian transpose (its gain α)",
        "DLS λ = 0.000123457 m", lambda p: law_text(p.law), numeric=False,
    ),
    ParameterColumn(
        "solver", "Solver", "How the control law was integrated: RK4 or Euler", "Euler",
        lambda p: SOLVER_LABELS.get(p.solver, str(p.solver)), numeric=False,
    ),
    ParameterColumn("gain", "Gain K", "Feedback gain K of the control law, in 1/s", "0.000123457", lambda p: f"{p.gain:g}"),
    ParameterColumn("h", "h (s)", "Time step h, in seconds", "0.000123457", lambda p: f"{p.h:g}"),
    ParameterColumn("vmax", "vmax (m/s)", "Speed limit on each axis, in m/s", "0.000123457", lambda p: f"{p.vmax:g}"),
    ParameterColumn("l1", "l1 (m)", "Length of the first link, in metres", "0.000123457", lambda p: f"{p.l1:g}"),
    ParameterColumn("l2", "l2 (m)", "Length of the second link, in metres", "0.000123457", lambda p: f"{p.l2:g}"),
    ParameterColumn(
        "start", "Start",
        "Where the run started: on its path, offset (dx0, dy0) in metres from the first point, "
        "or at joint angles q (q1, q2) in radians",
        "offset (-0.1235, -0.1235)", lambda p: start_text(p.start), numeric=False,
    ),
)  # fmt: skip
COLUMN_KEYS = tuple(column.key for column in PARAMETER_COLUMNS)


def parameter_cell(run: Run, column: ParameterColumn) -> str:
    """The text of ``run``'s cell in ``column``; :data:`UNKNOWN` when the run does not say how it was made."""
    parameters = run.parameters
    return UNKNOWN if parameters is None else column.text(parameters)


class ShownColumns:
    """Which parameter columns the runs table shows, always in :data:`PARAMETER_COLUMNS` order.

    ``inserted`` carries the position (among the shown ones) of a column just shown,
    ``removed`` the position a column just hidden had.
    """

    def __init__(self) -> None:
        self._shown: tuple[ParameterColumn, ...] = ()
        self.inserted: Event[int] = Event()
        self.removed: Event[int] = Event()

    @property
    def columns(self) -> tuple[ParameterColumn, ...]:
        """The shown columns, in order."""
        return self._shown

    @property
    def keys(self) -> tuple[str, ...]:
        """The keys of the shown columns, in order."""
        return tuple(column.key for column in self._shown)

    def is_shown(self, key: str) -> bool:
        """True when the column ``key`` is shown."""
        return key in self.keys

    def set_shown(self, key: str, shown: bool) -> None:
        """Show or hide the column ``key`` (one of :data:`COLUMN_KEYS`); nothing happens when it already is."""
        if key not in COLUMN_KEYS:
            raise ValueError(f"No parameter column {key!r}: the columns are {', '.join(COLUMN_KEYS)}.")
        if shown == self.is_shown(key):
            return
        if shown:
            self._shown = tuple(column for column in PARAMETER_COLUMNS if column.key in {*self.keys, key})
            self.inserted.emit(self.keys.index(key))
        else:
            position = self.keys.index(key)
            self._shown = self._shown[:position] + self._shown[position + 1 :]
            self.removed.emit(position)

    def show_only(self, keys: Iterable[str]) -> None:
        """Show exactly the columns ``keys`` (unknown keys, e.g. from a newer version's settings, are ignored)."""
        wanted = set(keys)
        for column in PARAMETER_COLUMNS:
            self.set_shown(column.key, column.key in wanted)

    def to_setting(self) -> str:
        """The shown columns as a settings value: their keys, comma-separated (``""`` for none)."""
        return ",".join(self.keys)

    @staticmethod
    def keys_in_setting(value: object) -> list[str]:
        """The column keys a settings value names; anything unreadable names none."""
        if isinstance(value, (list, tuple)):
            parts = [str(part) for part in value]
        elif isinstance(value, str):
            parts = value.split(",")
        else:
            return []
        return [part.strip() for part in parts if part.strip() in COLUMN_KEYS]
