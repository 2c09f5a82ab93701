"""The one path for what the user is told: status bar text, and a non-modal banner naming the error code."""

from __future__ import annotations

import math
import sys
import time
import traceback
from collections.abc import Callable
from types import TracebackType

from PySide6.QtCore import QObject, QRect, Qt, Signal
from PySide6.QtGui import QPainter, QPaintEvent, QResizeEvent
from PySide6.QtWidgets import QFrame, QHBoxLayout, QLabel, QStatusBar, QStyle, QStyleOption, QToolButton, QWidget

from app.model.texts import elide_at_word, wrap_tip
from core import SimulationError

INTERNAL_ERROR = "INTERNAL_ERROR"
#: A message stays this long (clock seconds) before a running run's progress line, redrawn every frame, covers it.
HOLD_SECONDS = 2.0


class ErrorBanner(QFrame):
    """A dismissable strip above the canvas: the error code in bold, then what to do about it."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("errorBanner")
        self.setFrameShape(QFrame.Shape.StyledPanel)
        self.setStyleSheet(
            "#errorBanner { background: #fdecea; border: 1px solid #e0a0a0; border-radius: 3px; }"
            "#errorBannerText { color: #611a15; }"
        )
        layout = QHBoxLayout(self)
        layout.setContentsMargins(8, 4, 4, 4)
        self.text_label = QLabel(self)
        self.text_label.setObjectName("errorBannerText")
        self.text_label.setWordWrap(True)
        self.text_label.setTextFormat(Qt.TextFormat.RichText)
        self.text_label.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        layout.addWidget(self.text_label, 1)
        self.close_button = QToolButton(self)
        self.close_button.setObjectName("errorBannerClose")
        self.close_button.setText("✕")
        self.close_button.setToolTip(wrap_tip("Dismiss this message"))
        self.close_button.setAutoRaise(True)
        self.close_button.clicked.connect(self.hide)
        layout.addWidget(self.close_button, 0, Qt.AlignmentFlag.AlignTop)
        self.code = ""
        self.message = ""
        # While the mouse button is held on the canvas, showing or hiding the banner would move
        # the canvas under the pointer: the change waits for the release.
        self._held = False
        self._wanted_visible = False
        self.close_button.clicked.connect(lambda: setattr(self, "_wanted_visible", False))
        self.hide()

    def show_error(self, code: str, message: str) -> None:
        """Show ``code`` and ``message`` until dismissed or replaced."""
        self.code = code
        self.message = message
        self.text_label.setText(f"<b>{_escape(code)}</b> — {_escape(message)}")
        self._set_visible(True)

    def dismiss(self) -> None:
        """Hide the banner (at the release, while the button is held on the canvas)."""
        self._set_visible(False)

    def hold(self, held: bool) -> None:
        """Keep the banner as it is while ``held``; at the release, show or hide it as asked meanwhile."""
        self._held = held
        if not held:
            self.setVisible(self._wanted_visible)

    def _set_visible(self, visible: bool) -> None:
        self._wanted_visible = visible
        if not self._held:
            self.setVisible(visible)


class ElidingStatusBar(QStatusBar):
    """A status bar whose message, when too long for the space beside its permanent widgets, is cut at a word
    with "…", the whole text in its tooltip (Qt's own cuts it mid-word: "slow the cu")."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("statusBar")
        #: The message as drawn now: whole, or cut at a word.
        self.shown_message = ""
        self.messageChanged.connect(self._update_tooltip)

    def message_rect(self) -> QRect:
        """Where the message is drawn: Qt's margins, left of the first permanent widget shown (or the size grip)."""
        right = self.width() - 12
        for child in self.findChildren(QWidget, options=Qt.FindChildOption.FindDirectChildrenOnly):
            # While a message shows, Qt hides every widget but the permanent ones.
            if child.isVisible() and child.x() > 0:
                right = min(right, child.x() - 2)
        return QRect(6, 0, max(0, right - 6), self.height())

    def _update_tooltip(self) -> None:
        message = self.currentMessage()
        width = self.message_rect().width()
        metrics = self.fontMetrics()
        self.shown_message = elide_at_word(message, lambda text: metrics.horizontalAdvance(text) <= width)
        tip = wrap_tip(message) if self.shown_message != message else ""
        if tip != self.toolTip():
            self.setToolTip(tip)

    def resizeEvent(self, event: QResizeEvent) -> None:
        super().resizeEvent(event)
        self._update_tooltip()

    def paintEvent(self, event: QPaintEvent) -> None:
        super().paintEvent(event)
        if not self.currentMessage():
            return
        # The permanent widgets may have grown since the message came: measure again, then draw over Qt's text.
        self._update_tooltip()
        rect = self.message_rect()
        painter = QPainter(self)
        painter.setClipRect(rect)
        painter.fillRect(rect, self.palette().window())
        option = QStyleOption()
        option.initFrom(self)
        self.style().drawPrimitive(QStyle.PrimitiveElement.PE_PanelStatusBar, option, painter, self)
        painter.setPen(self.palette().windowText().color())
        flags = Qt.AlignmentFlag.AlignLeading | Qt.AlignmentFlag.AlignVCenter | Qt.TextFlag.TextSingleLine
        painter.drawText(rect, int(flags), self.shown_message)
        painter.end()


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


class MessageCenter(QObject):
    """Everything the user is told goes through here; nothing else shows errors.

    ``error_reported`` carries ``(code, message)`` for each error shown.
    """

    error_reported = Signal(str, str)

    def __init__(
        self,
        status_bar: QStatusBar,
        banner: ErrorBanner,
        parent: QObject | None = None,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        super().__init__(parent)
        self._status_bar = status_bar
        self._banner = banner
        self._clock = clock
        self._said_at = -math.inf
        # The banner shows an error about the inputs (a refused start, a bad file), not a
        # run the table keeps: changing the inputs removes its cause.
        self._banner_about_inputs = False

    def info(self, text: str, timeout_ms: int = 0) -> None:
        """Say what is happening, in the status bar (until the next message, or for ``timeout_ms``)."""
        self._said_at = self._clock()
        self._status_bar.showMessage(text, timeout_ms)

    def progress(self, text: str, replaces: tuple[str, ...] = ()) -> None:
        """A running run's line, said at every frame; a message said less than :data:`HOLD_SECONDS` ago stays instead,
        unless it starts with one of ``replaces`` (the run's own earlier words, which this line brings up to date).

        Without the wait, an answer to something the user did while a run goes (a refused
        export, say) would be covered a frame later, before anyone could read it.
        """
        current = self._status_bar.currentMessage()
        if self._clock() - self._said_at >= HOLD_SECONDS or (replaces and current.startswith(replaces)):
            self._status_bar.showMessage(text)

    def error(self, error: SimulationError) -> None:
        """Show a simulation error: status bar and banner, both naming the code."""
        self._show(error.code, error.message)
        self._banner_about_inputs = error.partial is None or len(error.partial) == 0

    def inputs_changed(self, hint: str) -> None:
        """The parameters, strokes or runs changed: say ``hint`` instead of what may no longer hold.

        The banner goes too when its error was about the inputs; an error of a run in the
        table stays until dismissed or the next run.
        """
        self._said_at = self._clock()
        self._status_bar.showMessage(hint)
        if self._banner_about_inputs:
            self._banner_about_inputs = False
            self._banner.dismiss()

    def unexpected(self, exception: BaseException) -> None:
        """Show a bug as a short message (its traceback goes to stderr for a report, never to the user's eyes)."""
        traceback.print_exception(type(exception), exception, exception.__traceback__)
        text = str(exception) or type(exception).__name__
        self._show(
            INTERNAL_ERROR,
            f"Something went wrong inside twolink ({type(exception).__name__}: {text}). "
            "The window keeps working; please report this.",
        )

    def dismiss(self) -> None:
        """Hide the banner (a new run or action starts afresh)."""
        self._banner.dismiss()

    def _show(self, code: str, message: str) -> None:
        self._said_at = self._clock()
        self._status_bar.showMessage(f"{code}: {message}")
        self._banner.show_error(code, message)
        self.error_reported.emit(code, message)


ExceptionHook = Callable[[type[BaseException], BaseException, "TracebackType | None"], object]


def show_exceptions_in(messages: MessageCenter) -> ExceptionHook:
    """Route unhandled exceptions to ``messages`` instead of a traceback; returns the hook it replaced.

    Qt swallows exceptions raised in slots after printing them, so without this a bug would
    show the user nothing but a console traceback (or nothing at all).
    """
    previous_hook = sys.excepthook

    def show_instead_of_traceback(
        exception_type: type[BaseException], exception: BaseException, trace: TracebackType | None
    ) -> None:
        if issubclass(exception_type, KeyboardInterrupt):
            previous_hook(exception_type, exception, trace)
            return
        messages.unexpected(exception.with_traceback(trace))

    sys.excepthook = show_instead_of_traceback
    return previous_hook
