"""What the law is doing, drawn at the tip: the command's feed-forward ẋ* and correction −Kδ, the tip velocity J dq/dt the
run's law makes of them, as arrows, and the ellipse of J Jᵀ."""

from __future__ import annotations

import math
from collections.abc import Callable

from PySide6.QtCore import QEvent, QObject, QSettings, Qt
from PySide6.QtGui import QAction, QColor
from PySide6.QtWidgets import QToolButton, QWidget

import pyqtgraph as pg

from app.model.law_choice import law_line
from app.model.texts import wrap_tip
from core import ArgError
from core.law_terms import ARROW_SECONDS, ELLIPSE_RADIANS, LawTerms

FEED_FORWARD_COLOR = QColor(0, 150, 40)
CORRECTION_COLOR = QColor(220, 0, 170)
TIP_VELOCITY_COLOR = QColor(0, 90, 200)
ELLIPSE_COLOR = QColor(70, 70, 70)
# Above every curve of the canvas (they stack from 0 up).
Z_VALUE = 40
# Arrow heads: this share of the arrow, at most this share of the view's width, at ±25° from the shaft.
HEAD_SHARE = 0.3
HEAD_MAX_SHARE = 0.025
HEAD_ANGLE = math.radians(25.0)
SETTINGS_KEY = "view/law_terms"
# While a run goes, the legend's numbers change every this many frames (about 6 times a second).
LABEL_EVERY_FRAMES = 10
LEGEND_TIP = (
    "Every control law starts from the same command u = ẋ* − K δ, the tip velocity it asks for: the green arrow is the "
    "feed-forward ẋ*, the reference's speed; the magenta arrow the correction −K δ, which pulls the tip back onto the "
    "path. The run's law turns u into joint rates dq/dt in its own way, and the thin blue arrow is where they move the "
    "tip, J dq/dt: u itself under resolved rate (dq/dt = J⁻¹u), shorter across a near-singular direction under damped least "
    "squares, α J Jᵀ u under the transpose law (so it lags). Each arrow is where that velocity alone would move the "
    f"tip in {ARROW_SECONDS:g} s. Dashed ellipse: the manipulability ellipse of J Jᵀ, the tip velocities joint speeds "
    "of 1 rad/s can give (its semi-axes are the singular values σ of J), drawn as where joint moves of "
    f"{ELLIPSE_RADIANS:g} rad take the tip: it flattens near the ring's edges, where the arm is close to singular, and "
    "is a segment at them."
)
HEADER = f"Arrows: where the tip goes in {ARROW_SECONDS:g} s"
#: The legend's row that names the run's law and how it turns the command u into joint rates.
LAW_ROW = "law"
# Shown when the run in view does not record what the law needs (a results CSV).
UNAVAILABLE = "The law's terms: this run does not record its gain and arm"

LawSource = Callable[[], LawTerms | None]


def _arrow(x: float, y: float, dx: float, dy: float, head_max: float) -> tuple[list[float], list[float]]:
    """A shaft from ``(x, y)`` by ``(dx, dy)`` and a two-stroke head, NaN-separated; nothing for a zero arrow."""
    length = math.hypot(dx, dy)
    if not length > 0.0 or not math.isfinite(length):
        return [], []
    tip_x, tip_y = x + dx, y + dy
    head = min(HEAD_SHARE * length, head_max)
    back = math.atan2(-dy, -dx)
    xs = [x, tip_x, math.nan]
    ys = [y, tip_y, math.nan]
    for side in (-HEAD_ANGLE, HEAD_ANGLE):
        xs += [tip_x + head * math.cos(back + side), tip_x, math.nan]
        ys += [tip_y + head * math.sin(back + side), tip_y, math.nan]
    return xs, ys


def _speed(vector: tuple[float, float]) -> str:
    return f"{math.hypot(*vector):.3g} m/s"


class LawOverlay:
    """The law's terms on a plot: two arrows and an ellipse at the tip, with a legend; created once, set with setData.

    :meth:`follow` gives it where the terms come from (a run's sample, a running run's
    latest); they are computed and drawn only while the overlay is enabled, so a hidden
    overlay costs a frame nothing.
    """

    def __init__(self, plot_item: pg.PlotItem) -> None:
        self._plot = plot_item
        self._enabled = False
        self._source: LawSource | None = None
        self._every_frame = False
        self._frames_since_labels = 0
        pens = (
            pg.mkPen(FEED_FORWARD_COLOR, width=2.5),
            pg.mkPen(CORRECTION_COLOR, width=2.5),
            pg.mkPen(TIP_VELOCITY_COLOR, width=1.5),
            pg.mkPen(ELLIPSE_COLOR, width=1.5, style=Qt.PenStyle.DashLine),
        )
        # Plain curves, not PlotDataItems: they are set every frame, and a PlotDataItem costs several times more.
        self.feed_forward, self.correction, self.tip_velocity, self.ellipse = (
            pg.PlotCurveItem(pen=pen) for pen in pens
        )
        # Thin and on top: under resolved rate it is the sum of the other two, drawn over their parallelogram.
        self.items = (self.ellipse, self.feed_forward, self.correction, self.tip_velocity)
        for z, item in enumerate(self.items):
            item.setZValue(Z_VALUE + z)
            plot_item.addItem(item)
        self.legend = pg.LegendItem(
            brush=pg.mkBrush(255, 255, 255, 220), pen=pg.mkPen(200, 200, 200), labelTextColor="k"
        )
        self.legend.setParentItem(plot_item.getViewBox())
        self.legend.anchor(itemPos=(0, 1), parentPos=(0, 1), offset=(8, -8))
        self.legend.setToolTip(wrap_tip(LEGEND_TIP))
        # The legend's samples are stand-ins outside the plot: a legend hides an item clicked in it, and
        # draws a hidden one as a crossed eye. The first rows have none: the scale, or why nothing is drawn, and the law.
        self._keys: dict[pg.PlotCurveItem | str | None, pg.PlotCurveItem] = {
            None: pg.PlotCurveItem(pen=None),
            LAW_ROW: pg.PlotCurveItem(pen=None),
        }
        self._keys.update((item, pg.PlotCurveItem(pen=item.opts["pen"])) for item in self.items)
        self._texts: dict[pg.PlotCurveItem, str] = {}
        for item in (None, LAW_ROW, self.feed_forward, self.correction, self.tip_velocity, self.ellipse):
            self.legend.addItem(self._keys[item], "")
        for sample, _ in self.legend.items:
            sample.setEnabled(False)  # a disabled item gets no clicks
        self.hide()

    @property
    def enabled(self) -> bool:
        """True while the terms are shown."""
        return self._enabled

    def set_enabled(self, enabled: bool) -> None:
        """Show the terms (of the source last followed), or hide them."""
        self._enabled = enabled
        self._frames_since_labels = 0
        self._refresh()

    def follow(self, source: LawSource, every_frame: bool = False) -> None:
        """Draw the terms ``source`` computes (now, if enabled, and again whenever the overlay is enabled).

        ``every_frame``: a running run's, followed each frame; the legend's numbers then change a few
        times a second, not every frame (unreadable, and laying the legend out again is most of the cost).
        """
        self._source = source
        if not every_frame or not self._every_frame:
            self._frames_since_labels = 0
        self._every_frame = every_frame
        if self._enabled:
            self._refresh()

    def hide(self) -> None:
        """Nothing to show (no run in view): forget the source and clear the items."""
        self._source = None
        self._clear()

    def label_text(self, item: pg.PlotCurveItem | str | None = None) -> str:
        """The legend's text for ``item`` (one of :attr:`items`; ``None``: the first row, the scale; :data:`LAW_ROW`:
        the law's)."""
        return self._texts.get(self._keys[item], "")

    def _refresh(self) -> None:
        if not self._enabled or self._source is None:
            self._clear()
            return
        try:
            terms = self._source()
        except ArgError:
            self._clear()
            for item in self._keys:
                self._set_label(item, UNAVAILABLE if item is None else "")
            self.legend.show()
            return
        if terms is None:
            self._clear()
        else:
            self.show(terms)

    def show(self, terms: LawTerms) -> None:
        """Draw ``terms``: the arrows scaled to :data:`ARROW_SECONDS`, the ellipse to :data:`ELLIPSE_RADIANS`."""
        x, y = terms.tip
        (left, right), _ = self._plot.getViewBox().viewRange()
        head_max = HEAD_MAX_SHARE * (right - left)
        arrows = (
            (self.feed_forward, terms.feed_forward),
            (self.correction, terms.correction),
            (self.tip_velocity, terms.tip_velocity),
        )
        for item, (vx, vy) in arrows:
            item.setData(*_arrow(x, y, ARROW_SECONDS * vx, ARROW_SECONDS * vy, head_max), connect="finite")
            item.show()
        self.ellipse.setData(*terms.ellipse(ELLIPSE_RADIANS))
        self.ellipse.show()
        if self._frames_since_labels == 0:
            major, minor = terms.semi_axes
            self._set_label(None, HEADER)
            self._set_label(LAW_ROW, law_line(terms.law))
            self._set_label(self.feed_forward, f"ẋ* feed-forward: {_speed(terms.feed_forward)}")
            self._set_label(self.correction, f"−Kδ correction: {_speed(terms.correction)}")
            moved = _speed(terms.tip_velocity) if math.isfinite(math.hypot(*terms.tip_velocity)) else "undefined here"
            self._set_label(self.tip_velocity, f"J dq/dt the law gives: {moved}")
            self._set_label(
                self.ellipse, f"J Jᵀ ellipse, {ELLIPSE_RADIANS:g} rad: σ {major:.3g}, {minor:.3g} m/s per rad/s"
            )
        if self._every_frame:
            self._frames_since_labels = (self._frames_since_labels + 1) % LABEL_EVERY_FRAMES
        self.legend.show()

    def _set_label(self, item: pg.PlotCurveItem | str | None, text: str) -> None:
        key = self._keys[item]
        # Only when it changes: laying the legend out again costs more than the rest of the overlay's drawing.
        if self._texts.get(key) != text:
            self._texts[key] = text
            label = self.legend.getLabel(key)
            if label is not None:
                label.setText(text)

    def _clear(self) -> None:
        for item in self.items:
            item.setData([], [])
            item.hide()
        self.legend.hide()


class LawToggle(QObject):
    """The toggle of the overlay: ``action`` (View → Show the law's terms), a tool button floating on ``canvas``,
    and the choice kept in ``settings`` for the next launch."""

    MARGIN = 8
    #: Pixels kept clear below the button for the canvas's x axis.
    AXIS_SPACE = 40

    def __init__(self, canvas: QWidget, overlay: LawOverlay, action: QAction, settings: QSettings) -> None:
        super().__init__(canvas)
        self._canvas = canvas
        self._overlay = overlay
        self._settings = settings
        self.button = QToolButton(canvas)
        self.button.setObjectName("lawTermsButton")
        self.button.setDefaultAction(action)
        # Pressed in, green-edged, while on: the platform's own checked look is faint on a white canvas.
        self.button.setStyleSheet(
            "#lawTermsButton { background: rgba(255, 255, 255, 230); border: 1px solid #b0b0b0; border-radius: 3px;"
            " padding: 2px 6px; }"
            " #lawTermsButton:checked { background: #dff3e3; border: 1px solid #2e8b4a; }"
        )
        canvas.installEventFilter(self)
        shown = str(settings.value(SETTINGS_KEY, "false")).lower() == "true"  # INI files give back text
        action.setChecked(shown)
        overlay.set_enabled(shown)
        action.toggled.connect(self._toggled)
        self._place()

    def _toggled(self, checked: bool) -> None:
        self._overlay.set_enabled(checked)
        self._settings.setValue(SETTINGS_KEY, "true" if checked else "false")

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:
        if event.type() == QEvent.Type.Resize:
            self._place()
        return False

    def _place(self) -> None:
        """At the canvas's bottom right, above the x axis (the check note takes the top)."""
        self.button.adjustSize()
        x = self._canvas.width() - self.button.width() - self.MARGIN
        y = self._canvas.height() - self.button.height() - self.AXIS_SPACE - self.MARGIN
        self.button.move(max(0, x), max(0, y))
        self.button.raise_()
