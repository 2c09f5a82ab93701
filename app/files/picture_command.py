"""File → Export picture…: the size dialog (a scale of the screen's size, or a width in pixels), then where and what."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from PySide6.QtCore import QSettings
from PySide6.QtWidgets import (
    QDialog,
    QDoubleSpinBox,
    QFileDialog,
    QGridLayout,
    QLabel,
    QRadioButton,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

import pyqtgraph as pg

from app.files.export_dialog import export_buttons, show_export_dialog
from app.files.folders import FileKind, FolderMemory
from app.files.picture_export import (
    BOTH,
    CANVAS,
    MAX_PICTURE_SIDE,
    MAX_SCALE,
    MIN_PICTURE_SIDE,
    MIN_SCALE,
    PICTURE_FILTERS,
    PLOTS,
    PictureSize,
    choice_for,
    export_picture,
    picture_items,
    screen_size,
)
from app.model.texts import wrap_tip
from app.services.messages import MessageCenter
from core import SimulationError

_SETTINGS_KEY = "picture/"
_NAMES = {CANVAS: "canvas", PLOTS: "time plots", BOTH: "both"}


class PictureDialog(QDialog):
    """Asks how big the picture is; ``screen`` holds each choice's size on screen (canvas, plots, both) to show the
    pixels each gets."""

    def __init__(
        self, initial: PictureSize, screen: dict[str, tuple[float, float]], parent: QWidget | None = None
    ) -> None:
        super().__init__(parent)
        self.setObjectName("pictureDialog")
        self.setWindowTitle("Export picture")
        self._screen = screen
        self.scale_radio = QRadioButton("Scale of the screen's size")
        self.scale_radio.setObjectName("pictureScaleRadio")
        self.scale_spin = QDoubleSpinBox()
        self.scale_spin.setObjectName("pictureScaleSpin")
        self.scale_spin.setRange(MIN_SCALE, MAX_SCALE)
        self.scale_spin.setDecimals(2)
        self.scale_spin.setSingleStep(0.5)
        self.scale_spin.setSuffix(" ×")
        self.scale_spin.setToolTip(wrap_tip(f"Pixels of the picture per pixel on screen ({MIN_SCALE:g}–{MAX_SCALE:g})"))
        self.width_radio = QRadioButton("Width")
        self.width_radio.setObjectName("pictureWidthRadio")
        self.width_spin = QSpinBox()
        self.width_spin.setObjectName("pictureWidthSpin")
        self.width_spin.setRange(MIN_PICTURE_SIDE, MAX_PICTURE_SIDE)
        self.width_spin.setSuffix(" px")
        self.width_spin.setToolTip(wrap_tip("The picture's width; its height keeps the view's proportions"))
        self.size_label = QLabel()
        self.size_label.setObjectName("pictureSizeLabel")
        self.size_label.setWordWrap(True)
        self.buttons, self.export_button = export_buttons(self, "pictureExportButton")
        grid = QGridLayout()
        grid.addWidget(self.scale_radio, 0, 0)
        grid.addWidget(self.scale_spin, 0, 1)
        grid.addWidget(self.width_radio, 1, 0)
        grid.addWidget(self.width_spin, 1, 1)
        layout = QVBoxLayout(self)
        layout.addLayout(grid)
        layout.addWidget(self.size_label)
        layout.addWidget(self.buttons)
        self.width_radio.setChecked(initial.by_width)
        self.scale_radio.setChecked(not initial.by_width)
        self.scale_spin.setValue(initial.scale)
        self.width_spin.setValue(initial.width)
        for radio in (self.scale_radio, self.width_radio):
            radio.toggled.connect(self._update_sizes)
        self.scale_spin.valueChanged.connect(self._choose(self.scale_radio))
        self.width_spin.valueChanged.connect(self._choose(self.width_radio))
        self._update_sizes()

    def _choose(self, radio: QRadioButton) -> Callable[..., None]:
        def chosen(*_: object) -> None:
            # Typing a value picks its way of sizing: the user meant that one.
            radio.setChecked(True)
            self._update_sizes()

        return chosen

    def picture_size(self) -> PictureSize:
        """The size as chosen."""
        return PictureSize(self.width_radio.isChecked(), self.scale_spin.value(), self.width_spin.value())

    def _update_sizes(self) -> None:
        """Say what each picture becomes (the Save dialog's type says which is written); Export waits while none
        of them fits the bounds."""
        size = self.picture_size()
        lines, problems = [], []
        for what, (width, height) in self._screen.items():
            pixels = size.pixels(width, height)
            lines.append(f"{_NAMES[what].capitalize()}: {pixels[0]} × {pixels[1]} px")
            if problem := size.problem(width, height):
                problems.append(f"{_NAMES[what].capitalize()}: {problem}")
        self.size_label.setText("\n".join(lines + problems))
        self.size_label.setStyleSheet("color: #b00020;" if problems else "")
        self.export_button.setEnabled(len(problems) < len(self._screen))


@dataclass(eq=False)
class PictureCommand:
    """What File → Export picture… does, from the size dialog to the written file; everything said goes through
    ``messages``."""

    parent: QWidget
    settings: QSettings
    folders: FolderMemory
    messages: MessageCenter
    canvas: pg.PlotWidget
    time_plots: pg.GraphicsLayoutWidget
    #: The dialog while it is open (tests fill it in as a user would).
    dialog: PictureDialog | None = field(default=None, init=False)
    #: Whether the last picture asked for was written.
    last_ok: bool = field(default=False, init=False)

    def last_size(self) -> PictureSize:
        """The size of the last picture, or the screen's size at first."""
        try:
            by_width = str(self.settings.value(_SETTINGS_KEY + "by_width", "false")).lower() == "true"
            scale = float(str(self.settings.value(_SETTINGS_KEY + "scale", 1.0)))
            width = int(str(self.settings.value(_SETTINGS_KEY + "width", PictureSize().width)))
        except ValueError:
            return PictureSize()
        return PictureSize(by_width, min(max(scale, MIN_SCALE), MAX_SCALE), width)

    def start(self) -> bool:
        """Open the size dialog; True when it opened (the Save dialog follows its Export…)."""
        screen = {what: screen_size(picture_items(what, self.canvas, self.time_plots)) for what in _NAMES}
        dialog = PictureDialog(self.last_size(), screen, self.parent)
        self.dialog = show_export_dialog(dialog, lambda: self.export_at(dialog.picture_size()), self._forget_dialog)
        return True

    def _forget_dialog(self) -> None:
        self.dialog = None

    def export_at(self, size: PictureSize) -> bool:
        """Ask where (and what, by the file type), then write the picture at ``size``; True when written."""
        self.last_ok = False
        for key, value in (("by_width", size.by_width), ("scale", size.scale), ("width", size.width)):
            self.settings.setValue(_SETTINGS_KEY + key, value)
        folder = self.folders.last(FileKind.PICTURE)
        path, selected = QFileDialog.getSaveFileName(
            self.parent, "Export picture", str(folder / "twolink.png"), ";;".join(PICTURE_FILTERS)
        )
        if not path:
            return False
        self.folders.remember(FileKind.PICTURE, Path(path).parent)
        target, what, picture_format = choice_for(path, selected)
        problem = size.problem(*screen_size(picture_items(what, self.canvas, self.time_plots)))
        if problem:
            self.messages.info(f"Not exported: {problem}")
            return False
        try:
            written = export_picture(target, what, picture_format, self.canvas, self.time_plots, size)
        except SimulationError as error:
            self.messages.error(error)
            return False
        width, height = size.pixels(*screen_size(picture_items(what, self.canvas, self.time_plots)))
        self.messages.info(f"Saved the picture ({width} × {height} px) to {written}")
        self.last_ok = True
        return True
