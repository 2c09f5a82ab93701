"""The Study dialog (Simulation → Study…): parameter, range or list, metric, Run study / Cancel, and the plot per run."""

from __future__ import annotations

from PySide6.QtCore import Signal
from PySide6.QtWidgets import (
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QPushButton,
    QVBoxLayout,
    QWidget,
)

from app.model.studies import DEFAULT_TOLERANCE, METRIC_CHOICES, STUDY_CHOICES
from app.model.texts import wrap_tip
from app.study.study_plot import StudyPlot


class StudyDialog(QDialog):
    """The fields of a study, Run study / Cancel, a note, and the plot; not modal, so the window stays usable."""

    run_requested = Signal()
    cancel_requested = Signal()

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("studyDialog")
        self.setWindowTitle("Study")
        self.setModal(False)
        self.parameter_combo = QComboBox()
        self.parameter_combo.setObjectName("studyParameterCombo")
        for name, label in STUDY_CHOICES:
            self.parameter_combo.addItem(label, name)
        self.from_edit = self._edit("studyFromEdit", "1", "The first value of the range")
        self.to_edit = self._edit("studyToEdit", "100", "The last value of the range")
        self.count_edit = self._edit(
            "studyCountEdit", "50", "How many runs, evenly spaced from From to To (1 to 10,000)"
        )
        self.list_edit = self._edit(
            "studyListEdit", "", "Or the values themselves, separated by commas (used instead of the range when given)"
        )
        self.list_edit.setPlaceholderText("or a list: 1, 2, 5, 10")
        self.metric_combo = QComboBox()
        self.metric_combo.setObjectName("studyMetricCombo")
        self.metric_combo.setToolTip(wrap_tip("What the plot shows of each run; the tooltips give every figure"))
        for name, label in METRIC_CHOICES:
            self.metric_combo.addItem(label, name)
        self.tolerance_edit = self._edit(
            "studyToleranceEdit",
            DEFAULT_TOLERANCE,
            "Settling time is the time until |δ| stays below this many metres (blank: 2 % of the first |δ|). "
            "A study keeps the tolerance it ran with: change it, then Run study again",
        )
        self.tolerance_edit.setPlaceholderText("2 % of |δ0|")
        form = self._form()
        self.note = QLabel()
        self.note.setObjectName("studyNoteLabel")
        self.note.setWordWrap(True)
        buttons = self._buttons()
        self.plot = StudyPlot()
        self.metric_combo.currentIndexChanged.connect(
            lambda _: self.plot.show_study(self.plot.record, self.chosen_metric)
        )
        layout = QVBoxLayout(self)
        layout.addLayout(form)
        layout.addWidget(self.note)
        layout.addWidget(buttons)
        layout.addWidget(self.plot, 1)

    def _form(self) -> QFormLayout:
        """The fields, a row each: parameter, range, list, metric and tolerance."""
        form = QFormLayout()
        form.addRow("Parameter", self.parameter_combo)
        range_row = QHBoxLayout()
        for label, edit in (("From", self.from_edit), ("to", self.to_edit), ("count", self.count_edit)):
            range_row.addWidget(QLabel(label))
            range_row.addWidget(edit)
        form.addRow("Range", range_row)
        form.addRow("Values", self.list_edit)
        metric_row = QHBoxLayout()
        metric_row.addWidget(self.metric_combo, 1)
        metric_row.addWidget(QLabel("settling tolerance (m)"))
        metric_row.addWidget(self.tolerance_edit)
        form.addRow("Metric", metric_row)
        return form

    def _buttons(self) -> QDialogButtonBox:
        """Close, Run study (the default: Enter in a field runs the study) and Cancel."""
        self.run_button = QPushButton("Run study")
        self.run_button.setObjectName("studyRunButton")
        self.run_button.setDefault(True)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setObjectName("studyCancelButton")
        self.cancel_button.setEnabled(False)
        buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Close)
        # Enter in a field runs the study, not Close.
        buttons.button(QDialogButtonBox.StandardButton.Close).setAutoDefault(False)
        buttons.addButton(self.run_button, QDialogButtonBox.ButtonRole.ActionRole)
        buttons.addButton(self.cancel_button, QDialogButtonBox.ButtonRole.ActionRole)
        buttons.rejected.connect(self.close)
        self.run_button.clicked.connect(self.run_requested)
        self.cancel_button.clicked.connect(self.cancel_requested)
        return buttons

    def _edit(self, name: str, text: str, tip: str) -> QLineEdit:
        edit = QLineEdit(text)
        edit.setObjectName(name)
        edit.setToolTip(wrap_tip(tip))
        return edit

    @property
    def parameter(self) -> str:
        """The parameter chosen, by its name (``gain``)."""
        return str(self.parameter_combo.currentData())

    @property
    def chosen_metric(self) -> str:
        """The metric chosen, by its field name (``max_error``)."""
        return str(self.metric_combo.currentData())

    def offer(self, choices: tuple[tuple[str, str], ...]) -> None:
        """Offer these parameters (name, label), keeping the one chosen if it is still offered."""
        offered = [
            (self.parameter_combo.itemData(k), self.parameter_combo.itemText(k))
            for k in range(self.parameter_combo.count())
        ]
        if offered == list(choices):
            return
        chosen = self.parameter
        self.parameter_combo.clear()
        for name, label in choices:
            self.parameter_combo.addItem(label, name)
        self.parameter_combo.setCurrentIndex(max(0, self.parameter_combo.findData(chosen)))

    def say(self, text: str, problem: bool = False) -> None:
        """Show ``text`` under the fields (in red for something to fix)."""
        self.note.setStyleSheet("color: #b00020;" if problem else "")
        self.note.setText(text)

    def set_running(self, running: bool) -> None:
        """Run study off and Cancel on while a study goes on."""
        self.run_button.setEnabled(not running)
        self.cancel_button.setEnabled(running)
