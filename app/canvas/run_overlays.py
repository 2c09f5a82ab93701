"""Runs drawn over each other on the canvas: each run's trace and links in its own colour, and a legend by run number."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from PySide6.QtCore import QRectF, Qt
from PySide6.QtGui import QPainter
from PySide6.QtWidgets import QGraphicsItem

import numpy as np
import pyqtgraph as pg
from pyqtgraph.graphicsItems.LegendItem import ItemSample

from app.model.colours import link_colour, run_colour
from core import ArmModel

#: The legend lists at most this many rows; beyond, its last row says how many more runs are drawn.
LEGEND_ROWS = 10
#: Where the legend stands from the plot's bottom-right corner, in pixels: clear of the law's toggle button
#: floating in that corner (its height and margins), and of the check note, which floats at the top.
LEGEND_OFFSET = (-10, -48)
#: Width 1, however many runs: an antialiased long trace costs several times more to paint at width 2.
TRACE_WIDTH = 1
#: At most this many slots keep their trace as a pixmap while still (each pixmap is up to the canvas's size).
CACHED_SLOTS = 8
LINK_WIDTH = 3
JOINT_SIZE = 9

Curve = tuple[np.ndarray, np.ndarray]


def link_points(arm: ArmModel, q1: float, q2: float) -> tuple[list[float], list[float]]:
    """The links of ``arm`` at ``(q1, q2)`` as one curve: the polyline of its joint positions, base to tip."""
    joints = arm.joint_positions(q1, q2)
    return joints[:, 0].tolist(), joints[:, 1].tolist()


@dataclass(frozen=True)
class RunDrawing:
    """What the canvas draws of one finished run: its number (hence colour), its trace, and its links or ``None``."""

    number: int
    trace: Curve
    links: tuple[list[float], list[float]] | None


class RunSample(ItemSample):
    """A legend sample: a thick bar in the run's colour (a width-1 trace would be too thin to tell apart).

    Unlike pyqtgraph's sample, a click does not hide the run: what is drawn is what is selected.
    """

    def paint(self, painter: QPainter, *args: object) -> None:
        pen = self.item.opts.get("pen")
        if pen is None:
            return
        painter.setPen(Qt.PenStyle.NoPen)
        painter.setBrush(pg.mkPen(pen).color())
        painter.drawRoundedRect(QRectF(1, 8, 20, 6), 2, 2)

    def mouseClickEvent(self, event: object) -> None:
        event.ignore()  # type: ignore[attr-defined]


class _Slot:
    """A trace and a links item drawing one run, reused from selection to selection."""

    def __init__(self, trace: pg.PlotDataItem, links: pg.PlotDataItem) -> None:
        self.trace = trace
        self.links = links
        self.number: int | None = None

    def colour(self, number: int) -> None:
        """Draw in run ``number``'s colour (the pens change only when the colour does)."""
        if self.number is None or run_colour(number) != run_colour(self.number):
            self.trace.setPen(pg.mkPen(run_colour(number), width=TRACE_WIDTH))
            lighter = link_colour(number)
            self.links.setPen(pg.mkPen(lighter, width=LINK_WIDTH))
            self.links.setSymbolBrush(pg.mkBrush(lighter))
        self.number = number

    def hide(self) -> None:
        self.trace.setData([], [])
        self.links.hide()


class RunOverlays:
    """The finished runs on the canvas, one pool slot each. The first slot is the canvas's own trace and links: the
    running run draws into it, and so does the run in focus, whose arm the playhead moves. More slots are made
    when more runs are selected than ever before, and kept: a smaller selection empties the slots it does not use."""

    def __init__(self, plot: pg.PlotItem, trace: pg.PlotDataItem, links: pg.PlotDataItem) -> None:
        self._plot = plot
        self._slots = [_Slot(trace, links)]
        self.legend = pg.LegendItem(offset=LEGEND_OFFSET, sampleType=RunSample, labelTextColor="k")
        self.legend.setObjectName("runsLegend")
        self.legend.setBrush(pg.mkBrush(255, 255, 255, 225))
        self.legend.setPen(pg.mkPen(190, 190, 190))
        self.legend.setParentItem(plot.getViewBox())
        self.legend.setZValue(1000)
        # The "+ N more" row's sample: an item never drawn, with no pen, so the row has no bar.
        self._more = pg.PlotDataItem(pen=None)
        self._legend_rows: tuple[tuple[int, int], ...] = ()
        # The drawn runs' numbers in table order, and the slot each is drawn in.
        self._order: list[int] = []
        self._slot_of: dict[int, _Slot] = {}
        self._cache_mode = QGraphicsItem.CacheMode.NoCache
        self.legend.hide()

    def drawn(self) -> list[tuple[int, pg.PlotDataItem, pg.PlotDataItem]]:
        """The runs drawn now, in table order: each one's number, trace item and links item."""
        return [(number, self._slot_of[number].trace, self._slot_of[number].links) for number in self._order]

    def legend_texts(self) -> list[str]:
        """The legend's rows as text ("Run 3", ...), empty when it is hidden."""
        if not self.legend.isVisible():
            return []
        return [label.text for _, label in self.legend.items]

    def show(self, drawings: Sequence[RunDrawing], focus: int | None = None) -> None:
        """Draw these runs (in table order), each in its colour, the one numbered ``focus`` in the first slot,
        with a legend when there are two or more; nothing else."""
        while len(self._slots) < len(drawings):
            self._slots.append(self._new_slot())
        # Focus first: the playhead moves the first slot's arm.
        ordered = sorted(drawings, key=lambda drawing: drawing.number != focus)
        self._slot_of = {}
        for slot, drawing in zip(self._slots, ordered, strict=False):
            slot.colour(drawing.number)
            slot.trace.setData(*drawing.trace, connect="finite")
            if drawing.links is None:
                slot.links.hide()
            else:
                slot.links.setData(*drawing.links)
                slot.links.show()
            self._slot_of[drawing.number] = slot
        for slot in self._slots[len(drawings) :]:
            slot.hide()
        self._order = [drawing.number for drawing in drawings]
        self._show_legend(self._order if len(drawings) > 1 else [])

    def colour_running(self, number: int) -> None:
        """The run about to go draws into the first slot, in its colour; the other runs' drawings go."""
        first = self._slots[0]
        first.colour(number)
        for slot in self._slots[1:]:
            slot.hide()
        self._order = [number]
        self._slot_of = {number: first}
        self._show_legend([])

    def clear(self) -> None:
        """No run drawn, no legend."""
        self.show([])

    def set_still(self, still: bool) -> None:
        """Keep the other slots' traces as pixmaps while nothing but the arm moves (the first slot's is the
        canvas's to cache), so scrubbing a compared run repaints only the arm."""
        self._cache_mode = QGraphicsItem.CacheMode.DeviceCoordinateCache if still else QGraphicsItem.CacheMode.NoCache
        for slot in self._slots[1:CACHED_SLOTS]:
            slot.trace.curve.setCacheMode(self._cache_mode)

    def _new_slot(self) -> _Slot:
        first = self._slots[0]
        trace = pg.PlotDataItem(connect="finite")
        trace.setSkipFiniteCheck(True)
        if len(self._slots) < CACHED_SLOTS:
            trace.curve.setCacheMode(self._cache_mode)
        links = pg.PlotDataItem(symbol="o", symbolSize=JOINT_SIZE, symbolPen=None)
        # Every trace under every arm, as the first slot's are; the first slot's arm (the running run's, or the
        # one the playhead moves) over the others, which may stand at the same pose.
        trace.setZValue(first.trace.zValue())
        links.setZValue((first.trace.zValue() + first.links.zValue()) / 2)
        self._plot.addItem(trace)
        self._plot.addItem(links)
        return _Slot(trace, links)

    def _show_legend(self, numbers: list[int]) -> None:
        """One row per run in table order (the first LEGEND_ROWS - 1 of them when there are more, and a count).

        Rebuilt only when the runs listed or their slots change: a row's bar takes its slot's colour.
        """
        shown = numbers if len(numbers) <= LEGEND_ROWS else numbers[: LEGEND_ROWS - 1]
        more = len(numbers) - len(shown)
        rows = tuple((number, id(self._slot_of[number])) for number in shown) + ((more, 0),)
        if rows != self._legend_rows:
            self._legend_rows = rows
            legend = self.legend
            legend.clear()
            for number in shown:
                legend.addItem(self._slot_of[number].trace, f"Run {number}")
            if more:
                legend.addItem(self._more, f"+ {more} more runs")
        self.legend.setVisible(bool(numbers))
