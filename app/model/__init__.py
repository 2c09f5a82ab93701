"""The window model: everything the window shows and does, without Qt, and the Qt-free helpers it uses (see docs/ARCHITECTURE.md)."""

from app.model.batch import ActiveRun
from app.model.events import Event
from app.model.runs import Run, RunList
from app.model.strokes import PendingStroke
from app.model.ui_state import Activity, UiState, WindowState, Work, WorkKind, ui_state
from app.model.window import LoadedReference, Selection, WindowModel

__all__ = [
    "ActiveRun",
    "Activity",
    "Event",
    "LoadedReference",
    "PendingStroke",
    "Run",
    "RunList",
    "Selection",
    "UiState",
    "WindowModel",
    "WindowState",
    "Work",
    "WorkKind",
    "ui_state",
]
