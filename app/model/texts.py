"""What the window says about its state in words: the mode's hint, the given signal's note, runs' short status."""

from __future__ import annotations

import re
import textwrap
from collections.abc import Callable

from app.model.parameters import Validation
from core import Mode, RunStatus


def mode_hint(mode: Mode, pending_strokes: int) -> str:
    """What to do next in ``mode``, for the status bar.

    Example:
        >>> mode_hint(Mode.DRAWN, 2)
        'Draw, then simulate: 2 strokes drawn — Run (F5) simulates them'
    """
    if mode is Mode.LIVE:
        return "Live follow: press and drag inside the ring"
    if mode is Mode.DRAWN:
        if pending_strokes:
            plural = "s" if pending_strokes > 1 else ""
            return f"Draw, then simulate: {pending_strokes} stroke{plural} drawn — Run (F5) simulates them"
        return "Draw, then simulate: drag inside the ring to draw strokes, then Run (F5)"
    return "Given signal: Run (F5) simulates x*(t), y*(t)"


def given_signal_note(validation: Validation) -> str:
    """The line under the given signal: its samples and duration, what is wrong with it, or nothing."""
    reference = validation.reference
    if reference is None:
        return "Fix the marked fields to see the reference." if validation.problems else ""
    text = f"{len(reference):,} samples over {reference.tmax - reference.tmin:.4g} s, h = {reference.h:g} s"
    check = validation.given_check
    if check is not None and check.reference is not check.drawn:
        text += " (retimed to vmax)"
    # What is wrong with it is in the note over the canvas, where it is seen without scrolling.
    return text + "."


#: The short form of a run's status for the runs table, whose column is narrow; the full code
#: and its message go in the cell's tooltip (and the banner, when the run ends).
STATUS_LABELS: dict[RunStatus, str] = {
    RunStatus.OK: "ok",
    RunStatus.STOPPED: "stopped",
    RunStatus.POINT_NOT_REACHABLE_ERROR: "out of reach",
    RunStatus.FIRST_POINT_NOT_REACHABLE_ERROR: "start out of reach",
    RunStatus.MAX_SPEED_EXCEEDED_ERROR: "too fast",
    RunStatus.SINGULAR_CONFIGURATION_ERROR: "singular",
    RunStatus.UNSTABLE_INTEGRATION_ERROR: "unstable",
    RunStatus.INFINITE_SIGNAL_ERROR: "not finite",
    RunStatus.DELETED_FIGURE_ERROR: "window closed",
}


def status_label(status: RunStatus | str) -> str:
    """The runs table's short form of ``status`` ("error" for a code without one of its own)."""
    try:
        return STATUS_LABELS[RunStatus(status)]
    except (KeyError, ValueError):
        return "error"


#: Tooltips are wrapped at this many characters: a one-line tip across the screen is hard to read.
TIP_WIDTH = 60


def wrap_tip(text: str, width: int = TIP_WIDTH) -> str:
    """``text`` wrapped at ``width`` characters, paragraph by paragraph (its own line breaks kept).

    Rich text (with ``<b>`` or ``<br>``, which Qt shows as HTML) is wrapped with ``<br>``, where
    a newline would show as a space; a plain text already wrapped inside it is wrapped again.
    """
    rich = "<br>" in text or "<b>" in text
    paragraphs = text.replace("\n", " ").split("<br>") if rich else text.split("\n")
    wrapped = (
        textwrap.fill(paragraph, width, break_long_words=False, break_on_hyphens=False) if paragraph else ""
        for paragraph in paragraphs
    )
    return "<br>".join(line.replace("\n", "<br>") for line in wrapped) if rich else "\n".join(wrapped)


def tip_lines(tip: str) -> list[str]:
    """The lines a tooltip shows, tags removed: what :func:`wrap_tip` keeps within its width."""
    if "<br>" in tip or "<b>" in tip:
        return [re.sub(r"<[^>]+>", "", line) for line in tip.replace("\n", " ").split("<br>")]
    return tip.split("\n")


#: Marks a text cut short (one character, as Qt's own elision draws it).
ELLIPSIS = "…"


def elide_at_word(text: str, fits: Callable[[str], bool]) -> str:
    """``text`` whole if it ``fits``, else cut after its last whole word that fits with "…" after it.

    A first word too long alone is cut within it (a half word beats nothing); ``fits`` says whether
    a text fits the space, e.g. in pixels of a font.

    Example:
        >>> elide_at_word("Drag inside the ring to slow the cursor", lambda text: len(text) <= 26)
        'Drag inside the ring to…'
        >>> elide_at_word("Run 3 finished: 1,101 samples, max |δ| 2e-05 m", lambda text: len(text) <= 32)
        'Run 3 finished: 1,101 samples…'
    """
    if fits(text):
        return text
    words = text.split(" ")
    for count in range(len(words) - 1, 0, -1):
        # A cut after "samples," or "—" reads better without the mark the next words needed.
        candidate = " ".join(words[:count]).rstrip(" ,;:—–-") + ELLIPSIS
        if fits(candidate):
            return candidate
    for length in range(len(text) - 1, 0, -1):
        candidate = text[:length].rstrip() + ELLIPSIS
        if fits(candidate):
            return candidate
    return ELLIPSIS
