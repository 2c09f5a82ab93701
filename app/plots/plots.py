"""Time plots of the runs on a shared time axis: δ, q, dq/dt, |sin q2| and tip speed, chosen by the user, with a time cursor.

One run shows its two curves in two colours; several selected runs are overlaid, each in its
run's colour (first curve solid, second dashed), with a key above the plots saying what tells the runs apart.
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from functools import partial

from PySide6.QtCore import Qt, Signal, SignalInstance
from PySide6.QtGui import QColor, QResizeEvent
from PySide6.QtWidgets import QGraphicsItem, QGraphicsView, QWidget

import numpy as np
import pyqtgraph as pg

from app.canvas.decimation import DecimatedSeries
from app.model.colours import run_colour
from app.model.run_labels import SEPARATOR
from app.plots.envelope import DeltaEnvelope
from app.plots.plot_panels import (
    DEFAULT_PANELS,
    SPECS,
    Panel,
    PanelSpec,
    RateCache,
    Series,
    finished_series,
    live_series,
    value_span,
)
from core import RunResult, SampleBlock
from core.derived import RateTracker

FIRST_COLOR = QColor(30, 90, 220)
SECOND_COLOR = QColor(230, 110, 0)
CURSOR_COLOR = QColor(60, 60, 60)
VMAX_COLOR = QColor(200, 20, 20)
# While a run goes each curve keeps at most this many points (the stride doubles beyond).
LIVE_POINTS = 6000
# A range grows by this factor when the data leave it, so it changes rarely while a run goes.
RANGE_GROWTH = 1.5
# Pixels right of each plot for its legend (two short names stacked).
LEGEND_WIDTH = 52
# Each plot is at least this tall, so its tick labels never overlap (the canvas gives way).
MIN_PLOT_HEIGHT = 90
#: At most this many selected runs are overlaid (the palette's size: beyond it colours repeat).
MAX_OVERLAID_RUNS = 7
#: Pixels of the plots' width the runs' key leaves to the layout's margins; it wraps to what is left, never narrower
#: than KEY_MIN_WIDTH.
KEY_MARGINS = 24
KEY_MIN_WIDTH = 120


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


def _pen(color: QColor, dashed: bool = False, width: float = 1.0) -> object:
    style = Qt.PenStyle.DashLine if dashed else Qt.PenStyle.SolidLine
    return pg.mkPen(color, width=width, style=style)


class _PanelView:
    """One time plot: its plot item, a pair of curves per run shown (created on demand, then reused), the
    time cursor and the vmax lines."""

    def __init__(self, spec: PanelSpec, cursor_dragged: SignalInstance) -> None:
        self.spec = spec
        self.plot = pg.PlotItem()
        plot = self.plot
        # Both plots share t: the same tick labels on every plot, in seconds, never "ms" on one only. δ
        # stays in metres too (tiny values read 2e-12): an SI prefix would jump from fm to pm as a run plays.
        for name in ("left", "bottom", "right", "top"):
            # Kept as pixmaps: the cursor's band crosses the axes at every move while scrubbing.
            plot.getAxis(name).setCacheMode(QGraphicsItem.CacheMode.DeviceCoordinateCache)
        for name in ("left", "bottom"):
            axis = plot.getAxis(name)
            axis.enableAutoSIPrefix(False)
            axis.setPen(pg.mkPen("k"))
            axis.setTextPen(pg.mkPen("k"))
        plot.showGrid(x=True, y=True, alpha=0.25)
        plot.setMenuEnabled(False)
        plot.getViewBox().disableAutoRange()
        _add_legend_beside(plot)
        self.curves: list[list[pg.PlotDataItem]] = []
        self.range = _GrowingRange()
        self.cursor = pg.InfiniteLine(
            angle=90, movable=True, pen=_pen(CURSOR_COLOR), hoverPen=_pen(CURSOR_COLOR, width=3)
        )
        self.cursor.setZValue(100)
        self.cursor.setToolTip("Drag to show the run at this time")
        self.cursor.hide()
        plot.addItem(self.cursor, ignoreBounds=True)
        self.cursor.sigDragged.connect(lambda line: cursor_dragged.emit(float(line.value())))
        self.vmax_lines: list[pg.InfiniteLine] = []

    def curve_pair(self, index: int) -> list[pg.PlotDataItem]:
        """The curves of the ``index``-th run shown, created the first time."""
        while len(self.curves) <= index:
            pair = [pg.PlotDataItem() for _ in self.spec.series]
            for curve in pair:
                curve.setSkipFiniteCheck(False)
                self.plot.addItem(curve)
            self.curves.append(pair)
        return self.curves[index]

    def clear_from(self, index: int) -> None:
        """Empty the curves of every run from the ``index``-th on."""
        for pair in self.curves[index:]:
            for curve in pair:
                curve.setData([], [])

    def set_still(self, still: bool) -> None:
        """A finished run's curves (``still``): thinned per pixel column and kept as pixmaps, so moving the
        cursor over them repaints no curve. A running run's change every frame: neither."""
        mode = QGraphicsItem.CacheMode.DeviceCoordinateCache if still else QGraphicsItem.CacheMode.NoCache
        for pair in self.curves:
            for curve in pair:
                curve.setDownsampling(auto=still, method="peak")
                curve.setClipToView(still)
                curve.curve.setCacheMode(mode)  # the PlotCurveItem inside paints the line

    def show_vmax(self, lines: Sequence[tuple[float, QColor]]) -> None:
        """Horizontal dashed lines at each ``vmax`` (speed plot only)."""
        while len(self.vmax_lines) < len(lines):
            line = pg.InfiniteLine(angle=0, movable=False)
            line.setToolTip("vmax: the most each axis of the reference may move per second")
            self.plot.addItem(line, ignoreBounds=True)
            self.vmax_lines.append(line)
        for line, (value, color) in zip(self.vmax_lines, lines, strict=False):
            line.setPen(_pen(color, dashed=True, width=1.5))
            line.setValue(value)
            line.show()
        for line in self.vmax_lines[len(lines) :]:
            line.hide()


def _key_entry(colour: QColor, label: str) -> str:
    """One run in the key: its swatch and label, broken across lines only between the label's parts."""
    number, *parameters = (html.escape(part) for part in label.split(SEPARATOR))
    parts = [f'<span style="color: {colour.name()}">■</span> {number}', *parameters]
    return SEPARATOR.join(f'<span style="white-space: nowrap">{part}</span>' for part in parts)


class _FixedLegend(pg.LegendItem):
    """A legend that stays in its margin: pyqtgraph's can be dragged, and claims drags meant for the cursor."""

    def hoverEvent(self, ev: object) -> None:
        pass

    def mouseDragEvent(self, ev: object) -> None:
        pass


def _add_legend_beside(plot: pg.PlotItem) -> None:
    """The legend in a margin right of the data, never over a curve."""
    # An empty right axis reserves the margin; the legend floats in it.
    plot.showAxis("right")
    margin = plot.getAxis("right")
    margin.setStyle(showValues=False, tickLength=0)
    margin.setPen(pg.mkPen(None))
    margin.setWidth(LEGEND_WIDTH)
    legend = _FixedLegend(labelTextColor="k", labelTextSize="8pt", verSpacing=-4, colCount=1)
    legend.setParentItem(plot)
    legend.anchor(itemPos=(1, 0), parentPos=(1, 0), offset=(0, 2))
    plot.legend = legend


class TimePlots(pg.GraphicsLayoutWidget):
    """The time plots, linked on t. ``cursor_dragged`` carries the time a user dragged the cursor to."""

    cursor_dragged = Signal(float)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("timePlots")
        self.setBackground("w")
        # A moving cursor dirties a thin band on each plot: repaint the band's bounds, not every axis.
        self.setViewportUpdateMode(QGraphicsView.ViewportUpdateMode.BoundingRectViewportUpdate)
        self.panels = {panel: _PanelView(spec, self.cursor_dragged) for panel, spec in SPECS.items()}
        for view in self.panels.values():
            # The "A" button (shown on hover) puts the view back where the app placed it: pyqtgraph's
            # own auto range would fit only the points clipped to the zoomed view.
            view.plot.showButtons()
            view.plot.autoBtn.clicked.disconnect()
            view.plot.autoBtn.clicked.connect(lambda _button: self.reset_view())
        self.error_plot = self.panels[Panel.ERROR].plot
        self.joint_plot = self.panels[Panel.ANGLES].plot
        self.dx_curve, self.dy_curve = self.panels[Panel.ERROR].curve_pair(0)
        self.q1_curve, self.q2_curve = self.panels[Panel.ANGLES].curve_pair(0)
        self.envelope = DeltaEnvelope(self.error_plot)  # |δ| and its ideal decay, for a run started off its path
        self.run_legend = pg.LabelItem(justify="left", color="k", size="8pt")
        self._visible: tuple[Panel, ...] = ()
        self._degrees = False
        self._buffer = DecimatedSeries(5, LIVE_POINTS)
        self._rate_buffer = DecimatedSeries(5, LIVE_POINTS)
        self._rate_tracker = RateTracker()
        self._rates = RateCache()
        self._live = False
        self._live_vmax = math.nan
        self._shown: list[tuple[int, RunResult]] = []
        self._labels: dict[int, str] = {}
        self._time_end = 1.0
        self._fixed_end: float | None = None
        self._cursor_time: float | None = None
        # The ranges the app last set (t, then each plot's values), which reset_view returns to.
        self._home: dict[str, tuple[float, float]] = {}
        self.set_panels(DEFAULT_PANELS)

    # ------------------------------------------------------------ choice of plots
    @property
    def visible_panels(self) -> tuple[Panel, ...]:
        """The plots shown, top to bottom."""
        return self._visible

    @property
    def degrees(self) -> bool:
        """True when angles and joint rates are shown in degrees."""
        return self._degrees

    def set_panels(self, panels: Sequence[Panel]) -> None:
        """Show these plots (at least one; in the fixed top-to-bottom order) and redraw what they show."""
        wanted = tuple(panel for panel in SPECS if panel in set(panels)) or DEFAULT_PANELS[:1]
        if wanted == self._visible:
            return
        self._visible = wanted
        self._relayout()
        self._redraw()

    def set_degrees(self, degrees: bool) -> None:
        """Angles and joint rates in degrees (True) or radians."""
        if degrees != self._degrees:
            self._degrees = degrees
            self._redraw()

    def _relayout(self) -> None:
        layout = self.ci
        for item in list(layout.items):
            layout.removeItem(item)
        row = 0
        if len(self._shown) > 1 and not self._live:
            layout.addItem(self.run_legend, row=row, col=0)
            row += 1
        first = self.panels[self._visible[0]].plot
        for panel, view in self.panels.items():
            if panel not in self._visible:
                view.plot.setXLink(None)
        for panel in self._visible:
            view = self.panels[panel]
            layout.addItem(view.plot, row=row, col=0)
            row += 1
            view.plot.setXLink(None if view.plot is first else first)
            view.plot.setLabel("left", view.spec.axis_label(self._degrees))
            view.plot.getAxis("bottom").setLabel("")
        self.panels[self._visible[-1]].plot.setLabel("bottom", "t (s)")
        self.setMinimumHeight(max(2, len(self._visible)) * MIN_PLOT_HEIGHT + 30)

    def _redraw(self) -> None:
        for view in self.panels.values():
            view.plot.setLabel("left", view.spec.axis_label(self._degrees))
        if self._live:
            self._draw_live(grow_time=False)
        else:
            self._draw_finished()
        self._place_cursor()

    # ------------------------------------------------------------ a running run
    def begin_run(self, t_start: float, t_end: float | None = None, vmax: float = math.nan) -> None:
        """Clear the plots for a new run; ``t_end`` (when known) fixes the time axis for the whole run."""
        was_comparing = len(self._shown) > 1
        self._live = True
        self._shown = []
        self._live_vmax = vmax
        self.set_cursor(None)
        self._buffer.clear()
        self._rate_buffer.clear()
        self._rate_tracker.reset()
        for view in self.panels.values():
            view.set_still(False)
            view.clear_from(0)
            view.range = _GrowingRange()
            view.plot.legend.clear()
        self.envelope.legend_cleared()
        if was_comparing:
            self._relayout()
        self._style_single_run()
        self._fixed_end = t_end
        end = t_end if t_end is not None and t_end > t_start else t_start + 1.0
        self._time_end = end
        self._set_time_range(t_start, end)
        speed = self.panels[Panel.SPEED]
        speed.show_vmax([(vmax, VMAX_COLOR)] if math.isfinite(vmax) else [])
        if math.isfinite(vmax):
            self._include(Panel.SPEED, (0.0, vmax))

    def append(self, samples: SampleBlock) -> None:
        """Add the samples computed since the last frame and redraw."""
        if not len(samples):
            return
        self._buffer.append(samples.t, samples.dx, samples.dy, samples.q1, samples.q2)
        found = self._rate_tracker.push(samples)
        speeds = np.abs(found.vx), np.abs(found.vy)
        if len(found):
            self._rate_buffer.append(found.t, found.q1_rate, found.q2_rate, *speeds)
        new = [samples.t, samples.dx, samples.dy, samples.q1, samples.q2]
        self._draw_live(grow_time=True, new=(new, [found.t, found.q1_rate, found.q2_rate, *speeds]))

    def _draw_live(self, grow_time: bool, new: tuple[list[np.ndarray], list[np.ndarray]] | None = None) -> None:
        """Draw the running run's buffers; the value ranges widen by ``new`` (this frame's samples and rates, every
        one of them, not the thinned buffers') or, without it, by the buffers (after a change of plots or unit)."""
        samples = [self._buffer.column(index) for index in range(5)]
        rate_columns = [self._rate_buffer.column(index) for index in range(5)]
        span_samples, span_rates = (samples, rate_columns) if new is None else new
        for panel in self._visible:
            view = self.panels[panel]
            series = live_series(panel, samples, rate_columns, self._degrees)
            for curve, (t, values) in zip(view.curve_pair(0), series, strict=True):
                curve.setData(t, values)
            if panel is Panel.SINGULARITY:
                span: tuple[float, float] | None = (0.0, 1.0)
            else:
                span = value_span(live_series(panel, span_samples, span_rates, self._degrees))
            if span is not None:
                self._include(panel, span)
            if panel is Panel.ERROR:
                top = self.envelope.follow(samples[0], samples[1], samples[2])
                if top is not None:
                    self._include(panel, (0.0, top))
        t = samples[0]
        if grow_time and t.size and self._fixed_end is None and float(t[-1]) > self._time_end:
            start = float(t[0])
            self._time_end = start + RANGE_GROWTH * (float(t[-1]) - start)
            self._set_time_range(start, self._time_end)

    def _include(self, panel: Panel, span: tuple[float, float]) -> None:
        shown = self.panels[panel].range.include(*span)
        if shown is not None:
            self._set_value_range(panel, shown)

    # ------------------------------------------------------------ finished runs
    def show_run(self, run: RunResult | None, number: int = 0) -> None:
        """Show every sample of one finished run (or nothing)."""
        self.show_runs([] if run is None else [(number, run)])

    def show_runs(self, runs: Sequence[tuple[int, RunResult]], labels: Mapping[int, str] | None = None) -> None:
        """Show finished runs, each ``(number, result)``: one in two colours, several each in its run's colour, with
        a key of their ``labels`` (by run number; ``run N`` for a run without one)."""
        self._labels = dict(labels or {})
        was_comparing = len(self._shown) > 1 and not self._live
        self._live = False
        self._buffer.clear()
        self._rate_buffer.clear()
        self._shown = [(number, run) for number, run in runs if len(run)][:MAX_OVERLAID_RUNS]
        self._rates.keep_only([run for _, run in self._shown])
        if was_comparing != (len(self._shown) > 1):
            self._relayout()
        self._draw_finished()

    def _draw_finished(self) -> None:
        shown = self._shown
        comparing = len(shown) > 1
        for view in self.panels.values():
            view.clear_from(len(shown) if view.spec.panel in self._visible else 0)
            view.plot.legend.clear()
        self.envelope.legend_cleared()
        if len(shown) != 1:
            self.envelope.show_run(None)  # the ideal decay of one run at a time
        if not shown:
            self.panels[Panel.SPEED].show_vmax([])
            return
        if comparing:
            self._style_comparison()
        else:
            self._style_single_run()
        for panel in self._visible:
            self._draw_panel(panel)
        start = min(float(run.t[0]) for _, run in shown)
        # A run that stopped at its first sample still gets a readable time axis.
        end = max(float(max(run.t[-1], run.t[0] + 0.1)) for _, run in shown)
        margin = 0.02 * (end - start)
        self._set_time_range(start - margin, end + margin)

    def _draw_panel(self, panel: Panel) -> None:
        view = self.panels[panel]
        view.set_still(True)
        everything: list[Series] = []
        for index, (_, run) in enumerate(self._shown):
            series = finished_series(panel, run, self._degrees, partial(self._rates.of, run))
            for curve, (t, values) in zip(view.curve_pair(index), series, strict=True):
                curve.setData(t, values)
            everything += series
        vmax_lines = []
        if panel is Panel.SPEED:
            vmaxes = sorted({run.vmax for _, run in self._shown if math.isfinite(run.vmax)})
            colour_of = {run.vmax: QColor(*run_colour(number)) for number, run in self._shown}
            vmax_lines = [(v, VMAX_COLOR if len(self._shown) == 1 else colour_of[v]) for v in vmaxes]
            view.show_vmax(vmax_lines)
        view.range = _GrowingRange()
        span = value_span(everything, tuple(value for value, _ in vmax_lines) + ((0.0,) if vmax_lines else ()))
        if panel is Panel.SINGULARITY:
            span = (0.0, 1.0)  # |sin q2| lies in [0, 1]: its whole scale shows how near singular the arm is
        if panel is Panel.ERROR and len(self._shown) == 1:
            top = self.envelope.show_run(self._shown[0][1])
            if top is not None and span is not None:
                span = (min(span[0], 0.0), max(span[1], top))
        if span is not None:
            self._include(panel, span)

    def _style_single_run(self) -> None:
        for view in self.panels.values():
            for curve, color, name in zip(
                view.curve_pair(0), (FIRST_COLOR, SECOND_COLOR), view.spec.series, strict=False
            ):
                curve.setPen(_pen(color))
                view.plot.legend.addItem(curve, name)

    def _style_comparison(self) -> None:
        numbers = [number for number, _ in self._shown]
        for view in self.panels.values():
            for index, number in enumerate(numbers):
                color = QColor(*run_colour(number))
                for dashed, curve in enumerate(view.curve_pair(index)):
                    curve.setPen(_pen(color, dashed=bool(dashed)))
            # Which curve is which: the first solid, the second dashed, whatever the run's colour.
            for dashed, name in enumerate(view.spec.series):
                view.plot.legend.addItem(pg.PlotDataItem(pen=_pen(QColor("black"), dashed=bool(dashed))), name)
        swatches = "  ".join(
            _key_entry(QColor(*run_colour(number)), self._labels.get(number, f"run {number}")) for number in numbers
        )
        self.run_legend.setText(f"Runs shown: {swatches}")
        self._fit_key()

    def _fit_key(self) -> None:
        """Wrap the runs' key to the plots' width: one line of long labels would widen the plots past the window."""
        self.run_legend.item.setTextWidth(max(KEY_MIN_WIDTH, self.viewport().width() - KEY_MARGINS))
        self.run_legend.updateMin()

    def resizeEvent(self, event: QResizeEvent | None) -> None:
        super().resizeEvent(event)
        if hasattr(self, "run_legend"):  # pyqtgraph resizes the view while it is being made
            self._fit_key()

    # ------------------------------------------------------------ the time cursor
    def set_cursor(self, time: float | None) -> None:
        """Show the time cursor at ``time`` on every plot (``None`` hides it)."""
        self._cursor_time = time
        self._place_cursor()

    def _place_cursor(self) -> None:
        time = self._cursor_time
        for view in self.panels.values():
            if time is None:
                view.cursor.hide()
                continue
            if not view.cursor.moving:
                view.cursor.blockSignals(True)
                view.cursor.setValue(time)
                view.cursor.blockSignals(False)
            view.cursor.show()

    @property
    def cursor_time(self) -> float | None:
        """Where the time cursor is (``None`` when hidden)."""
        return self._cursor_time

    # ------------------------------------------------------------ views
    def reset_view(self) -> None:
        """Undo a wheel zoom or a drag: back to the ranges the app set for the runs shown."""
        if "t" in self._home:
            self.panels[self._visible[0]].plot.setXRange(*self._home["t"], padding=0.0)
        for panel in self._visible:
            if panel.value in self._home:
                self.panels[panel].plot.setYRange(*self._home[panel.value], padding=0.0)

    def _set_time_range(self, start: float, end: float) -> None:
        self._home["t"] = (start, end)
        # The first plot shown leads, the others are linked to it (set on them too, a link lines views up by
        # pixel, so their axes' widths would shift their ranges); hidden plots, unlinked, get it for later.
        first = self._visible[0]
        self.panels[first].plot.setXRange(start, end, padding=0.0)
        for panel, view in self.panels.items():
            if panel not in self._visible:
                view.plot.setXRange(start, end, padding=0.0)

    def _set_value_range(self, panel: Panel, shown: tuple[float, float]) -> None:
        self._home[panel.value] = shown
        self.panels[panel].plot.setYRange(*shown, padding=0.0)

    def curve_data(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """What the first run's curves of δ and q hold now, by name (for tests and the benchmark)."""
        names = ("dx", "dy", "q1", "q2")
        curves = (self.dx_curve, self.dy_curve, self.q1_curve, self.q2_curve)
        return {name: curve.getData() for name, curve in zip(names, curves, strict=True)}

    def panel_data(self, panel: Panel, index: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
        """What the curves of the ``index``-th run shown in ``panel`` hold now (for tests)."""
        return [curve.getData() for curve in self.panels[panel].curve_pair(index)]
