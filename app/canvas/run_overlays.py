"""Runs drawn over each other on the canvas: each run's reference, trace and links in its own colour, the run in focus
over the others, and a legend of what tells them apart."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from PySide6.QtCore import QRectF, Qt
from PySide6.QtGui import QPainter, QPen
from PySide6.QtWidgets import QGraphicsItem

import numpy as np
import pyqtgraph as pg
from pyqtgraph.graphicsItems.LegendItem import ItemSample

from app.model.colours import RGB, lighter, link_colour, run_colour
from core import ArmModel

#: The legend lists at most this many rows; beyond, its last row says how many more runs are drawn.
LEGEND_ROWS = 10
#: Where the legend stands from the plot's bottom-right corner, in pixels: clear of the law's toggle button
#: floating in that corner (its height and margins), and of the check note, which floats at the top.
LEGEND_OFFSET = (-10, -48)
#: Width 1, however many runs: an antialiased long trace costs several times more to paint at width 2.
TRACE_WIDTH = 1
#: A compared run's reference: a band in its colour made lighter (this far toward white), wider than its trace, which
#: runs along it where the arm tracks it: where the arm is off its path the band shows on its own. Wide enough to hide
#: the red preview of the panel's signal under it. A run shown alone keeps the canvas's red reference.
REFERENCE_LIGHTENING = 0.55
REFERENCE_WIDTH = 2.5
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
    """What the canvas draws of one finished run: its number (hence colour), its trace, its links or ``None``, the
    reference it was asked to follow, and its legend label."""

    number: int
    trace: Curve
    links: tuple[list[float], list[float]] | None
    reference: Curve = (np.empty(0), np.empty(0))
    label: str = ""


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
    """A reference, a trace and a links item drawing one run, reused from selection to selection."""

    def __init__(self, trace: pg.PlotDataItem, links: pg.PlotDataItem, reference: pg.PlotDataItem) -> None:
        self.trace = trace
        self.links = links
        self.reference = reference
        self.number: int | None = None
        self._style: tuple[RGB, bool] | None = None

    def colour(self, number: int, alone_reference: QPen | None = None) -> None:
        """Draw in run ``number``'s colour, its reference too unless ``alone_reference`` is its pen (the pens change
        only when the colour or the reference's pen does)."""
        style = (run_colour(number), alone_reference is None)
        if style != self._style:
            self.trace.setPen(pg.mkPen(run_colour(number), width=TRACE_WIDTH))
            self.links.setPen(pg.mkPen(link_colour(number), width=LINK_WIDTH))
            self.links.setSymbolBrush(pg.mkBrush(link_colour(number)))
            band = pg.mkPen(lighter(run_colour(number), REFERENCE_LIGHTENING), width=REFERENCE_WIDTH)
            self.reference.setPen(band if alone_reference is None else alone_reference)
            self._style = style
        self.number = number

    def hide(self) -> None:
        self.trace.setData([], [])
        self.reference.setData([], [])
        self.links.hide()


class RunOverlays:
    """The finished runs on the canvas, one pool slot each. The first slot is the canvas's own reference, trace and
    links, drawn over the other slots': the running run draws into it, and so does the run in focus, whose arm the
    playhead moves. More slots are made when more runs are selected than ever before, and kept: a smaller selection
    empties the slots it does not use. A run shown alone keeps the reference's own pen (``reference``'s)."""

    def __init__(
        self, plot: pg.PlotItem, trace: pg.PlotDataItem, links: pg.PlotDataItem, reference: pg.PlotDataItem
    ) -> None:
        self._plot = plot
        self._alone_reference = QPen(reference.opts["pen"])
        self._slots = [_Slot(trace, links, reference)]
        self.legend = pg.LegendItem(offset=LEGEND_OFFSET, sampleType=RunSample, labelTextColor="k")
        self.legend.setObjectName("runsLegend")
        self.legend.setBrush(pg.mkBrush(255, 255, 255, 225))
        self.legend.setPen(pg.mkPen(190, 190, 190))
        self.legend.setParentItem(plot.getViewBox())
        self.legend.setZValue(1000)
        # The "+ N more" row's sample: an item never drawn, with no pen, so the row has no bar.
        self._more = pg.PlotDataItem(pen=None)
        self._legend_rows: tuple[tuple[int, str, int], ...] = ()
        # The drawn runs' numbers in table order, and the slot each is drawn in.
        self._order: list[int] = []
        self._slot_of: dict[int, _Slot] = {}
        self._cache_mode = QGraphicsItem.CacheMode.NoCache
        self.legend.hide()

    def drawn(self) -> list[tuple[int, pg.PlotDataItem, pg.PlotDataItem]]:
        """The runs drawn now, in table order: each one's number, trace item and links item."""
        return [(number, self._slot_of[number].trace, self._slot_of[number].links) for number in self._order]

    def reference_of(self, number: int) -> pg.PlotDataItem:
        """The item drawing the reference of run ``number``, one of those drawn now."""
        return self._slot_of[number].reference

    def legend_texts(self) -> list[str]:
        """The legend's rows as text ("run 3 · K = 3 1/s", ...), empty when it is hidden."""
        if not self.legend.isVisible():
            return []
        return [label.text for _, label in self.legend.items]

    def show(self, drawings: Sequence[RunDrawing], focus: int | None = None) -> None:
        """Draw these runs (in table order), each in its colour, the one numbered ``focus`` in the first slot, over
        the others, with a legend of their labels when there are two or more; nothing else."""
        while len(self._slots) < len(drawings):
            self._slots.append(self._new_slot())
        # Focus first: the playhead moves the first slot's arm.
        ordered = sorted(drawings, key=lambda drawing: drawing.number != focus)
        alone_reference = self._alone_reference if len(drawings) == 1 else None
        self._slot_of = {}
        for slot, drawing in zip(self._slots, ordered, strict=False):
            slot.colour(drawing.number, alone_reference)
            slot.trace.setData(*drawing.trace, connect="finite")
            slot.reference.setData(*drawing.reference, connect="finite")
            if drawing.links is None:
                slot.links.hide()
            else:
                slot.links.setData(*drawing.links)
                slot.links.show()
            self._slot_of[drawing.number] = slot
        for slot in self._slots[len(drawings) :]:
            slot.hide()
        self._order = [drawing.number for drawing in drawings]
        self._show_legend([(d.number, d.label or f"run {d.number}") for d in drawings] if len(drawings) > 1 else [])

    def colour_running(self, number: int) -> None:
        """The run about to go draws into the first slot, in its colour; the other runs' drawings go."""
        first = self._slots[0]
        first.colour(number, self._alone_reference)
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
            slot.reference.curve.setCacheMode(self._cache_mode)

    def _new_slot(self) -> _Slot:
        first = self._slots[0]
        trace = pg.PlotDataItem(connect="finite")
        trace.setSkipFiniteCheck(True)
        reference = pg.PlotDataItem(connect="finite")
        if len(self._slots) < CACHED_SLOTS:
            trace.curve.setCacheMode(self._cache_mode)
            reference.curve.setCacheMode(self._cache_mode)
        links = pg.PlotDataItem(symbol="o", symbolSize=JOINT_SIZE, symbolPen=None)
        # The run in focus on top: the other runs' references and traces under its reference (compared runs often
        # follow the same path), every trace under every arm, and the first slot's arm (the running run's, or the
        # one the playhead moves) over the others, which may stand at the same pose.
        reference.setZValue(first.reference.zValue() - 0.4)
        trace.setZValue(first.reference.zValue() - 0.2)
        links.setZValue((first.trace.zValue() + first.links.zValue()) / 2)
        for item in (reference, trace, links):
            self._plot.addItem(item)
        return _Slot(trace, links, reference)

    def _show_legend(self, labelled: list[tuple[int, str]]) -> None:
        """One row per run ``(number, label)`` in table order (the first LEGEND_ROWS - 1 of them when there are more,
        and a count).

        Rebuilt only when the runs listed, their labels or their slots change: a row's bar takes its slot's colour.
        """
        shown = labelled if len(labelled) <= LEGEND_ROWS else labelled[: LEGEND_ROWS - 1]
        more = len(labelled) - len(shown)
        rows = tuple((number, label, id(self._slot_of[number])) for number, label in shown) + ((more, "", 0),)
        if rows != self._legend_rows:
            self._legend_rows = rows
            legend = self.legend
            legend.clear()
            for number, label in shown:
                legend.addItem(self._slot_of[number].trace, label)
            if more:
                legend.addItem(self._more, f"+ {more} more runs")
        self.legend.setVisible(bool(labelled))
