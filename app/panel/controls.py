"""The side panel: mode, arm and controller parameters, the given signal, playback speed and the run buttons."""

from __future__ import annotations

import html
from collections.abc import Iterable
from dataclasses import dataclass

from PySide6.QtCore import QRectF, QSettings, QSignalBlocker, Qt, Signal
from PySide6.QtGui import QColor, QPainter, QPaintEvent, QPen, QStandardItemModel, QWheelEvent
from PySide6.QtWidgets import (
    QAbstractSpinBox,
    QCheckBox,
    QComboBox,
    QDoubleSpinBox,
    QFormLayout,
    QFrame,
    QGridLayout,
    QGroupBox,
    QLabel,
    QLineEdit,
    QPushButton,
    QScrollArea,
    QSizePolicy,
    QVBoxLayout,
    QWidget,
)

from app.model.parameters import (
    CUSTOM_PRESET,
    EDGE_LABELS,
    ELBOW_LABELS,
    FILE_PRESET,
    MODE_LABELS,
    PLOT_MODE_LABELS,
    PRESETS,
    PRESETS_BY_KEY,
    SOLVER_LABELS,
    SPEEDS,
    Parameters,
    with_preset,
)
from app.model.texts import wrap_tip
from app.panel.law_box import LawBox
from app.panel.panel_settings import save_parameters, stored_parameters
from app.panel.start_pose_box import StartPoseBox
from core import EdgePolicy, Mode, PlotMode

INVALID_COLOR, INVALID_BACKGROUND = "#d00000", "#fff3f3"
WARNING_COLOR, WARNING_BACKGROUND = "#e08000", "#fff8ec"
INVALID_STYLE = f"border: 1px solid {INVALID_COLOR}; background: {INVALID_BACKGROUND};"
WARNING_STYLE = f"border: 1px solid {WARNING_COLOR}; background: {WARNING_BACKGROUND};"


@dataclass(frozen=True)
class Spin:
    """A number field: its objectName, range, decimals, step, unit and tooltip."""

    name: str
    minimum: float
    maximum: float
    decimals: int
    step: float
    suffix: str
    tooltip: str


SPINS: dict[str, Spin] = {
    "l1": Spin("l1Spin", 0.01, 100.0, 3, 0.1, " m", "Length of link 1, from the base to the elbow (m)"),
    "l2": Spin("l2Spin", 0.01, 100.0, 3, 0.1, " m", "Length of link 2, from the elbow to the tip (m)"),
    "vmax": Spin(
        "vmaxSpin", 0.001, 1.0e6, 3, 0.5, " m/s",
        "Largest speed of the tip on each axis (m/s). Offline runs stop when the reference "
        "is faster; in Live follow the arm moves at most this fast and falls behind",
    ),
    "h": Spin(
        "hStepSpin", 1e-5, 0.1, 5, 0.001, " s",
        "Simulation step h (s), down to 0.00001. Given signals are sampled on tmin:h:tmax",
    ),
    "gain": Spin(
        "gainSpin", 0.01, 10000.0, 2, 1.0, " 1/s", "Gain K of the control law (1/s): the error decays like exp(-K t)"
    ),
    "tmin": Spin("tminSpin", -1.0e5, 1.0e5, 4, 0.1, " s", "Start time of the given signal (s)"),
    "tmax": Spin(
        "tmaxSpin", -1.0e5, 1.0e5, 4, 0.1, " s",
        "End time of the given signal (s), included when (tmax − tmin)/h is whole",
    ),
}  # fmt: skip


def _frame(widget: QWidget, style: str) -> None:
    """Mark ``widget`` with ``style`` (a border and background), or unmark it with ``""``.

    A spin box's own style sheet would replace its native frame and hide the step arrows, so a
    :class:`NumberField` draws the border itself and tints only its text field: the arrows stay.
    """
    if isinstance(widget, NumberField):
        color = INVALID_COLOR if style == INVALID_STYLE else WARNING_COLOR if style == WARNING_STYLE else None
        widget.set_mark(color)
        text_field = widget.findChild(QLineEdit)
        if text_field is not None:
            background = {INVALID_COLOR: INVALID_BACKGROUND, WARNING_COLOR: WARNING_BACKGROUND}.get(color or "")
            text_field.setStyleSheet(f"background: {background};" if background else "")
        return
    widget.setStyleSheet(style)


class NumberField(QDoubleSpinBox):
    """A spin box the mouse wheel changes only once it has focus (clicked or tabbed into).

    Otherwise the wheel scrolls the panel: a user scrolling past gain K must not change it.
    """

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        # StrongFocus, not WheelFocus: the wheel alone never gives it focus.
        self.setFocusPolicy(Qt.FocusPolicy.StrongFocus)
        self.mark: str | None = None

    def set_mark(self, color: str | None) -> None:
        """Draw a border of ``color`` over the native frame (``None``: no border)."""
        if color != self.mark:
            self.mark = color
            self.update()

    def paintEvent(self, event: QPaintEvent) -> None:
        super().paintEvent(event)
        if self.mark is not None:
            painter = QPainter(self)
            painter.setPen(QPen(QColor(self.mark), 2.0))
            painter.drawRoundedRect(QRectF(self.rect()).adjusted(1.0, 1.0, -1.0, -1.0), 2.0, 2.0)
            painter.end()

    def wheelEvent(self, event: QWheelEvent) -> None:
        if self.hasFocus():
            super().wheelEvent(event)
        else:
            event.ignore()  # passed on to the scroll area


class ChoiceField(QComboBox):
    """A combo box the mouse wheel changes only once it has focus, like :class:`NumberField`."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setFocusPolicy(Qt.FocusPolicy.StrongFocus)

    def wheelEvent(self, event: QWheelEvent) -> None:
        if self.hasFocus():
            super().wheelEvent(event)
        else:
            event.ignore()


def _spin(spin: Spin) -> QDoubleSpinBox:
    field = NumberField()
    field.setObjectName(spin.name)
    field.setRange(spin.minimum, spin.maximum)
    field.setDecimals(spin.decimals)
    field.setSingleStep(spin.step)
    field.setSuffix(spin.suffix)
    field.setToolTip(wrap_tip(spin.tooltip))
    field.setAccelerated(True)
    field.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Fixed)
    return field


def _combo(name: str, items: Iterable[tuple[object, str]], tooltip: str) -> QComboBox:
    combo = ChoiceField()
    combo.setObjectName(name)
    for data, label in items:
        # Enum members are kept as their plain values: what Qt stores and the settings file holds.
        combo.addItem(label, str(data) if isinstance(data, str) else data)
    combo.setToolTip(wrap_tip(tooltip))
    return combo


def _select_data(combo: QComboBox, data: object) -> bool:
    index = combo.findData(str(data) if isinstance(data, str) else data)
    if index < 0:
        return False
    combo.setCurrentIndex(index)
    return True


class ControlsPanel(QWidget):
    """All parameters with tooltips and units; marks invalid fields and locks itself while a run goes.

    ``parameters_changed`` is emitted once for every user change (and once after a
    programmatic batch such as a preset).
    """

    parameters_changed = Signal()

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("controlsPanel")
        self._tooltips: dict[str, str] = {}
        self._applying = False
        self._make_mode_fields()
        self._make_arm_fields()
        self._make_controller_choices()
        self._make_signal_fields()
        self._make_buttons()
        self._build_layout()
        self._fields: dict[str, QWidget] = {
            widget.objectName(): widget
            for widget in (
                self.l1_spin,
                self.l2_spin,
                self.vmax_spin,
                self.h_spin,
                self.gain_spin,
                self.tmin_spin,
                self.tmax_spin,
                self.x_edit,
                self.y_edit,
            )
        }
        self._fields.update(self.start_box.fields())
        self._fields.update(self.law_box.fields())
        self._tooltips = {name: widget.toolTip() for name, widget in self._fields.items()}
        self.set_parameters(Parameters(), preset="example1")
        self._connect()

    # --------------------------------------------------------------- fields
    def _make_mode_fields(self) -> None:
        self.mode_combo = _combo(
            "modeCombo",
            MODE_LABELS.items(),
            "What gives the reference: a formula or file, strokes you draw, or the cursor followed live",
        )
        self.plot_mode_combo = _combo(
            "plotModeCombo",
            PLOT_MODE_LABELS.items(),
            'What is drawn while a run goes. "No plot" computes at once and shows the result (not in Live follow)',
        )

    def _make_arm_fields(self) -> None:
        self.l1_spin = _spin(SPINS["l1"])
        self.l2_spin = _spin(SPINS["l2"])
        self.vmax_spin = _spin(SPINS["vmax"])
        self.h_spin = _spin(SPINS["h"])
        self.h_spin.setStepType(QAbstractSpinBox.StepType.AdaptiveDecimalStepType)
        self.gain_spin = _spin(SPINS["gain"])

    def _make_controller_choices(self) -> None:
        self.solver_combo = _combo(
            "solverCombo",
            SOLVER_LABELS.items(),
            "RK4 integrates the continuous control law (error ~1e-10); Euler is the "
            "discrete law q[k+1] = q[k] + h·qdot[k]",
        )
        self.elbow_combo = _combo(
            "elbowCombo",
            ELBOW_LABELS.items(),
            "Which of the two arm poses that reach the first point the run starts from",
        )
        self.speed_combo = _combo("speedCombo", SPEEDS, "Playback speed of offline runs, relative to real time")
        self.edge_combo = _combo(
            "edgeCombo",
            EDGE_LABELS.items(),
            "Live follow, when the cursor leaves the ring: stop the run with "
            "POINT_NOT_REACHABLE_ERROR (the original), or let the arm follow the nearest "
            "reachable point (damped least squares) and record the error it leaves",
        )
        self.start_box = StartPoseBox(ChoiceField())
        self.law_box = LawBox(ChoiceField())
        self.retime_check = QCheckBox("Retime to vmax")
        self.retime_check.setObjectName("retimeCheck")
        self.retime_check.setToolTip(
            wrap_tip(
                "Given signal and Draw, then simulate: replay the parts of the signal or stroke "
                "faster than vmax more slowly, so the run follows the path instead of stopping "
                "with MAX_SPEED_EXCEEDED_ERROR"
            )
        )

    def _make_signal_fields(self) -> None:
        self.preset_combo = ChoiceField()
        self.preset_combo.setObjectName("presetCombo")
        self.preset_combo.addItem("Custom", CUSTOM_PRESET)
        for preset in PRESETS:
            self.preset_combo.addItem(preset.label, preset.key)
        self.preset_combo.setToolTip(wrap_tip("Ready-made signals; the report's examples also set l1, l2, vmax and h"))
        self.load_reference_button = QPushButton("Load reference CSV…")
        self.load_reference_button.setObjectName("loadReferenceButton")
        self.load_reference_button.setToolTip(wrap_tip("Use samples from a CSV file with header t,x,y and a uniform t"))
        self.x_edit = QLineEdit()
        self.x_edit.setObjectName("xExprEdit")
        self.y_edit = QLineEdit()
        self.y_edit.setObjectName("yExprEdit")
        for edit, axis in ((self.x_edit, "x"), (self.y_edit, "y")):
            edit.setToolTip(
                wrap_tip(
                    f"{axis}*(t) in metres, a formula in t: numbers, + - * / **, sin, cos, sqrt, exp, "
                    "abs, minimum, where, pi, e …"
                )
            )
            edit.setPlaceholderText("a formula in t")
        self.tmin_spin = _spin(SPINS["tmin"])
        self.tmax_spin = _spin(SPINS["tmax"])
        self.reference_info = QLabel()
        self.reference_info.setObjectName("referenceInfoLabel")
        self.reference_info.setWordWrap(True)

    def _make_buttons(self) -> None:
        self.run_button = QPushButton("Run")
        self.run_button.setObjectName("runButton")
        self.pause_button = QPushButton("Pause")
        self.pause_button.setObjectName("pauseButton")
        self.pause_button.setCheckable(True)
        self.stop_button = QPushButton("Stop")
        self.stop_button.setObjectName("stopButton")
        self.clear_button = QPushButton("Clear")
        self.clear_button.setObjectName("clearButton")
        self.clear_button.setToolTip(
            wrap_tip(
                "Forget the strokes drawn and not yet run, and clear the canvas and the time plots "
                "(the runs stay in the table); Ctrl+Z brings them back"
            )
        )
        self.hint_label = QLabel()
        self.hint_label.setObjectName("modeHintLabel")
        self.hint_label.setWordWrap(True)

    # --------------------------------------------------------------- layout
    def _build_layout(self) -> None:
        # The parameters scroll when the window is short; the buttons below them never do.
        outer = QVBoxLayout(self)
        outer.setContentsMargins(0, 0, 0, 4)
        groups = QWidget()
        groups.setObjectName("parameterGroups")
        layout = QVBoxLayout(groups)
        layout.setContentsMargins(6, 6, 6, 6)

        mode_group = QGroupBox("Mode")
        mode_form = QFormLayout(mode_group)
        mode_form.addRow("Reference", self.mode_combo)
        mode_form.addRow("Plot", self.plot_mode_combo)
        mode_form.addRow("Speed", self.speed_combo)
        layout.addWidget(mode_group)

        arm_group = QGroupBox("Arm and controller")
        arm_form = QFormLayout(arm_group)
        arm_form.addRow("l1", self.l1_spin)
        arm_form.addRow("l2", self.l2_spin)
        arm_form.addRow("vmax", self.vmax_spin)
        arm_form.addRow("h", self.h_spin)
        arm_form.addRow("gain K", self.gain_spin)
        arm_form.addRow("Law", self.law_box)
        arm_form.addRow("Solver", self.solver_combo)
        arm_form.addRow("Elbow", self.elbow_combo)
        arm_form.addRow("Start", self.start_box)
        arm_form.addRow("At the edge", self.edge_combo)
        arm_form.addRow(self.retime_check)
        layout.addWidget(arm_group)

        self.given_group = QGroupBox("Given signal")
        self.given_group.setObjectName("givenGroup")
        given_form = QFormLayout(self.given_group)
        given_form.addRow("Preset", self.preset_combo)
        given_form.addRow(self.load_reference_button)
        given_form.addRow("x*(t)", self.x_edit)
        given_form.addRow("y*(t)", self.y_edit)
        given_form.addRow("tmin", self.tmin_spin)
        given_form.addRow("tmax", self.tmax_spin)
        given_form.addRow(self.reference_info)
        layout.addWidget(self.given_group)

        layout.addStretch(1)
        scroll = QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setFrameShape(QFrame.Shape.NoFrame)
        scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        scroll.setWidget(groups)
        outer.addWidget(scroll, 1)

        buttons = QGridLayout()
        buttons.setContentsMargins(6, 0, 6, 0)
        for column, button in enumerate((self.run_button, self.pause_button, self.stop_button, self.clear_button)):
            buttons.addWidget(button, 0, column)
        outer.addLayout(buttons)
        self.hint_label.setContentsMargins(6, 0, 6, 0)
        outer.addWidget(self.hint_label)

    def _connect(self) -> None:
        for spin in (self.l1_spin, self.l2_spin, self.vmax_spin, self.h_spin, self.gain_spin):
            spin.valueChanged.connect(self._changed)
        for spin in (self.tmin_spin, self.tmax_spin):
            spin.valueChanged.connect(self._signal_edited)
        for edit in (self.x_edit, self.y_edit):
            edit.textChanged.connect(self._signal_edited)
        for combo in (self.plot_mode_combo, self.solver_combo, self.elbow_combo, self.speed_combo, self.edge_combo):
            combo.currentIndexChanged.connect(self._changed)
        self.retime_check.toggled.connect(self._changed)
        self.start_box.changed.connect(self._changed)
        self.law_box.changed.connect(self._changed)
        self.mode_combo.currentIndexChanged.connect(self._mode_changed)
        self.preset_combo.currentIndexChanged.connect(self._preset_chosen)

    # ---------------------------------------------------------------- values
    def parameters(self) -> Parameters:
        """The panel's values."""
        return Parameters(
            mode=self.mode_combo.currentData(),
            plot_mode=self.plot_mode_combo.currentData(),
            l1=self.l1_spin.value(),
            l2=self.l2_spin.value(),
            vmax=self.vmax_spin.value(),
            h=self.h_spin.value(),
            gain=self.gain_spin.value(),
            tmin=self.tmin_spin.value(),
            tmax=self.tmax_spin.value(),
            x_expr=self.x_edit.text(),
            y_expr=self.y_edit.text(),
            solver=self.solver_combo.currentData(),
            elbow=self.elbow_combo.currentData(),
            speed=float(self.speed_combo.currentData()),
            edge=self.edge_combo.currentData(),
            retime=self.retime_check.isChecked(),
            start=self.start_box.choice(),
            law=self.law_box.choice(),
        )

    @property
    def preset_key(self) -> str:
        """The chosen preset: a key of ``PRESETS_BY_KEY``, ``"custom"`` or ``"file"`` (a loaded CSV)."""
        return str(self.preset_combo.currentData())

    def set_parameters(self, parameters: Parameters, preset: str = CUSTOM_PRESET) -> None:
        """Show ``parameters`` (and ``preset`` in the preset selector); emits ``parameters_changed`` once."""
        self._applying = True
        try:
            blockers = [QSignalBlocker(widget) for widget in self.findChildren(QWidget)]
            _select_data(self.mode_combo, parameters.mode)
            _select_data(self.plot_mode_combo, parameters.plot_mode)
            self.l1_spin.setValue(parameters.l1)
            self.l2_spin.setValue(parameters.l2)
            self.vmax_spin.setValue(parameters.vmax)
            self.h_spin.setValue(parameters.h)
            self.gain_spin.setValue(parameters.gain)
            self.tmin_spin.setValue(parameters.tmin)
            self.tmax_spin.setValue(parameters.tmax)
            self.x_edit.setText(parameters.x_expr)
            self.y_edit.setText(parameters.y_expr)
            _select_data(self.solver_combo, parameters.solver)
            _select_data(self.elbow_combo, parameters.elbow)
            speed_index = next((i for i, (value, _) in enumerate(SPEEDS) if value == parameters.speed), 1)
            self.speed_combo.setCurrentIndex(speed_index)
            if not _select_data(self.edge_combo, parameters.edge):
                _select_data(self.edge_combo, EdgePolicy.STOP)
            self.retime_check.setChecked(bool(parameters.retime))
            self.start_box.set_choice(parameters.start)
            self.law_box.set_choice(parameters.law)
            if not _select_data(self.preset_combo, preset):
                _select_data(self.preset_combo, CUSTOM_PRESET)
            del blockers
        finally:
            self._applying = False
        self._mode_changed()

    def apply_preset(self, key: str) -> None:
        """Fill the given-signal fields (and, for the report's examples, l1, l2, vmax) from a preset."""
        self.set_parameters(with_preset(self.parameters(), PRESETS_BY_KEY[key]), preset=key)

    def show_loaded_reference(self, label: str | None, h: float | None = None) -> None:
        """Offer a loaded CSV reference in the preset selector and select it (``None``: remove it)."""
        index = self.preset_combo.findData(FILE_PRESET)
        with QSignalBlocker(self.preset_combo):
            if label is None:
                if index >= 0:
                    if self.preset_combo.currentIndex() == index:
                        self.preset_combo.setCurrentIndex(0)
                    self.preset_combo.removeItem(index)
            else:
                if index < 0:
                    self.preset_combo.addItem(label, FILE_PRESET)
                    index = self.preset_combo.count() - 1
                else:
                    self.preset_combo.setItemText(index, label)
                self.preset_combo.setCurrentIndex(index)
                if h is not None:
                    with QSignalBlocker(self.h_spin):
                        self.h_spin.setValue(h)
        self._mode_changed()

    def set_reference_info(self, text: str) -> None:
        """A line under the given signal: samples, duration, or what is wrong with it."""
        self.reference_info.setText(text)

    # ------------------------------------------------------------- feedback
    def set_problems(self, problems: dict[str, str], warnings: dict[str, str] | None = None) -> None:
        """Mark the fields named in ``problems`` (red frame) and ``warnings`` (orange frame), the reason as
        tooltip; clear the others."""
        warnings = warnings or {}
        for name, widget in self._fields.items():
            reason = problems.get(name)
            warning = warnings.get(name) if reason is None else None
            widget.setProperty("invalid", reason is not None)
            widget.setProperty("warned", warning is not None)
            _frame(widget, INVALID_STYLE if reason else WARNING_STYLE if warning else "")
            # Rich text, so a formula's own "<" (x < 1) is escaped to show as typed.
            if reason:
                tip = f"<b>Invalid:</b> {html.escape(reason)}<br><br>{html.escape(self._tooltips[name])}"
            elif warning:
                tip = f"<b>Warning:</b> {html.escape(warning)}<br><br>{html.escape(self._tooltips[name])}"
            else:
                tip = self._tooltips[name]
            widget.setToolTip(wrap_tip(tip))

    def field(self, name: str) -> QWidget:
        """The field widget with objectName ``name``."""
        return self._fields[name]

    def set_locked(self, locked: bool) -> None:
        """Freeze the parameters while a run goes (the run uses the values it started with)."""
        for group in self.findChildren(QGroupBox):
            group.setEnabled(not locked)

    # -------------------------------------------------------------- reacting
    def _changed(self) -> None:
        if not self._applying:
            self.parameters_changed.emit()

    def _signal_edited(self) -> None:
        if self._applying:
            return
        # Editing a preset's formula makes it the user's own signal.
        if self.preset_key != CUSTOM_PRESET:
            with QSignalBlocker(self.preset_combo):
                _select_data(self.preset_combo, CUSTOM_PRESET)
            self._update_given_fields()
        self.parameters_changed.emit()

    def _preset_chosen(self) -> None:
        if self._applying:
            return
        key = self.preset_key
        if key in PRESETS_BY_KEY:
            self.apply_preset(key)
        else:
            self._mode_changed()

    def _mode_changed(self) -> None:
        mode = self.mode_combo.currentData()
        live = mode == Mode.LIVE
        model = self.plot_mode_combo.model()
        if isinstance(model, QStandardItemModel):
            no_plot_item = model.item(self.plot_mode_combo.findData(PlotMode.NONE.value))
            no_plot_item.setEnabled(not live)
            no_plot_item.setToolTip(
                wrap_tip("Not in Live follow: the original refused ONLINE with NO_PLOT (MODE_ERROR)" if live else "")
            )
        if live and self.plot_mode_combo.currentData() == PlotMode.NONE:
            with QSignalBlocker(self.plot_mode_combo):
                _select_data(self.plot_mode_combo, PlotMode.TRACE_AND_LINKS)
        self.given_group.setVisible(mode == Mode.GIVEN)
        self.speed_combo.setEnabled(not live)
        # Each applies to one mode only; greyed out elsewhere so nobody expects it to act.
        self.edge_combo.setEnabled(live)
        self.retime_check.setEnabled(mode != Mode.LIVE)
        self.pause_button.setVisible(not live)
        self._update_given_fields()
        if not self._applying:
            self.parameters_changed.emit()

    def _update_given_fields(self) -> None:
        from_file = self.preset_key == FILE_PRESET
        for widget in (self.x_edit, self.y_edit, self.tmin_spin, self.tmax_spin):
            widget.setEnabled(not from_file)
        # A file's samples fix the step.
        self.h_spin.setEnabled(not (from_file and self.mode_combo.currentData() == Mode.GIVEN))

    # ----------------------------------------------------------- persistence
    def save(self, settings: QSettings) -> None:
        """Store every value under ``parameters/``."""
        save_parameters(settings, self.parameters(), self.preset_key)

    def restore(self, settings: QSettings) -> None:
        """Show the values stored by :meth:`save`; missing or unreadable ones keep their defaults."""
        stored = stored_parameters(settings)
        if stored is not None:
            self.set_parameters(*stored)
