"""Time plots of one run: the tracking error δx, δy and the joint angles q1, q2 against t, on a shared time axis."""

from __future__ import annotations

import math

from PySide6.QtGui import QColor
from PySide6.QtWidgets import QWidget

import numpy as np
import pyqtgraph as pg

from app.decimation import DecimatedSeries
from app.envelope import DeltaEnvelope
from core import RunResult, SampleBlock

FIRST_COLOR = QColor(30, 90, 220)
SECOND_COLOR = QColor(230, 110, 0)
# While a run goes each curve keeps at most this many points (the stride doubles beyond).
LIVE_POINTS = 6000
# A range grows by this factor when the data leave it, so it changes rarely while a run goes.
RANGE_GROWTH = 1.5
# Pixels right of each plot for its legend (two short names stacked).
LEGEND_WIDTH = 52
# Each plot is at least this tall, so its tick labels never overlap (the canvas gives way).
MIN_PLOT_HEIGHT = 90


class _GrowingRange:
    """A view range that only grows, in steps, to hold the data seen so far."""

    def __init__(self) -> None:
        self.low = math.inf
        self.high = -math.inf
        self.shown: tuple[float, float] | None = None

    def include(self, low: float, high: float) -> tuple[float, float] | None:
        """Widen by the data ``low..high``; returns the new range to show when it must change."""
        self.low = min(self.low, low)
        self.high = max(self.high, high)
        if self.shown is not None and self.shown[0] <= self.low and self.high <= self.shown[1]:
            return None
        middle = 0.5 * (self.low + self.high)
        half = 0.5 * (self.high - self.low) * RANGE_GROWTH
        # A flat signal still needs a visible band around it.
        half = max(half, 1e-12, 1e-6 * abs(middle))
        self.shown = (middle - half, middle + half)
        return self.shown


class TimePlots(pg.GraphicsLayoutWidget):
    """Two plots linked on t: δx and δy (m) above, q1 and q2 (rad) below; updated each frame while a run goes."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("timePlots")
        self.setBackground("w")
        self.error_plot = self.addPlot(row=0, col=0)
        self.joint_plot = self.addPlot(row=1, col=0)
        self.joint_plot.setXLink(self.error_plot)
        self.error_plot.setLabel("left", "δ", units="m")
        self.joint_plot.setLabel("left", "q", units="rad")
        self.joint_plot.setLabel("bottom", "t", units="s")
        self.setMinimumHeight(2 * MIN_PLOT_HEIGHT + 30)
        # Both plots share t: the same tick labels on both, in seconds, never "ms" on one only. δ stays
        # in metres too (tiny values read 2e-12): an SI prefix would jump from fm to pm as a run plays.
        for plot in (self.error_plot, self.joint_plot):
            plot.getAxis("bottom").enableAutoSIPrefix(False)
            plot.getAxis("left").enableAutoSIPrefix(False)
        for plot in (self.error_plot, self.joint_plot):
            plot.showGrid(x=True, y=True, alpha=0.25)
            plot.setMenuEnabled(False)
            # The "A" button (shown on hover) puts the view back where the app placed it: pyqtgraph's
            # own auto range would fit only the points clipped to the zoomed view.
            plot.showButtons()
            plot.autoBtn.clicked.disconnect()
            plot.autoBtn.clicked.connect(lambda _button: self.reset_view())
            plot.getViewBox().disableAutoRange()
            for name in ("left", "bottom"):
                axis = plot.getAxis(name)
                axis.setPen(pg.mkPen("k"))
                axis.setTextPen(pg.mkPen("k"))
            self._add_legend_beside(plot)
        self.dx_curve = self.error_plot.plot(pen=pg.mkPen(FIRST_COLOR, width=1), name="δx")
        self.dy_curve = self.error_plot.plot(pen=pg.mkPen(SECOND_COLOR, width=1), name="δy")
        self.q1_curve = self.joint_plot.plot(pen=pg.mkPen(FIRST_COLOR, width=1), name="q1")
        self.q2_curve = self.joint_plot.plot(pen=pg.mkPen(SECOND_COLOR, width=1), name="q2")
        self._curves = (self.dx_curve, self.dy_curve, self.q1_curve, self.q2_curve)
        self.envelope = DeltaEnvelope(self.error_plot)  # |δ| and its ideal decay, for a run started off its path
        for curve in self._curves:
            curve.setSkipFiniteCheck(True)
        self._buffer = DecimatedSeries(5, LIVE_POINTS)
        self._time_end = 1.0
        self._error_range = _GrowingRange()
        self._joint_range = _GrowingRange()
        self._fixed_end: float | None = None
        # The ranges the app last set (t, then δ and q), which reset_view returns to.
        self._home: dict[str, tuple[float, float]] = {}

    @staticmethod
    def _add_legend_beside(plot: pg.PlotItem) -> None:
        """The legend in a margin right of the data, never over a curve."""
        # An empty right axis reserves the margin; the legend floats in it.
        plot.showAxis("right")
        margin = plot.getAxis("right")
        margin.setStyle(showValues=False, tickLength=0)
        margin.setPen(pg.mkPen(None))
        margin.setWidth(LEGEND_WIDTH)
        legend = pg.LegendItem(labelTextColor="k", labelTextSize="8pt", verSpacing=-4, colCount=1)
        legend.setParentItem(plot)
        legend.anchor(itemPos=(1, 0), parentPos=(1, 0), offset=(0, 2))
        plot.legend = legend  # where plot(name=...) adds its entry

    def begin_run(self, t_start: float, t_end: float | None = None) -> None:
        """Clear the plots for a new run; ``t_end`` (when known) fixes the time axis for the whole run."""
        self._set_downsampling(False)
        self._buffer.clear()
        for curve in self._curves:
            curve.setData([], [])
        self._error_range = _GrowingRange()
        self._joint_range = _GrowingRange()
        self._fixed_end = t_end
        end = t_end if t_end is not None and t_end > t_start else t_start + 1.0
        self._time_end = end
        self._set_time_range(t_start, end)

    def append(self, samples: SampleBlock) -> None:
        """Add the samples computed since the last frame and redraw."""
        if not len(samples):
            return
        self._buffer.append(samples.t, samples.dx, samples.dy, samples.q1, samples.q2)
        t = self._buffer.column(0)
        for index, curve in enumerate(self._curves, start=1):
            curve.setData(t, self._buffer.column(index))
        if self._fixed_end is None and float(samples.t[-1]) > self._time_end:
            start = float(t[0])
            self._time_end = start + RANGE_GROWTH * (float(samples.t[-1]) - start)
            self._set_time_range(start, self._time_end)
        shown = self._error_range.include(
            float(min(samples.dx.min(), samples.dy.min())), float(max(samples.dx.max(), samples.dy.max()))
        )
        if shown is not None:
            self._set_value_range("error", shown)
        top = self.envelope.follow(t, self._buffer.column(1), self._buffer.column(2))
        if top is not None and (shown := self._error_range.include(0.0, top)) is not None:
            self._set_value_range("error", shown)
        shown = self._joint_range.include(
            float(min(samples.q1.min(), samples.q2.min())), float(max(samples.q1.max(), samples.q2.max()))
        )
        if shown is not None:
            self._set_value_range("joint", shown)

    def show_run(self, run: RunResult | None) -> None:
        """Show every sample of a finished run (or nothing); pyqtgraph thins long runs per pixel column."""
        self._buffer.clear()
        top = self.envelope.show_run(run)
        if run is None or not len(run):
            for curve in self._curves:
                curve.setData([], [])
            return
        self._set_downsampling(True)
        for curve, values in zip(self._curves, (run.dx, run.dy, run.q1, run.q2), strict=True):
            curve.setData(run.t, values)
        self._fixed_end = None
        # A run that stopped at its first sample still gets a readable time axis.
        start, end = float(run.t[0]), float(max(run.t[-1], run.t[0] + 0.1))
        margin = 0.02 * (end - start)
        self._set_time_range(start - margin, end + margin)
        for name, series in (("error", (run.dx, run.dy)), ("joint", (run.q1, run.q2))):
            span = _GrowingRange()
            if name == "error" and top is not None:
                span.include(0.0, top)
            shown = span.include(float(min(s.min() for s in series)), float(max(s.max() for s in series)))
            if shown is not None:
                self._set_value_range(name, shown)

    def reset_view(self) -> None:
        """Undo a wheel zoom or a drag: back to the ranges the app set for the run shown."""
        if "t" in self._home:
            self.error_plot.setXRange(*self._home["t"], padding=0.0)
        for name, plot in (("error", self.error_plot), ("joint", self.joint_plot)):
            if name in self._home:
                plot.setYRange(*self._home[name], padding=0.0)

    def _set_time_range(self, start: float, end: float) -> None:
        self._home["t"] = (start, end)
        self.error_plot.setXRange(start, end, padding=0.0)  # the q plot follows: linked on t

    def _set_value_range(self, name: str, shown: tuple[float, float]) -> None:
        self._home[name] = shown
        plot = self.error_plot if name == "error" else self.joint_plot
        plot.setYRange(*shown, padding=0.0)

    def curve_data(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """What each curve holds now, by name (for tests and the benchmark)."""
        names = ("dx", "dy", "q1", "q2")
        return {name: curve.getData() for name, curve in zip(names, self._curves, strict=True)}

    def _set_downsampling(self, enabled: bool) -> None:
        for curve in self._curves:
            curve.setDownsampling(auto=enabled, method="peak")
            curve.setClipToView(enabled)
