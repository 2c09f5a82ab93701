"""The scrub bar under the time plots: play/pause, step a sample back or on, a time slider and the playback speed."""

from __future__ import annotations

from collections.abc import Callable

from PySide6.QtCore import Qt, QTimer
from PySide6.QtGui import QHideEvent, QKeyEvent, QMouseEvent
from PySide6.QtWidgets import QComboBox, QHBoxLayout, QLabel, QSlider, QStyle, QToolButton, QWidget

from app.model.playhead import SPEEDS, Playhead
from app.model.texts import wrap_tip
from core.checks import shown

#: The slider's resolution: a run of any length is this many slider steps (the step buttons go one sample).
SLIDER_STEPS = 10_000
#: Playback redraws at most this often (ms); each tick moves by the real time elapsed.
PLAY_INTERVAL_MS = 16
SCRUB_TIP = (
    "Show the selected run at any time: drag, or click where to go. With the slider focused, ← and → step one "
    "sample (Shift: 1% of the run), Home and End go to the ends, and K plays or pauses"
)


class _ScrubSlider(QSlider):
    """A horizontal slider that jumps to where it is clicked, with the scrub bar's keys."""

    def __init__(self, bar: ScrubBar) -> None:
        super().__init__(Qt.Orientation.Horizontal)
        self._bar = bar

    def mousePressEvent(self, event: QMouseEvent) -> None:
        if event.button() == Qt.MouseButton.LeftButton:
            # A click on the groove goes there (Qt's default moves a page towards it).
            value = QStyle.sliderValueFromPosition(
                self.minimum(), self.maximum(), round(event.position().x()), max(1, self.width())
            )
            self.setValue(value)
        super().mousePressEvent(event)

    def keyPressEvent(self, event: QKeyEvent) -> None:
        playhead = self._bar.playhead
        shift = bool(event.modifiers() & Qt.KeyboardModifier.ShiftModifier)
        key = event.key()
        if key in (Qt.Key.Key_Left, Qt.Key.Key_Right):
            direction = 1 if key == Qt.Key.Key_Right else -1
            if shift:
                playhead.big_step(direction)
            else:
                playhead.step(direction)
        elif key == Qt.Key.Key_Home:
            playhead.pause()
            playhead.seek_fraction(0.0)
        elif key == Qt.Key.Key_End:
            playhead.pause()
            playhead.seek_fraction(1.0)
        elif key == Qt.Key.Key_K:
            self._bar.toggle_playing()
        else:
            super().keyPressEvent(event)


class ScrubBar(QWidget):
    """Drives a :class:`Playhead`; shows its time. ``clock`` (seconds) is injectable so tests set the pace."""

    def __init__(self, playhead: Playhead, clock: Callable[[], float], parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("scrubBar")
        self.playhead = playhead
        self._clock = clock
        self._last_tick = 0.0
        self._allowed = True
        style = self.style()
        self.play_button = self._button(
            "playButton", style.standardIcon(QStyle.StandardPixmap.SP_MediaPlay), "Play (K)"
        )
        self.play_button.clicked.connect(self.toggle_playing)
        self.back_button = self._button(
            "stepBackButton", style.standardIcon(QStyle.StandardPixmap.SP_MediaSeekBackward), "One sample back (←)"
        )
        self.back_button.clicked.connect(lambda: playhead.step(-1))
        self.forward_button = self._button(
            "stepForwardButton", style.standardIcon(QStyle.StandardPixmap.SP_MediaSeekForward), "One sample on (→)"
        )
        self.forward_button.clicked.connect(lambda: playhead.step(1))
        self.slider = _ScrubSlider(self)
        self.slider.setObjectName("scrubSlider")
        self.slider.setRange(0, SLIDER_STEPS)
        self.slider.setToolTip(wrap_tip(SCRUB_TIP))
        self.slider.valueChanged.connect(self._slid)
        self.time_label = QLabel()
        self.time_label.setObjectName("scrubTime")
        widest = self.time_label.fontMetrics().horizontalAdvance("t = -0000.000 / -0000.000 s  #0000000")
        self.time_label.setMinimumWidth(widest)
        self.speed_box = QComboBox()
        self.speed_box.setObjectName("speedBox")
        self.speed_box.setToolTip(wrap_tip("Playback speed: simulated seconds per second"))
        for speed in SPEEDS:
            self.speed_box.addItem(f"{speed:g}×", speed)
        self.speed_box.setCurrentIndex(SPEEDS.index(1.0))
        self.speed_box.currentIndexChanged.connect(self._speed_chosen)
        layout = QHBoxLayout(self)
        layout.setContentsMargins(4, 0, 4, 2)
        for widget in (self.play_button, self.back_button, self.forward_button):
            layout.addWidget(widget)
        layout.addWidget(self.slider, 1)
        layout.addWidget(self.time_label)
        layout.addWidget(self.speed_box)
        self._timer = QTimer(self)
        self._timer.setInterval(PLAY_INTERVAL_MS)
        self._timer.timeout.connect(self.tick)
        playhead.moved.connect(self._show_time)
        playhead.playing_changed.connect(self._playing_changed)
        self._show_time()

    def _button(self, name: str, icon: object, tip: str) -> QToolButton:
        button = QToolButton()
        button.setObjectName(name)
        button.setIcon(icon)  # type: ignore[arg-type]
        button.setToolTip(tip)
        button.setAutoRaise(True)
        return button

    def set_allowed(self, allowed: bool) -> None:
        """Scrubbing is allowed (no run is going); the bar is enabled when there is a run to scrub too."""
        self._allowed = allowed
        if not allowed:
            self.playhead.pause()
        self._show_time()

    def hideEvent(self, event: QHideEvent) -> None:
        # A closed window leaves no play timer running.
        self.playhead.pause()
        super().hideEvent(event)

    def toggle_playing(self) -> None:
        """Play or pause the run shown."""
        if self._allowed:
            self.playhead.toggle_playing()

    def tick(self) -> None:
        """Move the playhead by the real time since the last tick (the play timer calls it)."""
        now = self._clock()
        elapsed, self._last_tick = now - self._last_tick, now
        self.playhead.advance(max(0.0, elapsed))

    def _playing_changed(self, playing: bool) -> None:
        icon = QStyle.StandardPixmap.SP_MediaPause if playing else QStyle.StandardPixmap.SP_MediaPlay
        self.play_button.setIcon(self.style().standardIcon(icon))
        self.play_button.setToolTip("Pause (K)" if playing else "Play (K)")
        if playing:
            self._last_tick = self._clock()
            self._timer.start()
        else:
            self._timer.stop()

    def _speed_chosen(self, index: int) -> None:
        self.playhead.speed = float(self.speed_box.itemData(index))

    def _slid(self, value: int) -> None:
        self.playhead.seek_fraction(value / SLIDER_STEPS)

    def _show_time(self) -> None:
        playhead = self.playhead
        has_run = playhead.run is not None and self._allowed
        for widget in (self.play_button, self.back_button, self.forward_button, self.slider):
            widget.setEnabled(has_run)
        if playhead.run is None:
            self.time_label.setText("no run selected")
            return
        self.slider.blockSignals(True)
        self.slider.setValue(round(playhead.fraction * SLIDER_STEPS))
        self.slider.blockSignals(False)
        end = playhead.span[1]
        # The time of the sample shown (the readouts' and the CSV row's), not the time the slider asked for.
        at = float(playhead.run.result.t[playhead.index])
        self.time_label.setText(f"t = {shown(at, 3)} / {shown(end, 3)} s  #{playhead.index + 1}")
