"""The Export animation dialog: format, frame rate, size, speed, caption and δ plot, with what they give (frames,
seconds) before writing."""

from __future__ import annotations

from dataclasses import replace

from PySide6.QtGui import QStandardItemModel
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QDialog,
    QDoubleSpinBox,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

import numpy as np

from app.files.animation.settings import (
    FORMATS,
    MAX_ANIMATION_FRAMES,
    MAX_HEIGHT,
    MAX_SPEED,
    MAX_WIDTH,
    MIN_SPEED,
    AnimationFormat,
    AnimationSettings,
    missing_note,
)
from app.files.export_dialog import export_buttons
from app.files.frames_export import plan_frames
from app.model.texts import wrap_tip


def _spin(name: str, low: int, high: int, suffix: str, tip: str) -> QSpinBox:
    spin = QSpinBox()
    spin.setObjectName(name)
    # Wider than any limit: a value out of range is shown as a problem, not silently clamped.
    spin.setRange(1, 99_999)
    spin.setSuffix(suffix)
    spin.setToolTip(wrap_tip(f"{tip} ({low}–{high})"))
    return spin


def _speed_spin() -> QDoubleSpinBox:
    spin = QDoubleSpinBox()
    spin.setObjectName("animationSpeedSpin")
    spin.setDecimals(2)
    spin.setRange(0.01, 1000.0)
    spin.setSuffix(" ×")
    spin.setToolTip(
        wrap_tip(
            f"Simulated seconds per second of the animation: 1 is real time, 0.5 slow motion "
            f"({MIN_SPEED:g}–{MAX_SPEED:g})"
        )
    )
    return spin


def _check(name: str, text: str, tip: str) -> QCheckBox:
    check = QCheckBox(text)
    check.setObjectName(name)
    check.setToolTip(wrap_tip(tip))
    return check


class AnimationDialog(QDialog):
    """Asks how to write the run ``number`` (sample times ``times``) as an animation; formats in ``missing`` are offered
    disabled, their tooltip naming the packages to install."""

    def __init__(
        self,
        number: int,
        times: np.ndarray,
        initial: AnimationSettings,
        missing: dict[AnimationFormat, list[str]],
        parent: QWidget | None = None,
    ) -> None:
        super().__init__(parent)
        self.setObjectName("animationDialog")
        self.setWindowTitle(f"Export run {number} as an animation")
        self._times = times
        self.format_combo = QComboBox()
        self.format_combo.setObjectName("animationFormatCombo")
        for animation_format, info in FORMATS.items():
            self.format_combo.addItem(info.label, animation_format.value)
        self._disable_missing(missing)
        self.fps_spin = _spin(
            "animationFpsSpin",
            1,
            max(i.max_fps for i in FORMATS.values()),
            " fps",
            "Frames per second of the animation",
        )
        self.width_spin = _spin("animationWidthSpin", 64, MAX_WIDTH, " px", "Width of each frame")
        self.height_spin = _spin("animationHeightSpin", 48, MAX_HEIGHT, " px", "Height of each frame")
        self.speed_spin = _speed_spin()
        self.caption_check = _check(
            "animationCaptionCheck",
            "Caption: run, law, K and t",
            "A line above the arm naming the run, its control law and gain K, and each frame's time",
        )
        self.delta_plot_check = _check(
            "animationDeltaPlotCheck",
            "δ plot beneath the arm",
            "The tracking error δx, δy against time, drawn up to each frame's time, under the arm",
        )
        self.plan_label = QLabel()
        self.plan_label.setObjectName("animationPlanLabel")
        self.plan_label.setWordWrap(True)
        self.buttons, self.export_button = export_buttons(self, "animationExportButton")
        self._lay_out()
        self._show_settings(initial)
        self.format_combo.currentIndexChanged.connect(self._format_changed)
        for spin in (self.fps_spin, self.width_spin, self.height_spin, self.speed_spin):
            spin.valueChanged.connect(self._update_plan)
        for check in (self.caption_check, self.delta_plot_check):
            check.toggled.connect(self._update_plan)
        self._update_plan()

    def _lay_out(self) -> None:
        form = QFormLayout()
        form.addRow("Format", self.format_combo)
        form.addRow("Frame rate", self.fps_spin)
        size = QHBoxLayout()
        size.addWidget(self.width_spin)
        size.addWidget(QLabel("×"))
        size.addWidget(self.height_spin)
        form.addRow("Size", size)
        form.addRow("Speed", self.speed_spin)
        form.addRow("Show", self.caption_check)
        form.addRow("", self.delta_plot_check)
        layout = QVBoxLayout(self)
        layout.addLayout(form)
        layout.addWidget(self.plan_label)
        layout.addWidget(self.buttons)

    def _disable_missing(self, missing: dict[AnimationFormat, list[str]]) -> None:
        model = self.format_combo.model()
        assert isinstance(model, QStandardItemModel)
        for animation_format, packages in missing.items():
            item = model.item(self.format_combo.findData(animation_format.value))
            item.setEnabled(False)
            item.setToolTip(wrap_tip(missing_note(animation_format, packages)))
        self._missing = missing

    def _show_settings(self, settings: AnimationSettings) -> None:
        if settings.format in self._missing:
            # The format last used cannot be written now: start from one that can, with its own defaults.
            usable = [animation_format for animation_format in AnimationFormat if animation_format not in self._missing]
            if usable:
                settings = AnimationSettings.defaults(usable[0])
        self.format_combo.setCurrentIndex(self.format_combo.findData(settings.format.value))
        self.fps_spin.setValue(settings.fps)
        self.width_spin.setValue(settings.width)
        self.height_spin.setValue(settings.height)
        self.speed_spin.setValue(settings.speed)
        self.caption_check.setChecked(settings.caption)
        self.delta_plot_check.setChecked(settings.delta_plot)

    def _format_changed(self) -> None:
        """A new format brings its own frame rate and size (the speed, caption and δ plot stay)."""
        defaults = AnimationSettings.defaults(AnimationFormat(self.format_combo.currentData()))
        chosen = self.settings()
        self._show_settings(replace(defaults, speed=chosen.speed, caption=chosen.caption, delta_plot=chosen.delta_plot))

    def settings(self) -> AnimationSettings:
        """The choices as they stand."""
        return AnimationSettings(
            AnimationFormat(self.format_combo.currentData()),
            self.fps_spin.value(),
            self.width_spin.value(),
            self.height_spin.value(),
            self.speed_spin.value(),
            self.caption_check.isChecked(),
            self.delta_plot_check.isChecked(),
        )

    def _update_plan(self) -> None:
        """Say what the choices give, or what is wrong with them (and keep Export disabled until it is fixed)."""
        settings = self.settings()
        problem = settings.problem()
        if not problem and settings.format in self._missing:
            problem = missing_note(settings.format, self._missing[settings.format])
        self.export_button.setEnabled(not problem)
        if problem:
            self.plan_label.setStyleSheet("color: #b00020;")
            self.plan_label.setText(problem)
            return
        plan = plan_frames(self._times, settings.frames_per_simulated_second, MAX_ANIMATION_FRAMES)
        seconds = len(plan) / settings.fps
        speed = settings.fps / plan.fps
        text = f"{len(plan)} frames, {seconds:.3g} s at {speed:.3g}× speed"
        if speed > settings.speed * (1 + 1e-9):
            text += f" (faster than asked: at most {MAX_ANIMATION_FRAMES} frames)"
        self.plan_label.setStyleSheet("")
        self.plan_label.setText(text)
