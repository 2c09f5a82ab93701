"""Live numbers of a run (t, q1, q2, |δ|, the Jacobian's conditioning, its law), the pointer's x, y, r, and the
check-before-run note, above the canvas."""

from __future__ import annotations

import math

from PySide6.QtCore import QEvent, QObject, QPointF, Qt, Signal
from PySide6.QtGui import QMouseEvent, QResizeEvent
from PySide6.QtWidgets import QFrame, QHBoxLayout, QLabel, QSizePolicy, QWidget

from app.canvas.canvas import ArmCanvas
from app.model.law_choice import law_text
from app.model.texts import wrap_tip
from core import Arm
from core.checks import shown
from core.law import Law

# Below this |sin q2| the arm is near a singular pose: the readout turns orange (as the canvas bands).
POOR_CONDITIONING = 0.2
NORMAL_STYLE = "color: #202020;"
POOR_STYLE = "color: #c05000; font-weight: bold;"
FIELDS: tuple[tuple[str, str, str, str], ...] = (
    # (key, label, widest text shown, tooltip)
    ("t", "t", "-9999.999 s", "Time of the sample shown (s)"),
    ("q1", "q1", "-999.999 rad", "Angle of link 1 from the x axis (rad)"),
    ("q2", "q2", "-999.999 rad", "Angle of link 2 relative to link 1 (rad)"),
    ("error", "|δ|", "9.99e-99 m", "Tracking error |x − x*| (m)"),
    (
        "conditioning",
        "|sin q2|",
        "0.000",
        "Conditioning of the Jacobian, |sin q2|: 1 is best, 0 is singular (the ring's edges), where resolved rate "
        "stops and damped least squares trades a small error for bounded joint rates",
    ),
)
PANEL_TIP = "The running run's latest sample, or the selected run's last sample"
LAW_CAPTION = "law: "
LAW_TIP = "The control law of the run shown (Law in the panel chooses the next run's)"

# The pointer over the canvas, in metres with 3 decimals; each value as wide as its widest text, always.
POINTER_FIELDS: tuple[tuple[str, str], ...] = (
    ("x", "Pointer position over the canvas, x (m)"),
    ("y", "Pointer position over the canvas, y (m)"),
    ("r", "Pointer distance from the base, r = √(x² + y²) (m): the arm reaches |l1 − l2| < r < l1 + l2"),
)
POINTER_WIDEST = "-99.999"
BLANK = "—"


def _add_field(layout: QHBoxLayout, label: str, name: str, widest: str, tooltip: str, spacing: int) -> QLabel:
    """Add ``label`` and its value (blank for now) to ``layout``; the value's label, named ``name``."""
    caption = QLabel(label)
    caption.setToolTip(wrap_tip(tooltip))
    value = QLabel(BLANK)
    value.setObjectName(name)
    value.setToolTip(wrap_tip(tooltip))
    value.setAlignment(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
    # A fixed width: digits changing at display rate, or the pointer moving, never re-lay out the window.
    value.setFixedWidth(value.fontMetrics().horizontalAdvance(widest) + 4)
    layout.addWidget(caption)
    layout.addWidget(value)
    layout.addSpacing(spacing)
    return value


class ReadoutPanel(QFrame):
    """One row of numbers for the latest sample of the running run, or the last sample of the selected one."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("readoutPanel")
        self.setToolTip(wrap_tip(PANEL_TIP))
        layout = QHBoxLayout(self)
        layout.setContentsMargins(6, 1, 6, 1)
        layout.setSpacing(4)
        self.value_labels: dict[str, QLabel] = {}
        for key, label, widest, tooltip in FIELDS:
            value = _add_field(layout, label, f"readout_{key}", widest, tooltip, spacing=6)
            value.setStyleSheet(NORMAL_STYLE)
            self.value_labels[key] = value
        self.law_label = self._law_field(layout)
        # The pointer's x, y, r: a strip of their own, which the window puts in the status bar (as
        # image editors do): beside the run's numbers they do not fit a canvas 600 px wide.
        self.pointer_strip = QWidget()
        self.pointer_strip.setObjectName("pointerReadout")
        pointer = QHBoxLayout(self.pointer_strip)
        pointer.setContentsMargins(4, 0, 4, 0)
        pointer.setSpacing(2)
        self.pointer_labels: dict[str, QLabel] = {
            key: _add_field(pointer, key, f"pointer_{key}", POINTER_WIDEST, tooltip, spacing=4)
            for key, tooltip in POINTER_FIELDS
        }
        pointer.addWidget(QLabel("m"))
        self.setSizePolicy(QSizePolicy.Policy.Preferred, QSizePolicy.Policy.Fixed)
        self._poor = False
        self._degrees = False
        self._last: tuple[Arm, float, float, float, float, float] | None = None
        self.values: dict[str, float] = {}
        self.pointer: tuple[float, float] | None = None
        self._tracker: PointerTracker | None = None

    @staticmethod
    def _law_field(layout: QHBoxLayout) -> ElidedLabel:
        """The run's law, last: not of a fixed width as the numbers are (it changes once a run, not every frame), it
        takes what they leave (its caption with it), so the window still fits 1024 px."""
        value = ElidedLabel(LAW_CAPTION + BLANK)
        value.setObjectName("readout_law")
        value.setToolTip(wrap_tip(LAW_TIP))
        value.setSizePolicy(QSizePolicy.Policy.Ignored, QSizePolicy.Policy.Preferred)
        layout.addWidget(value, 1)
        return value

    def show_sample(self, arm: Arm, t: float, q1: float, q2: float, dx: float, dy: float) -> None:
        """Show one sample's numbers; the conditioning comes from ``arm``."""
        self._last = (arm, t, q1, q2, dx, dy)
        conditioning = float(arm.conditioning(q2))
        error = math.hypot(dx, dy)
        self.values = {"t": t, "q1": q1, "q2": q2, "error": error, "conditioning": conditioning}
        labels = self.value_labels
        labels["t"].setText(f"{shown(t, 3)} s")
        if self._degrees:
            labels["q1"].setText(f"{shown(math.degrees(q1), 2)}°")
            labels["q2"].setText(f"{shown(math.degrees(q2), 2)}°")
        else:
            labels["q1"].setText(f"{shown(q1, 3)} rad")
            labels["q2"].setText(f"{shown(q2, 3)} rad")
        labels["error"].setText(f"{error:.2e} m")
        labels["conditioning"].setText(shown(conditioning, 3))
        poor = conditioning < POOR_CONDITIONING
        if poor != self._poor:
            self._poor = poor
            labels["conditioning"].setStyleSheet(POOR_STYLE if poor else NORMAL_STYLE)

    def show_law(self, law: Law | None) -> None:
        """The law of the run whose samples are shown (``None``: not recorded); it stays until :meth:`clear`."""
        text = LAW_CAPTION + (BLANK if law is None else law_text(law))
        self.law_label.set_full_text(text)
        # Where the strip is too narrow for it (1024 px), hovering the strip still says it.
        self.setToolTip(wrap_tip(f"{PANEL_TIP}; {text}"))

    def set_degrees(self, degrees: bool) -> None:
        """Show the joint angles in degrees (True) or radians; the sample shown is shown again."""
        self._degrees = degrees
        if self._last is not None and self.values:
            self.show_sample(*self._last)

    def show_pointer(self, x: float, y: float) -> None:
        """The pointer is over the canvas at ``(x, y)`` (m)."""
        self.pointer = (x, y)
        labels = self.pointer_labels
        labels["x"].setText(shown(x, 3))
        labels["y"].setText(shown(y, 3))
        labels["r"].setText(shown(math.hypot(x, y), 3))

    def clear_pointer(self) -> None:
        """The pointer left the canvas."""
        self.pointer = None
        for label in self.pointer_labels.values():
            label.setText(BLANK)

    def follow_pointer(self, canvas: ArmCanvas) -> None:
        """Show where the pointer is while it is over ``canvas``'s plot area, with or without a button held."""
        self._tracker = PointerTracker(canvas, self)

    def clear(self) -> None:
        """No sample to show."""
        self.values = {}
        for label in self.value_labels.values():
            label.setText(BLANK)
        self.law_label.set_full_text(LAW_CAPTION + BLANK)
        if self._poor:
            self._poor = False
            self.value_labels["conditioning"].setStyleSheet(NORMAL_STYLE)


class ElidedLabel(QLabel):
    """A label that shows as much of ``full_text`` as its width holds, ending in "…" (nothing when not even that fits)."""

    def __init__(self, text: str = "") -> None:
        super().__init__()
        self.full_text = ""
        self.set_full_text(text)

    def set_full_text(self, text: str) -> None:
        """Show ``text``, or as much of it as fits."""
        self.full_text = text
        self._elide()

    def resizeEvent(self, event: QResizeEvent) -> None:
        super().resizeEvent(event)
        self._elide()

    def _elide(self) -> None:
        width = self.contentsRect().width()
        self.setText(self.fontMetrics().elidedText(self.full_text, Qt.TextElideMode.ElideRight, width))


class PointerTracker(QObject):
    """Tells ``panel`` where the pointer is over ``canvas``'s plot area, in data coordinates, and when it leaves.

    It watches the viewport's own mouse moves and maps them as pyqtgraph does (view → scene →
    ``ViewBox.mapSceneToView``), rather than the scene's ``sigMouseMoved``: that one is rate
    limited (pyqtgraph's ``mouseRateLimit``, so the last move before the pointer rests can be
    dropped), and the canvas keeps the moves of a stroke being drawn from the scene.
    """

    def __init__(self, canvas: ArmCanvas, panel: ReadoutPanel) -> None:
        super().__init__(panel)
        self.canvas = canvas
        self.panel = panel
        viewport = canvas.viewport()
        viewport.setMouseTracking(True)  # moves without a button held
        viewport.installEventFilter(self)

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:
        kind = event.type()
        if kind == QEvent.Type.MouseMove and isinstance(event, QMouseEvent):
            self._moved_to(event.position())
        elif kind == QEvent.Type.Leave:
            self.panel.clear_pointer()
        return False

    def _moved_to(self, position: QPointF) -> None:
        scene_point = self.canvas.mapToScene(position.toPoint())
        view = self.canvas.getPlotItem().getViewBox()
        if not view.sceneBoundingRect().contains(scene_point):
            self.panel.clear_pointer()  # over an axis, not the plot
            return
        point = view.mapSceneToView(scene_point)
        self.panel.show_pointer(float(point.x()), float(point.y()))


class CheckNote(QLabel):
    """What the check before run found in the pending strokes, floating over the top of ``host`` (the canvas).

    It floats rather than taking a row of the layout, so showing it never resizes the
    canvas (whose view would then change its range). Hidden when there is nothing to say.
    """

    MARGIN = 8
    #: The pixels the note takes at the top of its host (0 when hidden): the canvas keeps them clear of the ring.
    space_changed = Signal(int)

    def __init__(self, host: QWidget) -> None:
        super().__init__(host)
        self.setObjectName("checkNoteLabel")
        self.setWordWrap(True)
        self.setTextFormat(Qt.TextFormat.PlainText)
        self.setStyleSheet(
            "#checkNoteLabel { background: rgba(255, 246, 229, 235); border: 1px solid #f0c080;"
            " border-radius: 3px; padding: 3px 6px; color: #5a3a00; }"
        )
        self.setToolTip(
            wrap_tip(
                "Check before run: purple parts leave the ring, orange parts are faster than vmax, "
                "dashed teal parts will be slowed to vmax (Retime to vmax)"
            )
        )
        host.installEventFilter(self)
        self.hide()

    def set_note(self, text: str) -> None:
        """Show ``text`` (``""`` hides the note)."""
        if text == self.text() and self.isVisible() == bool(text):
            return
        self.setText(text)
        self.setVisible(bool(text))
        if text:
            self._place()
            self.raise_()
        else:
            self.space_changed.emit(0)

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:
        if event.type() == QEvent.Type.Resize and self.isVisible():
            self._place()
        return False

    def _place(self) -> None:
        host = self.parentWidget()
        if host is None:
            return
        # Clear of the y axis on the left; as wide as the canvas allows.
        left = 64
        width = max(120, host.width() - left - self.MARGIN)
        self.setFixedWidth(width)
        self.setFixedHeight(self.heightForWidth(width))
        self.move(left, self.MARGIN)
        self.space_changed.emit(self.height() + 2 * self.MARGIN)
