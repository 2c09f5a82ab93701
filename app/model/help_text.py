"""The twolink guide (Help → twolink guide, F1) as HTML, from one source of each part (no Qt).

The error codes come from :data:`core.ERROR_CLASSES`, so a new code is never left out: one
without an entry in :data:`ERROR_HELP` is still listed, with its class's description. The
shortcuts are handed in by the window, read from its actions, so they cannot go stale.
:data:`ERROR_HELP` is docs/file-formats.md's "Error codes" table, word for word (tests/test_docs.py keeps them equal).
"""

from __future__ import annotations

import html
import re
from collections.abc import Sequence

from core import ERROR_CLASSES, Mode
from core.law_terms import ARROW_SECONDS, ELLIPSE_RADIANS

MODES: tuple[tuple[Mode, str, str], ...] = (
    (
        Mode.GIVEN,
        "Given signal",
        "Pick a preset or type x(t) and y(t) as formulas in t, set tmin, tmax and h, and press Run. "
        "File → Load reference CSV… simulates a `t,x,y` file instead. Pause resumes where it stopped; "
        "Stop ends the run and keeps what was computed.",
    ),
    (
        Mode.DRAWN,
        "Draw then simulate",
        "Press the left button inside the ring and drag to draw a stroke; draw as many as you like, then "
        "press Run: each stroke becomes one run, replayed at the speed you drew it. Before Run, the parts "
        "faster than vmax turn orange and the parts outside the ring purple; with *Retime to vmax* ticked, "
        "Run slows the too-fast parts to just under vmax instead of stopping there.",
    ),
    (
        Mode.LIVE,
        "Live follow",
        "Press inside the ring and drag: the arm follows the cursor in real time, at most vmax on each axis, "
        "and the run ends when you release. Drag faster than vmax and it falls behind, then catches up. "
        "*At the edge* chooses whether leaving the ring stops the run with an error or the arm follows the edge.",
    ),
)

#: code -> (what it means, what you can do), as docs/file-formats.md's "Error codes" table says.
ERROR_HELP: dict[str, tuple[str, str]] = {
    "ARG_ERROR": (
        "a parameter is missing, not a number, or out of range (e.g. vmax ≤ 0, h ≤ 0, tmax ≤ tmin, a link "
        "length outside 1e-6 m to 1e6 m, a run of more than 10,000,000 samples, a batch whose table would pass 2 GiB)",
        "correct the parameter the message names",
    ),
    "MODE_ERROR": (
        "unknown mode, or Live follow with No plot",
        "choose one of the three modes; use a plot mode in Live follow",
    ),
    "PLOT_MODE_ERROR": ("unknown plot mode", "use `NO_PLOT`, `PLOT_NO_LINKS` or `PLOT_WITH_LINKS`"),
    "FIRST_POINT_NOT_REACHABLE_ERROR": (
        "the path starts outside the ring, or a start offset puts the arm outside it",
        "start inside the ring, or change l1 and l2; choose a smaller `start_offset`",
    ),
    "POINT_NOT_REACHABLE_ERROR": (
        "the path leaves the ring during the run",
        'keep the path inside the ring (or, live, choose "follow the edge")',
    ),
    "MAX_SPEED_EXCEEDED_ERROR": (
        "the path moves faster than vmax along x or y",
        "slow the path down, raise vmax, or retime the stroke",
    ),
    "SINGULAR_CONFIGURATION_ERROR": (
        "the arm reached (or a start off the path puts it in) a singular pose (Jacobian not invertible) or a "
        "value stopped being finite",
        "keep the path and the start away from the ring's edges (q2 not 0 or ±π), lower the gain",
    ),
    "UNSTABLE_INTEGRATION_ERROR": (
        "gain × h is beyond the solver's stability limit (Euler 2, RK4 2.785) and the error grew past 0.1% of "
        "the reach (see *Stability*)",
        "lower the gain or h, or choose RK4",
    ),
    "INFINITE_SIGNAL_ERROR": (
        "the path contains NaN or an infinite value",
        "fix the formula or the file at the sample named",
    ),
    "INVALID_INPUT_SIZE_ERROR": (
        "the samples do not fit `tmin:h:tmax`, or x and y differ in length",
        "give as many samples as the grid has, or change tmin, tmax, h",
    ),
    "INVALID_STRUCT_ERROR": (
        "a simulation description (the original's struct) lacks fields",
        "build it with `prepare_simulation`",
    ),
    "EXPRESSION_ERROR": (
        "a formula is not valid or uses something not allowed",
        "the message points at the offending part",
    ),
    "FILE_FORMAT_ERROR": (
        "a file was read but is not in the expected format, or holds more than its reader's bound (1 GiB for a "
        "reference CSV or a session, 2 GiB for a results CSV: a device or an endless pipe)",
        "the message names the line or field, or the bound and what to do",
    ),
    "FILE_ERROR": (
        "a file could not be read or written (missing, permission, disk full)",
        "choose another path; nothing was overwritten",
    ),
    "DELETED_FIGURE_ERROR": (
        "the window a scripted run used was closed before it could be used",
        "run the script again and keep the window open",
    ),
}

CONTROL_LAW = (
    "dq/dt = J(q)⁻¹ (dx*/dt − K (x(q) − x*(t))),  K = gain · I, resolved rate, the original's (the other two laws are "
    "below). By default the arm starts at the inverse kinematics "
    "of the first reference point, so the error δ = x(q) − x* starts at zero (Start in the panel puts it off the "
    "path). K says how fast any error dies away: "
    "δ' = −K δ, so an error shrinks like e^(−K t) — with the default gain of 10 1/s, to about a third in 0.1 s."
)
#: (law, its formula, where it is defined, what to expect): the three laws of Law in the panel.
LAWS: tuple[tuple[str, str, str, str], ...] = (
    (
        "Resolved rate (J⁻¹), the original's and the default",
        "dq/dt = J(q)⁻¹ u",
        "where det J = l1 l2 sin q2 ≠ 0: not with the arm stretched out (q2 = 0, the outer edge of the ring) or "
        "folded (q2 = ±π, the inner edge)",
        "exact tracking: δ' = −K δ. Near a singular pose the joint rates grow without bound; at one the run stops "
        "with `SINGULAR_CONFIGURATION_ERROR`.",
    ),
    (
        "Damped least squares, with its damping λ (m)",
        "dq/dt = Jᵀ (J Jᵀ + λ² I)⁻¹ u",
        "at every pose when λ > 0 (λ = 0 is resolved rate)",
        "away from singular poses it tracks almost as resolved rate does; near one it gives up a little tracking "
        "(an error bump) for joint rates that stay bounded, |dq/dt| ≤ |u| / (2λ), and it never stops there. A larger "
        "λ: smaller rates, a larger bump.",
    ),
    (
        "Jacobian transpose, with its gain α (1/m²)",
        "dq/dt = α Jᵀ u",
        "at every pose: no inverse at all",
        "the tip moves at α J Jᵀ u rather than u, so it lags a moving path and its error dies out slowly, more "
        "slowly still near singular poses. Its stability is judged by α K |J|² · h, not K · h.",
    ),
)
LAWS_INTRO = (
    "*Law* in the panel (under *Arm and controller*) chooses how the command u = ẋ* − K δ, the tip velocity every law "
    "asks for, becomes joint rates dq/dt; λ or α shows for the law that has one. Every mode runs the chosen law, and "
    "each run keeps its law (the runs table's Law column, the readouts, sessions)."
)
LESSON = (
    "The preset *Through the folded pose: compare the laws* (an arm of equal links, the path in along the x axis to "
    "a hair from the base, where the arm folds flat, then up the y axis) shows the three at once: Simulation → "
    "*Compare the three laws* (Shift+F5) runs the given signal once under each law, selects the three runs and shows "
    "the joint rates. Resolved rate stops at the fold with `SINGULAR_CONFIGURATION_ERROR`; damped least squares turns "
    "the corner with an error bump of about 0.1 m and joint rates under 13 rad/s; the transpose law lags the whole way."
)
LAW_TERMS = (
    "View → *Show the law's terms* (or the Law: ẋ*, −Kδ button at the canvas's bottom right) draws at the tip what the "
    "command every law starts from adds up: the feed-forward ẋ* (green arrow) and the correction −Kδ (magenta arrow); "
    "the tip velocity J dq/dt the run's law makes of them (thin blue arrow: u itself under resolved rate, shorter across "
    "a near-singular direction under damped least squares, α J Jᵀ u under the transpose law), each as where it alone "
    f"would move the tip in {ARROW_SECONDS:g} s, and the manipulability ellipse of J Jᵀ (dashed): the tip "
    "velocities joint speeds of 1 rad/s give, its semi-axes the singular values of J, drawn as where joint moves "
    f"of {ELLIPSE_RADIANS:g} rad take the tip. It flattens near the ring's edges and is a segment at them. They "
    "follow the running run every frame and show the last sample of the run in focus; the legend gives their "
    "sizes. The choice is kept for the next launch."
)
STABILITY = (
    "The solver steps that law by h. Beyond K·h = 2 (Euler) or K·h ≈ 2.785 (RK4) every error grows instead: "
    "the gain field turns orange, the note over the canvas says so, and such a run stops with "
    "`UNSTABLE_INTEGRATION_ERROR`. Damped least squares is judged by K·h too; the transpose law by α K |J|²·h, "
    "its fastest error rate (|J|² = (l1 + l2)² + l2² at most), and then the α field turns orange."
)
EDITING = (
    "Edit → Undo takes back the last drawn stroke, deletion of runs (Delete, in the runs table) or Clear; "
    "Edit → Redo makes it again. Clear forgets the strokes drawn and not yet run and clears the canvas and "
    "the time plots; the runs stay in the table. Run in Draw then simulate takes the strokes, so drawing and "
    "clearing them can no longer be undone (deletions still can); opening a session empties the undo history."
)
COMPARING = (
    "Every run has a colour from its number, shown in its row of the runs table. Select several runs "
    "(Ctrl-click, Shift-click, Ctrl+A) to overlay them on the canvas, each in its colour, with a legend by number. "
    "Right-click the table's header to add columns with each run's law, solver, gain, h, vmax, l1, l2 and start."
)
READOUTS = (
    "The strip above the canvas shows t, q1, q2, |δ|, |sin q2| and the law of the running run (or the last sample "
    "of the selected one), and x, y and r = √(x² + y²) of the pointer while it is over the canvas, in metres."
)


def error_rows() -> list[tuple[str, str, str]]:
    """``(code, what it means, what you can do)`` for every code of :data:`core.ERROR_CLASSES`, in its order."""
    rows = []
    for code, error_class in ERROR_CLASSES.items():
        meaning, remedy = ERROR_HELP.get(code, ((error_class.__doc__ or code).strip(), "see the message"))
        rows.append((code, meaning, remedy))
    return rows


# *words*: the opening star not after a letter (or a combining mark, as in ẋ*), the closing one not before one.
_EMPHASIS = re.compile(r"(?<![\w\u0300-\u036f])\*(?=\S)([^*]+?)(?<=\S)\*(?![\w\u0300-\u036f])")


def inline(text: str) -> str:
    """``text`` as HTML: escaped, with the docs' `code` and *emphasis* marks.

    A star right after a letter is the reference's mark (x*, dx*/dt, ẋ*), never emphasis.

    Example:
        >>> inline("use `NO_PLOT` (see *Stability*) & more")
        'use <code>NO_PLOT</code> (see <i>Stability</i>) &amp; more'
        >>> inline("dx*/dt − K (x − x*), in *View*")
        'dx*/dt − K (x − x*), in <i>View</i>'
    """
    escaped = html.escape(text, quote=False)
    escaped = re.sub(r"`([^`]+)`", r"<code>\1</code>", escaped)
    return re.sub(_EMPHASIS, r"<i>\1</i>", escaped)


def _table(header: Sequence[str], rows: Sequence[Sequence[str]], code_column: bool = False) -> str:
    head = "".join(f"<th align='left'>{html.escape(cell)}</th>" for cell in header)
    body = []
    for row in rows:
        cells = [f"<code>{html.escape(row[0])}</code>" if code_column else inline(row[0])]
        cells += [inline(cell) for cell in row[1:]]
        body.append("<tr>" + "".join(f"<td valign='top'>{cell}</td>" for cell in cells) + "</tr>")
    return f"<table border='1' cellspacing='0' cellpadding='3'><tr>{head}</tr>{''.join(body)}</table>"


def guide_html(shortcuts: Sequence[tuple[str, str]]) -> str:
    """The whole guide; ``shortcuts`` is ``(command, keys)`` for each of the window's actions that has keys."""
    modes = [(f"{title} ({mode.value})", what) for mode, title, what in MODES]
    parts = [
        "<h2>twolink guide</h2>",
        "<h3>The three modes</h3>",
        _table(("mode", "what to do"), modes),
        "<h3>The control law</h3>",
        f"<p>{inline(CONTROL_LAW)}</p>",
        "<h3>Three laws</h3>",
        f"<p>{inline(LAWS_INTRO)}</p>",
        _table(("law", "dq/dt", "defined", "what to expect"), LAWS),
        f"<p>{inline(LESSON)}</p>",
        "<h3>What the law is doing</h3>",
        f"<p>{inline(LAW_TERMS)}</p>",
        "<h3>Stability</h3>",
        f"<p>{inline(STABILITY)}</p>",
        "<h3>Undo and Clear</h3>",
        f"<p>{inline(EDITING)}</p>",
        "<h3>Readouts</h3>",
        f"<p>{inline(READOUTS)}</p>",
        "<h3>Comparing runs</h3>",
        f"<p>{inline(COMPARING)}</p>",
        "<h3>Error codes</h3>",
        "<p>Every problem is shown as one of these codes, with a sentence saying what is wrong. "
        "A run that fails keeps what it computed, with the code as its status in the runs table.</p>",
        _table(("code", "what it means", "what you can do"), error_rows(), code_column=True),
        "<h3>Keyboard shortcuts</h3>",
        _table(("command", "keys"), [(html_free(command), keys) for command, keys in shortcuts]),
    ]
    return "\n".join(parts)


def html_free(text: str) -> str:
    """A menu text without its ``&`` mnemonic marks ("&File" → "File", "&&" → "&")."""
    return re.sub(r"&(.)", r"\1", text)
