"""The arm canvas: the reachable ring, reference curves, the end-effector trace, the links, and strokes drawn with the mouse."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from functools import partial

from PySide6.QtCore import QPoint, QPointF, Qt, Signal
from PySide6.QtGui import QBrush, QColor, QMouseEvent, QPainterPath, QPen
from PySide6.QtWidgets import QGraphicsItem, QGraphicsPathItem, QGraphicsView, QWidget

import numpy as np
import pyqtgraph as pg

from app.canvas.decimation import GrowingColumns, PixelTrace, thin_to_pixels
from app.canvas.law_overlay import LawOverlay
from app.canvas.run_overlays import Curve, RunDrawing, RunOverlays, link_points
from app.model import Run
from app.model.given_cache import LastResult
from app.model.texts import wrap_tip
from core import Arm, ArmModel, SampleBlock, Stroke

# The original draws references in red and the arm in blue; the ring in black.
REFERENCE_COLOR = QColor(220, 20, 20)
TRACE_COLOR = QColor(40, 90, 255)
LINK_COLOR = QColor(0, 0, 170)
RING_COLOR = QColor(0, 0, 0)
RING_FILL = QColor(236, 242, 252)
WARNING_COLOR = QColor(240, 130, 0)
# Check before run: parts of a stroke that leave the ring, that are too fast, and that will be slowed.
UNREACHABLE_COLOR = QColor(150, 0, 190)
TOO_FAST_COLOR = QColor(255, 140, 0)
RETIMED_COLOR = QColor(0, 150, 140)
# The ring near its singular edges: lightly where |sin q2| < 0.5, more strongly where < 0.2 (the
# readout's "poor" level). Near the outer circle the radius changes slowly with q2, so the 0.2 band
# alone would be a pixel wide.
SINGULAR_BANDS: tuple[tuple[float, QColor], ...] = ((0.5, QColor(255, 170, 60, 45)), (0.2, QColor(255, 140, 0, 80)))
# The view shows a little beyond the outer circle so the ring's edge stays visible.
RANGE_MARGIN = 1.08
CIRCLE_POINTS = 721
# A finished run is drawn from at most this many points per curve (longer ones are thinned).
STATIC_POINTS_PER_RUN = 40_000
# Curves of up to this many points are drawn as given (cheap enough to paint every frame); longer ones,
# as traces and references of long runs, are thinned to what the pixels can show: no point of the full
# curve farther than half a pixel from the drawn one (bench_scrub.py measures the paints).
DRAWN_AS_GIVEN_POINTS = 10_000


def _markers(symbol: str, size: int, brush: object, pen: object) -> pg.PlotDataItem:
    """A curve of symbols only (no line between them)."""
    return pg.PlotDataItem(pen=None, symbol=symbol, symbolSize=size, symbolBrush=brush, symbolPen=pen)


def _circle(radius: float) -> tuple[np.ndarray, np.ndarray]:
    angle = np.linspace(0.0, 2.0 * math.pi, CIRCLE_POINTS)
    return radius * np.cos(angle), radius * np.sin(angle)


def _thin(values: np.ndarray, limit: int) -> np.ndarray:
    """Every n-th value so at most about ``limit`` remain, always keeping the last one."""
    if values.size <= limit:
        return values
    stride = int(math.ceil(values.size / limit))
    thinned = values[::stride]
    if (values.size - 1) % stride:
        thinned = np.append(thinned, values[-1])
    return thinned


def _drawn(x: np.ndarray, y: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """What to draw of one curve: itself if short, else thinned to ``tolerance`` (or every n-th point without one)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size <= DRAWN_AS_GIVEN_POINTS:
        return x, y
    if tolerance > 0.0:
        return thin_to_pixels(x, y, tolerance)
    return _thin(x, STATIC_POINTS_PER_RUN), _thin(y, STATIC_POINTS_PER_RUN)


def _joined(curves: Sequence[tuple[np.ndarray, np.ndarray]], tolerance: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Several curves as one pair of arrays separated by NaN, for one plot item with connect='finite'."""
    if not curves:
        return np.empty(0), np.empty(0)
    xs: list[np.ndarray] = []
    ys: list[np.ndarray] = []
    for x, y in curves:
        if xs:
            xs.append(np.array([math.nan]))
            ys.append(np.array([math.nan]))
        drawn_x, drawn_y = _drawn(x, y, tolerance)
        xs.append(drawn_x)
        ys.append(drawn_y)
    return np.concatenate(xs), np.concatenate(ys)


def _drawing(run: Run, show_links: bool, tolerance: float, reference: Curve, labels: Mapping[int, str]) -> RunDrawing:
    """What the canvas draws of a finished run: its trace thinned to ``tolerance``, its arm at its end when
    ``show_links``, its ``reference`` (thinned already) and its legend label from ``labels`` (else ``run N``)."""
    result = run.result
    links = None
    if show_links and run.arm is not None and len(result):
        links = link_points(run.arm, float(result.q1[-1]), float(result.q2[-1]))
    trace = _joined([(result.x, result.y)] if len(result) else [], tolerance)
    return RunDrawing(run.number, trace, links, reference, labels.get(run.number, f"run {run.number}"))


def _stop_points(runs: Sequence[Run]) -> tuple[list[float], list[float]]:
    """Where each run ended by an error stopped: its reference point at its last sample."""
    stops = [run.result for run in runs if len(run.result) and run.result.failed]
    return [float(r.x[-1] - r.dx[-1]) for r in stops], [float(r.y[-1] - r.dy[-1]) for r in stops]


def _singular_band_path(arm: Arm, conditioning: float) -> QPainterPath:
    """Bands just inside the outer circle and just outside the inner one, where |sin q2| < ``conditioning``."""
    # The radii of the band edges are where the arm's own kinematics put the tip at that |sin q2|.
    q2 = math.asin(conditioning)
    outer_edge = math.hypot(*arm.forward(0.0, q2))
    inner_edge = math.hypot(*arm.forward(0.0, math.pi - q2))
    bands = QPainterPath()
    bands.setFillRule(Qt.FillRule.OddEvenFill)
    for radius in (arm.outer_radius, outer_edge):
        bands.addEllipse(QPointF(0.0, 0.0), radius, radius)
    if arm.inner_radius < inner_edge:
        for radius in (inner_edge, arm.inner_radius):
            if radius > 0.0:
                bands.addEllipse(QPointF(0.0, 0.0), radius, radius)
    return bands


class ArmCanvas(pg.PlotWidget):
    """The workspace view. It never pans or zooms: its range follows the arm's size.

    With drawing enabled, a left-button drag records a stroke (time from ``clock``)
    and emits ``stroke_started``, ``stroke_extended`` and ``stroke_finished``; a slot
    connected to ``stroke_started`` may refuse the stroke with :meth:`cancel_stroke`.
    """

    #: True at a press that may draw, False at its release: nothing may move the canvas between them.
    held = Signal(bool)
    stroke_started = Signal(float, float, float)
    stroke_extended = Signal(float, float, float)
    stroke_finished = Signal(object)

    def __init__(self, clock: Callable[[], float], parent: QWidget | None = None) -> None:
        super().__init__(parent, background="w")
        self.setObjectName("armCanvas")
        self._clock = clock
        self._arm = Arm(1.0, 0.8)
        self._drawing_enabled = False
        self._stroke = GrowingColumns(3)
        self._stroke_active = False
        self._stroke_cancelled = False
        self._stamp_offset: float | None = None
        self._last_sample_time = 0.0
        self._trace_buffer = PixelTrace(as_given=DRAWN_AS_GIVEN_POINTS)
        # The references waiting for Run are drawn again at every panel edit: thinned once per curve.
        # The references as drawn, thinned: a finished run's is the preview's (the same arrays), so its end costs no
        # second thinning of a path of a million points.
        self._references_drawn: LastResult[tuple[np.ndarray, np.ndarray]] = LastResult()
        self._show_links = True
        # A short moving item and a long trace change together: repaint only their bounds.
        self.setViewportUpdateMode(QGraphicsView.ViewportUpdateMode.BoundingRectViewportUpdate)
        # Smooth circles and links; the 1x benchmark keeps the display rate with it.
        self.setAntialiasing(True)
        # Pixels at the top kept clear of the ring, for the check note that floats there.
        self._top_margin = 0
        self._set_up_axes()
        self._add_ring_items()
        self._add_curves()
        self.overlays = RunOverlays(self.getPlotItem(), self.trace, self.links, self.run_references)
        #: The law's terms at the tip (View → Show the law's terms), above every curve.
        self.law_overlay = LawOverlay(self.getPlotItem())
        self.set_arm(self._arm)
        self.getPlotItem().getViewBox().sigResized.connect(self._fit)

    def _set_up_axes(self) -> None:
        """Fixed axes in metres, a square aspect, no mouse panning or zooming."""
        plot = self.getPlotItem()
        plot.setMenuEnabled(False)
        plot.hideButtons()
        plot.showGrid(x=True, y=True, alpha=0.25)
        plot.setLabel("bottom", "x", units="m")
        plot.setLabel("left", "y", units="m")
        for name in ("bottom", "left"):
            axis = plot.getAxis(name)
            axis.setPen(pg.mkPen("k"))
            axis.setTextPen(pg.mkPen("k"))
            axis.enableAutoSIPrefix(False)
        view = plot.getViewBox()
        view.setMouseEnabled(x=False, y=False)
        view.setAspectLocked(True, ratio=1.0)
        view.disableAutoRange()
        view.setDefaultPadding(0.0)

    def _add_ring_items(self) -> None:
        """The filled ring and its singular bands, below every curve."""
        plot = self.getPlotItem()
        self._ring_fill = QGraphicsPathItem()
        self._ring_fill.setPen(QPen(Qt.PenStyle.NoPen))
        self._ring_fill.setBrush(QBrush(RING_FILL))
        self._ring_fill.setZValue(-20)
        plot.addItem(self._ring_fill)
        self.singular_band_items: list[QGraphicsPathItem] = []
        for level, (conditioning, fill) in enumerate(SINGULAR_BANDS):
            band = QGraphicsPathItem()
            band.setPen(QPen(Qt.PenStyle.NoPen))
            band.setBrush(QBrush(fill))
            band.setZValue(-19 + 0.1 * level)
            # Drawn from a cached pixmap: the view never pans or zooms, and every frame repaints the
            # region under the moving arm, where a translucent ring fill would otherwise be redone.
            band.setCacheMode(QGraphicsItem.CacheMode.DeviceCoordinateCache)
            band.setToolTip(
                wrap_tip(
                    f"Near the ring's edges the arm is close to singular (|sin q2| < {conditioning:g}): "
                    "small moves of the tip need large joint speeds"
                )
            )
            plot.addItem(band)
            self.singular_band_items.append(band)

    def _add_curves(self) -> None:
        """Every curve and marker, created once and updated with setData from then on, stacked in this order."""
        ring_pen = pg.mkPen(RING_COLOR, width=1)
        reference_pen = pg.mkPen(REFERENCE_COLOR, width=1.5)
        self.outer_circle = pg.PlotDataItem(pen=ring_pen)
        self.inner_circle = pg.PlotDataItem(pen=ring_pen)
        self.pending_references = pg.PlotDataItem(pen=reference_pen, connect="finite")
        self.too_fast_segments = pg.PlotDataItem(pen=pg.mkPen(TOO_FAST_COLOR, width=4), connect="finite")
        dashed = pg.mkPen(RETIMED_COLOR, width=4, style=Qt.PenStyle.DashLine)
        self.retimed_segments = pg.PlotDataItem(pen=dashed, connect="finite")
        self.unreachable_segments = pg.PlotDataItem(pen=pg.mkPen(UNREACHABLE_COLOR, width=4), connect="finite")
        # The reference of the run shown (of the one in focus, when runs are compared: the others' are the
        # overlays'). As thin as a run's trace, which covers it where the arm tracks it: the run's colour shows whole
        # there, and the reference only where the arm is off its path.
        self.run_references = pg.PlotDataItem(pen=pg.mkPen(REFERENCE_COLOR, width=1), connect="finite")
        self.stroke_curve = pg.PlotDataItem(pen=reference_pen)
        self.trace = pg.PlotDataItem(pen=pg.mkPen(TRACE_COLOR, width=1), connect="finite")
        self.links = pg.PlotDataItem(
            pen=pg.mkPen(LINK_COLOR, width=3),
            symbol="o",
            symbolSize=9,
            symbolBrush=pg.mkBrush(LINK_COLOR),
            symbolPen=None,
        )
        self._base = _markers("s", 11, pg.mkBrush("k"), None)
        self._base.setData([0.0], [0.0])
        self.target = _markers("o", 7, pg.mkBrush(REFERENCE_COLOR), None)
        self.violation_marker = _markers("x", 16, pg.mkBrush(WARNING_COLOR), pg.mkPen(WARNING_COLOR, width=1))
        self.stop_markers = _markers("x", 16, pg.mkBrush(WARNING_COLOR), pg.mkPen(WARNING_COLOR, width=1))
        stacked = (
            self.outer_circle, self.inner_circle, self.pending_references, self.too_fast_segments,
            self.retimed_segments, self.unreachable_segments, self.run_references, self.stroke_curve,
            self.trace, self.links, self._base, self.target, self.violation_marker, self.stop_markers,
        )  # fmt: skip
        plot = self.getPlotItem()
        for z, item in enumerate(stacked):
            item.setZValue(z)
            plot.addItem(item)
        self.trace.setSkipFiniteCheck(True)
        self.stroke_curve.setSkipFiniteCheck(True)

    # ------------------------------------------------------------ geometry
    @property
    def arm(self) -> Arm:
        """The arm whose workspace is drawn."""
        return self._arm

    def set_arm(self, arm: Arm) -> None:
        """Redraw the reachable ring for ``arm`` and fit the view to it."""
        self._arm = arm
        outer, inner = arm.outer_radius, arm.inner_radius
        self.outer_circle.setData(*_circle(outer))
        # With l1 == l2 the inner circle is the base itself: draw one circle only.
        if inner > 0.0:
            self.inner_circle.setData(*_circle(inner))
            self.inner_circle.show()
        else:
            self.inner_circle.setData([], [])
            self.inner_circle.hide()
        ring = QPainterPath()
        ring.setFillRule(Qt.FillRule.OddEvenFill)
        ring.addEllipse(QPointF(0.0, 0.0), outer, outer)
        if inner > 0.0:
            ring.addEllipse(QPointF(0.0, 0.0), inner, inner)
        self._ring_fill.setPath(ring)
        for band, (conditioning, _) in zip(self.singular_band_items, SINGULAR_BANDS, strict=True):
            band.setPath(_singular_band_path(arm, conditioning))
        self._fit()

    def set_top_margin(self, pixels: int) -> None:
        """Keep ``pixels`` at the top of the view clear of the ring (0: the ring centred)."""
        if pixels != self._top_margin:
            self._top_margin = pixels
            # Never while a stroke is held: the points under the pointer would move (refit at release).
            if not self._stroke_active:
                self._fit()

    def _fit(self) -> None:
        """Fit the view to the ring, with the top margin above it when the view is tall enough to spare it."""
        extent = RANGE_MARGIN * self._arm.outer_radius
        view = self.getPlotItem().getViewBox()
        height = view.height()
        top = 0.0
        if 0 < self._top_margin < height / 2:
            # The y range binds the scale (the canvas is wider than tall): 2·extent + top span the height.
            top = self._top_margin * 2.0 * extent / (height - self._top_margin)
        view.setRange(xRange=(-extent, extent), yRange=(-extent, extent + top), padding=0.0)

    def pixel_tolerance(self) -> float:
        """Half a device pixel, in metres: how far a thinned curve may be from the full one (0 before layout)."""
        width, height = self.getPlotItem().getViewBox().viewPixelSize()
        size = min(abs(width), abs(height)) / max(1.0, self.devicePixelRatioF())
        return 0.5 * size if math.isfinite(size) else 0.0

    def data_point(self, viewport_position: QPoint) -> tuple[float, float]:
        """Data coordinates (m) of a point of the viewport (pixels)."""
        scene_point = self.mapToScene(viewport_position)
        view_point = self.getPlotItem().getViewBox().mapSceneToView(scene_point)
        return float(view_point.x()), float(view_point.y())

    def viewport_point(self, x: float, y: float) -> QPoint:
        """Viewport pixel of the data point ``(x, y)``: where to click to draw there."""
        scene_point = self.getPlotItem().getViewBox().mapViewToScene(QPointF(x, y))
        return self.mapFromScene(scene_point)

    # ------------------------------------------------------------- drawing
    def set_drawing_enabled(self, enabled: bool) -> None:
        """Let left-button drags draw strokes (Draw and Live modes), or not."""
        self._drawing_enabled = enabled
        self.setCursor(Qt.CursorShape.CrossCursor if enabled else Qt.CursorShape.ArrowCursor)
        if not enabled and self._stroke_active:
            self.cancel_stroke()

    def cancel_stroke(self, keep_drawn: bool = False) -> None:
        """Refuse the stroke being drawn: later moves are ignored until the button is released."""
        if self._stroke_active:
            self._stroke_cancelled = True
        if not keep_drawn:
            self.stroke_curve.setData([], [])

    def mousePressEvent(self, event: QMouseEvent) -> None:
        if self._drawing_enabled and event.button() == Qt.MouseButton.LeftButton:
            event.accept()
            self._stroke.clear()
            self._stroke_active = True
            self._stroke_cancelled = False
            t, x, y = self._sample(event, first=True)
            self._stroke.append(t, x, y)
            self.stroke_curve.setData([x], [y])
            self.held.emit(True)
            self.stroke_started.emit(t, x, y)
            return
        super().mousePressEvent(event)

    def mouseMoveEvent(self, event: QMouseEvent) -> None:
        if self._stroke_active:
            event.accept()
            if self._stroke_cancelled or not event.buttons() & Qt.MouseButton.LeftButton:
                return
            t, x, y = self._sample(event)
            self._stroke.append(t, x, y)
            self.stroke_curve.setData(self._stroke.column(1), self._stroke.column(2))
            self.stroke_extended.emit(t, x, y)
            return
        super().mouseMoveEvent(event)

    def mouseReleaseEvent(self, event: QMouseEvent) -> None:
        if self._stroke_active and event.button() == Qt.MouseButton.LeftButton:
            event.accept()
            cancelled = self._stroke_cancelled
            if not cancelled:
                t, x, y = self._sample(event)
                last = self._stroke.column(1)[-1], self._stroke.column(2)[-1]
                # Release usually repeats the last move's position; keep it only if it moved.
                if (x, y) != last:
                    self._stroke.append(t, x, y)
            self._stroke_active = False
            self._stroke_cancelled = False
            self._fit()
            if not cancelled:
                stroke = Stroke(*self._stroke.copy_columns())
                self.stroke_curve.setData([], [])
                self.stroke_finished.emit(stroke)
            self.held.emit(False)
            return
        super().mouseReleaseEvent(event)

    def _sample(self, event: QMouseEvent, first: bool = False) -> tuple[float, float, float]:
        """The event as ``(t, x, y)``, ``t`` on the window's clock.

        When the event loop is busy, several moves are handled in a burst; stamping them
        with the clock would squeeze them into a millisecond (a false burst of speed). The
        windowing system's own timestamps (ms) keep their real spacing, so later events
        are placed by those, shifted onto the clock at the press, never ahead of the clock.
        """
        x, y = self.data_point(event.position().toPoint())
        now = self._clock()
        stamp = event.timestamp() / 1000.0
        if first:
            self._stamp_offset = now - stamp if stamp > 0 else None
            self._last_sample_time = now
            return now, x, y
        t = now
        if self._stamp_offset is not None and stamp > 0:
            t = min(now, max(self._last_sample_time, stamp + self._stamp_offset))
        self._last_sample_time = t
        return t, x, y

    # ------------------------------------------------------------- content
    def show_pending_references(self, curves: Sequence[tuple[np.ndarray, np.ndarray]]) -> None:
        """The references waiting for Run (a given signal's preview, drawn strokes), in red."""
        self.pending_references.setData(*self._references_joined(curves), connect="finite")

    def _references_joined(self, curves: Sequence[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
        """``curves`` joined and thinned to the pixels, remembered for the same arrays at the same scale."""
        tolerance = self.pixel_tolerance()
        key = (tolerance, *(id(array) for curve in curves for array in curve))
        return self._references_drawn.get(key, lambda: _joined(curves, tolerance), held=tuple(curves))

    def mark_violation(self, point: tuple[float, float] | None) -> None:
        """Mark where the reference waiting for Run breaks a rule (unreachable or too fast), or clear the mark."""
        self.mark_violations([] if point is None else [point])

    def mark_violations(self, points: Sequence[tuple[float, float]]) -> None:
        """Mark where each reference waiting for Run first breaks a rule."""
        self.violation_marker.setData([p[0] for p in points], [p[1] for p in points])

    def show_check_segments(
        self,
        unreachable: Sequence[tuple[np.ndarray, np.ndarray]] = (),
        too_fast: Sequence[tuple[np.ndarray, np.ndarray]] = (),
        retimed: Sequence[tuple[np.ndarray, np.ndarray]] = (),
    ) -> None:
        """Colour the parts of pending strokes that leave the ring, exceed vmax, or will be slowed to vmax.

        Each curve is NaN-broken (only the flagged segments are finite), drawn over the red stroke.
        """
        for item, curves in (
            (self.unreachable_segments, unreachable),
            (self.too_fast_segments, too_fast),
            (self.retimed_segments, retimed),
        ):
            xs = [np.append(x, np.nan) for x, _ in curves]
            ys = [np.append(y, np.nan) for _, y in curves]
            item.setData(
                np.concatenate(xs) if xs else np.empty(0), np.concatenate(ys) if ys else np.empty(0), connect="finite"
            )

    def show_runs(
        self,
        runs: Sequence[Run],
        show_links: bool = True,
        focus: int | None = None,
        labels: Mapping[int, str] | None = None,
    ) -> None:
        """Finished runs: each run's reference (red when alone), trace, and its arm (its own, not the panel's) at its
        end, in the run's colour, with a legend of ``labels`` (by run number) when there are several.

        Each run's whole reference is drawn, so a run that stopped early still shows the
        curve it did not finish. A run ended by an error is marked where it stopped. The run numbered
        ``focus`` is drawn with the canvas's own items, over the others, and :meth:`show_pose` moves its arm.
        """
        self._trace_buffer.clear()
        tolerance = self.pixel_tolerance()
        self.target.setData([], [])
        self.stop_markers.setData(*_stop_points(runs))
        # A run alone: its reference is often the preview's arrays, already thinned (remembered).
        thinned = self._references_joined if len(runs) == 1 else partial(_joined, tolerance=tolerance)
        drawings = [_drawing(run, show_links, tolerance, thinned([run.path]), labels or {}) for run in runs]
        self.overlays.show(drawings, focus)

    def colour_run(self, number: int) -> None:
        """Draw the run about to go (number ``number``) in its colour; the other runs' drawings go."""
        self.overlays.colour_running(number)

    def begin_run(self, show_links: bool) -> None:
        """Clear the previous run's drawing before a new run's samples arrive."""
        self._trace_buffer.clear(self.pixel_tolerance())
        self._show_links = show_links
        self.run_references.setData([], [])
        self.trace.setData([], [])
        self.target.setData([], [])
        self.stop_markers.setData([], [])
        self.hide_pose()
        self.law_overlay.hide()

    def append_run(self, samples: SampleBlock, arm: ArmModel) -> None:
        """Draw the samples of the running run (made with ``arm``) computed since the last frame."""
        if not len(samples):
            return
        self._trace_buffer.append(samples.x, samples.y)
        self.trace.setData(*self._trace_buffer.points())
        if self._show_links:
            self.show_pose(arm, float(samples.q1[-1]), float(samples.q2[-1]))
        self.target.setData([float(samples.x[-1] - samples.dx[-1])], [float(samples.y[-1] - samples.dy[-1])])

    def show_pose(self, arm: ArmModel, q1: float, q2: float) -> None:
        """Draw the links of ``arm`` (the run's own) as the polyline of its joint positions, base to tip."""
        self.links.setData(*link_points(arm, q1, q2))
        self.links.show()

    def cache_still_items(self, still: bool) -> None:
        """Keep the long curves of finished runs as pixmaps (``still``), so scrubbing repaints only the arm:
        a 40,000-point trace costs milliseconds each time it is drawn. A running run's curves change every
        frame, so caching them would only add a copy."""
        mode = QGraphicsItem.CacheMode.DeviceCoordinateCache if still else QGraphicsItem.CacheMode.NoCache
        for item in (self.trace, self.run_references):
            item.curve.setCacheMode(mode)  # the PlotCurveItem inside paints the line
        self.overlays.set_still(still)

    def show_target(self, x: float, y: float) -> None:
        """Mark the reference point ``(x*, y*)`` the tip is following now."""
        self.target.setData([x], [y])

    def hide_pose(self) -> None:
        """Hide the links."""
        self.links.hide()

    def clear_content(self) -> None:
        """Remove references, traces, links and marks (the ring stays)."""
        self.cancel_stroke()
        self.show_pending_references([])
        self.mark_violation(None)
        self.show_check_segments()
        self.begin_run(self._show_links)
        self.overlays.clear()
