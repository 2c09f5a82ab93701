"""Which commands the window offers, as one pure function of the window model's state (no Qt).

The window applies the :class:`UiState` it gets to its actions, buttons, panel and canvas;
nothing else decides what is enabled.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from core import Mode


class Activity(StrEnum):
    """What the window is doing besides waiting for the user."""

    IDLE = "idle"
    PLAYBACK = "playback"
    """An offline run is being computed or played back (possibly paused)."""
    LIVE = "live"
    """A live run follows the cursor (or catches up after the release)."""


class WorkKind(StrEnum):
    """Long work done in slices from the event loop, one at a time."""

    EXPORT = "export"
    """A results CSV, animation frames or an animation (GIF, MP4) being written."""
    REPLAY = "replay"
    """A session being opened, or every run being re-run: nothing may add or change runs meanwhile."""


@dataclass(frozen=True)
class Work:
    """Long work going on: its kind, and what it is in words ("An export") for messages."""

    kind: WorkKind
    what: str


@dataclass(frozen=True)
class WindowState:
    """The part of the window model's state that decides what the user may do."""

    mode: Mode = Mode.GIVEN
    fields_valid: bool = True
    pending_strokes: int = 0
    runs: int = 0
    activity: Activity = Activity.IDLE
    paused: bool = False
    work: Work | None = None
    problem: str = ""
    """Why the first invalid field is invalid ("" when none is)."""


@dataclass(frozen=True)
class UiState:
    """What the window shows as enabled, checked and explained."""

    run_enabled: bool
    run_tip: str
    compare_laws_enabled: bool
    """Simulation → Compare the three laws: Run's, for a given signal."""
    pause_enabled: bool
    paused: bool
    stop_enabled: bool
    stop_tip: str
    clear_enabled: bool
    open_reference_enabled: bool
    save_session_enabled: bool
    open_session_enabled: bool
    rerun_enabled: bool
    export_csv_enabled: bool
    export_frames_enabled: bool
    export_animation_enabled: bool
    """File → Export animation… as far as the window's state goes (the menu also needs its libraries)."""
    delete_enabled: bool
    undo_enabled: bool
    """Undo and Redo (as far as the window's state goes: the undo stack says whether there is an edit)."""
    panel_locked: bool
    drawing_enabled: bool
    hint: str
    """The line under Run: what to do next, or why Run is disabled."""


RUN_TIP = "Simulate the reference (F5)"
MODE_HINTS = {
    Mode.GIVEN: "Type x(t) and y(t) or pick a preset, then Run (F5).",
    Mode.DRAWN: "Drag with the left button inside the ring to draw strokes; Run simulates each at the "
    "speed it was drawn.",
    Mode.LIVE: "Press and drag inside the ring: the arm follows the cursor in real time until you release.",
}
STOP_TIP = "End the run now, keeping what was computed (Esc)"
#: The scripting API's window: with no run going, Stop is how the user says "done".
STOP_WHEN_IDLE_TIP = (
    "End the run now, keeping what was computed; with no run going, close the window and "
    "return the runs to the script (Esc)"
)


def _run_tip(state: WindowState, replaying: bool) -> str:
    if replaying and state.work is not None:
        return f"{state.work.what} is going on: wait for it to end (or Cancel it)"
    if state.mode is Mode.LIVE:
        return "In Live follow a run starts when you press inside the ring"
    if not state.fields_valid:
        return (
            f"Fix the fields marked in red first: {state.problem}"
            if state.problem
            else "Fix the fields marked in red first"
        )
    if state.mode is Mode.DRAWN and not state.pending_strokes:
        return "Draw a stroke inside the ring first"
    return RUN_TIP


def _hint(state: WindowState, replaying: bool) -> str:
    if state.mode is not Mode.LIVE and (replaying or not state.fields_valid):
        # Under a disabled Run, say why rather than "… then Run (F5)".
        return f"Run is disabled. {_run_tip(state, replaying)}"
    return MODE_HINTS[state.mode]


def ui_state(state: WindowState, stop_when_idle: bool = False) -> UiState:
    """What is enabled in ``state``; ``stop_when_idle`` keeps Stop on between runs (the scripting API's window).

    Example:
        >>> ui_state(WindowState(mode=Mode.DRAWN)).run_tip
        'Draw a stroke inside the ring first'
    """
    running = state.activity is not Activity.IDLE
    playback = state.activity is Activity.PLAYBACK
    replaying = state.work is not None and state.work.kind is WorkKind.REPLAY
    has_runs = state.runs > 0
    can_run = (
        not running
        and not replaying
        and state.fields_valid
        and state.mode is not Mode.LIVE
        and (state.mode is not Mode.DRAWN or state.pending_strokes > 0)
    )
    return UiState(
        run_enabled=can_run,
        run_tip=_run_tip(state, replaying),
        compare_laws_enabled=can_run and state.mode is Mode.GIVEN,
        pause_enabled=playback,
        paused=playback and state.paused,
        stop_enabled=running or stop_when_idle,
        stop_tip=STOP_WHEN_IDLE_TIP if stop_when_idle else STOP_TIP,
        clear_enabled=not running,
        open_reference_enabled=not running,
        save_session_enabled=not running and not replaying,
        open_session_enabled=not running and not replaying,
        rerun_enabled=not running and not replaying and has_runs,
        export_csv_enabled=not replaying and has_runs,
        export_frames_enabled=not running and not replaying and has_runs,
        export_animation_enabled=not running and not replaying and has_runs,
        delete_enabled=not running and not replaying and has_runs,
        undo_enabled=not running and not replaying,
        panel_locked=running,
        drawing_enabled=state.mode in (Mode.DRAWN, Mode.LIVE) and not playback,
        hint=_hint(state, replaying),
    )
