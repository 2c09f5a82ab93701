"""No drawn stroke is lost, with real mouse and key events: the issue's case of a start offset by (0.45, -0.55) m."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt

import numpy as np
import pytest

from tests.app.helpers import (
    DrivenClock,
    choose,
    curve_length,
    draw,
    edit,
    finite,
    pixel_size,
    run_to_end,
    set_mode,
    start_combo,
    table_numbers,
    type_into,
    undo,
)

# Pressed at (1.3, 0), the offset asks the tip to start at (1.75, -0.55), r = 1.83: outside the ring (< 1.8).
OUT = [(1.3, 0.02 * k) for k in range(10)]
# Pressed at (0, 1): the tip starts at (0.45, 0.45), inside.
INSIDE = [(0.02 * k, 1.0) for k in range(10)]
# Pressed at (1, -0.9): the tip at (1.45, -1.45), r = 2.05.
OUT_TOO = [(1.0, -0.9 + 0.02 * k) for k in range(10)]
FIRST = "FIRST_POINT_NOT_REACHABLE_ERROR"


@pytest.fixture
def offset_window(make_window, qtbot):
    """Draw, then simulate, as fast as possible, Start offset by (0.45, -0.55) m typed in the panel; active for keys."""
    clock = DrivenClock()
    window = make_window(clock)
    with qtbot.waitActive(window):
        window.activateWindow()
    set_mode(window, "OFFLINE_MANUAL")
    choose(window.controls.speed_combo, math.inf)
    choose(start_combo(window), "offset")
    type_into(qtbot, edit(window, "startDxEdit"), "0.45")
    type_into(qtbot, edit(window, "startDyEdit"), "-0.55")
    assert window.model.parameters.start.pose().offset == (0.45, -0.55)
    return window, clock


def test_an_unreachable_start_is_coloured_and_named_before_run(offset_window):
    """On the stroke, from its first point to the offset start, and in the note; Run itself stays allowed."""
    window, clock = offset_window
    draw(window, clock, OUT, seconds_per_point=0.1)
    draw(window, clock, INSIDE, seconds_per_point=0.1)
    canvas = window.canvas
    pixel = pixel_size(canvas)
    # The way from the stroke's first point to where the offset puts the tip, in the ring's-out colour.
    out_x, out_y = finite(canvas.unreachable_segments)
    assert out_x.size == 2
    assert (out_x[0], out_y[0]) == pytest.approx(OUT[0], abs=pixel)
    assert (out_x[1], out_y[1]) == pytest.approx((OUT[0][0] + 0.45, OUT[0][1] - 0.55), abs=pixel)
    marked_x, marked_y = canvas.violation_marker.getData()
    assert len(marked_x) == 1 and (marked_x[0], marked_y[0]) == pytest.approx(OUT[0], abs=pixel)
    note = window.check_note.text()
    assert note.startswith("Stroke 1: starts at (1.75, -0.55), outside the ring (offset (0.45, -0.55) m")
    assert f"Run will stop at t = 0.00 s with {FIRST}" in note and "Stroke 2" not in note
    assert window.commands.run.isEnabled()  # said before Run: Run itself is still allowed


def test_every_stroke_stays_a_row_and_ctrl_z_brings_them_back(offset_window, qtbot):
    """Every error is told, the last naming both strokes that could not run."""
    window, clock = offset_window
    for points in (OUT, INSIDE, OUT_TOO):
        draw(window, clock, points, seconds_per_point=0.1)
    strokes = window.model.pending.strokes
    reported: list[tuple[str, str]] = []
    window.messages.error_reported.connect(lambda code, message: reported.append((code, message)))

    run_to_end(window)
    table = window.runs_table.table_model
    assert table_numbers(window) == ["1", "2", "3"]
    statuses = [table.run(row).result.status for row in range(3)]
    assert statuses == [FIRST, "ok", FIRST]
    assert table.data(table.index(0, 2)) == "0"  # no samples, its error as its status
    assert "outside the reachable ring" in table.data(table.index(0, 5), Qt.ItemDataRole.ToolTipRole)
    # Every error is told, and the last word names both strokes that could not run.
    assert [code for code, _ in reported] == [FIRST, FIRST, FIRST]
    code, message = reported[-1]
    assert message.startswith("2 of 3 strokes could not run to the end: stroke 1 (run 1) FIRST_POINT_NOT_REACHABLE")
    assert "stroke 3 (run 3)" in message
    assert "2 of 3 strokes" in window.banner.text_label.text() and window.banner.isVisible()
    assert "2 of 3 strokes" in window.statusBar().currentMessage()
    # The three runs are shown, each with its whole stroke: the ones that never started too.
    assert window.model.selection.numbers == (1, 2, 3)
    # Each drawn in its run's colour.
    references = [window.canvas.overlays.reference_of(number).getData() for number in (1, 2, 3)]
    reference_x, reference_y = (np.concatenate([curve[axis] for curve in references]) for axis in (0, 1))
    pixel = pixel_size(window.canvas)
    for points in (OUT, OUT_TOO):
        near = np.hypot(reference_x - points[-1][0], reference_y - points[-1][1])
        assert np.nanmin(near) <= pixel

    assert window.commands.undo.isEnabled() and window.commands.undo.text() == "Undo Run 3 strokes"
    undo(qtbot, window)
    assert table_numbers(window) == [] and window.model.pending.strokes == strokes
    assert curve_length(window.canvas.pending_references) > 0
    assert "Stroke 1: starts at (1.75, -0.55)" in window.check_note.text()
    assert "Stroke 3: starts at (1.45, -1.45)" in window.check_note.text()
