"""One exported frame: the arm canvas with, each optional, a caption above it (run, law, K, t) and a δ plot beneath."""

from __future__ import annotations

import math
from dataclasses import dataclass

from PySide6.QtCore import QSize, Qt
from PySide6.QtGui import QColor, QFont, QPalette, QPixmap
from PySide6.QtWidgets import QLabel, QWidget

import numpy as np
import pyqtgraph as pg

from app.canvas.canvas import ArmCanvas
from app.model import Run
from app.model.law_choice import law_text
from app.plots.plots import CURSOR_COLOR, FIRST_COLOR, SECOND_COLOR
from core import RunResult
from core.checks import shown

#: The δ plot's share of the frame's height, and the least it gets.
DELTA_PLOT_SHARE = 0.3
MIN_DELTA_PLOT_HEIGHT = 80
#: A frame this high at the least has room for the δ plot and an arm worth seeing above it.
MIN_HEIGHT_WITH_DELTA_PLOT = 200
#: Points of each δ curve at the most (the curves grow frame by frame; each frame adds its own sample exactly).
DELTA_PLOT_POINTS = 2000
CAPTION_TEXT_COLOR = "#202020"


@dataclass(frozen=True)
class FrameExtras:
    """What a frame shows besides the canvas."""

    caption: bool = True
    delta_plot: bool = False


def frame_caption(run: Run, t: float) -> str:
    """The caption of ``run``'s frame at time ``t``: its number, its law and gain (from its parameters), the time.

    Runs without recorded parameters fall back on what their result says; what neither says is left out.
    """
    parameters = run.parameters
    law = parameters.law if parameters is not None else run.result.law
    gain = parameters.gain if parameters is not None else run.result.gain
    parts = [f"Run {run.number}"]
    if law is not None:
        parts.append(law_text(law))
    if math.isfinite(gain):
        parts.append(f"K = {gain:g} s⁻¹")
    parts.append(f"t = {shown(t, 3)} s")
    return "  ·  ".join(parts)


def caption_pixels(height: int) -> int:
    """The caption's font size in pixels for a frame ``height`` px high: readable small, not shouting large."""
    return max(11, min(28, round(height / 28)))


class DeltaPlot(pg.PlotWidget):
    """δx and δy of a run against time, drawn up to a sample with a cursor there; the axes fixed to the whole run."""

    def __init__(self, result: RunResult, parent: QWidget | None = None) -> None:
        super().__init__(parent, background="w")
        self.setObjectName("frameDeltaPlot")
        self.result = result
        plot = self.getPlotItem()
        plot.setMenuEnabled(False)
        plot.hideButtons()
        plot.showGrid(x=True, y=True, alpha=0.25)
        for name in ("left", "bottom"):
            axis = plot.getAxis(name)
            axis.setPen(pg.mkPen("k"))
            axis.setTextPen(pg.mkPen("k"))
            # Tiny errors read 2e-05 m, as in the window's plot: never a prefix that changes with the run.
            axis.enableAutoSIPrefix(False)
        plot.setLabel("left", "δ (m)")
        plot.setLabel("bottom", "t (s)")
        view = plot.getViewBox()
        view.setMouseEnabled(x=False, y=False)
        view.disableAutoRange()
        # Inside the plot, top right: a legend beside it would take width from the curves.
        legend = plot.addLegend(offset=(-6, 4), labelTextColor="k", brush=pg.mkBrush(255, 255, 255, 220))
        self.dx_curve = plot.plot(pen=pg.mkPen(FIRST_COLOR), name="δx")
        self.dy_curve = plot.plot(pen=pg.mkPen(SECOND_COLOR), name="δy")
        legend.setZValue(50)
        self.cursor = pg.InfiniteLine(angle=90, pen=pg.mkPen(CURSOR_COLOR))
        plot.addItem(self.cursor, ignoreBounds=True)
        self._stride = max(1, math.ceil(len(result) / DELTA_PLOT_POINTS))
        self._set_ranges()

    def _set_ranges(self) -> None:
        t, dx, dy = self.result.t, self.result.dx, self.result.dy
        plot = self.getPlotItem()
        if t.size:
            plot.setXRange(float(t[0]), float(t[-1]) if t[-1] > t[0] else float(t[0]) + 1.0, padding=0.0)
        values = np.concatenate([dx[np.isfinite(dx)], dy[np.isfinite(dy)], [0.0]])
        low, high = float(values.min()), float(values.max())
        margin = 0.08 * (high - low) if high > low else 1e-6
        plot.setYRange(low - margin, high + margin, padding=0.0)

    def show_until(self, index: int) -> None:
        """The curves from the first sample to sample ``index``, the cursor at its time."""
        result, stride = self.result, self._stride
        t = np.append(result.t[: index + 1 : stride], result.t[index])
        self.dx_curve.setData(t, np.append(result.dx[: index + 1 : stride], result.dx[index]), connect="finite")
        self.dy_curve.setData(t, np.append(result.dy[: index + 1 : stride], result.dy[index]), connect="finite")
        self.cursor.setValue(float(result.t[index]))


class FrameView(QWidget):
    """The hidden widget an export grabs for each frame: caption, ``canvas`` and δ plot stacked in ``size`` px."""

    def __init__(self, canvas: ArmCanvas, run: Run, size: QSize, extras: FrameExtras) -> None:
        super().__init__()
        self.setObjectName("frameView")
        self.run = run
        palette = self.palette()
        palette.setColor(QPalette.ColorRole.Window, QColor("white"))
        self.setPalette(palette)
        self.setAutoFillBackground(True)
        self.canvas = canvas
        canvas.setParent(self)
        self.caption: QLabel | None = None
        if extras.caption:
            self.caption = QLabel(self)
            self.caption.setObjectName("frameCaption")
            font = QFont(self.caption.font())
            font.setPixelSize(caption_pixels(size.height()))
            self.caption.setFont(font)
            self.caption.setAlignment(Qt.AlignmentFlag.AlignLeft | Qt.AlignmentFlag.AlignVCenter)
            self.caption.setStyleSheet(f"color: {CAPTION_TEXT_COLOR}; background: white; padding-left: 6px;")
        self.delta_plot = DeltaPlot(run.result, self) if extras.delta_plot else None
        self.resize(size)
        self._place(size)

    def _place(self, size: QSize) -> None:
        width, height = size.width(), size.height()
        top = 0
        if self.caption is not None:
            top = self.caption.fontMetrics().height() + 8
            self.caption.setGeometry(0, 0, width, top)
        bottom = 0
        if self.delta_plot is not None:
            bottom = max(MIN_DELTA_PLOT_HEIGHT, round(height * DELTA_PLOT_SHARE))
            self.delta_plot.setGeometry(0, height - bottom, width, bottom)
        self.canvas.setGeometry(0, top, width, max(1, height - top - bottom))

    def show_sample(self, index: int) -> None:
        """The caption and the δ plot at the run's sample ``index`` (the canvas is drawn by the export)."""
        if self.caption is not None:
            self.caption.setText(frame_caption(self.run, float(self.run.result.t[index])))
        if self.delta_plot is not None:
            self.delta_plot.show_until(index)

    def grab_frame(self) -> QPixmap:
        """The frame as drawn now."""
        return self.grab()
