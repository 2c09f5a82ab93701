"""The Study dialog (Simulation → Study…): parameter, range or list, metric, Run study / Cancel, the studies, the plot."""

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

from app.model.studies import METRIC_CHOICES, STUDY_CHOICES
from app.model.study_form import StudyForm
from app.model.texts import wrap_tip
from app.study.study_plot import StudyPlot

CANCELLING = "Cancelling… (the runs done are kept)"


class StudyDialog(QDialog):
    """The fields of a study, Run study / Cancel, a note, the window's studies and the plot; not modal.

    ``run_requested`` and ``cancel_requested`` are the two buttons; ``study_chosen`` carries the
    index of the study picked from the list (``studyChoiceCombo``).
    """

    run_requested = Signal()
    cancel_requested = Signal()
    study_chosen = Signal(int)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("studyDialog")
        self.setWindowTitle("Study")
        self.setModal(False)
        self.parameter_combo = self._combo("studyParameterCombo", STUDY_CHOICES, "The parameter each run changes")
        defaults = StudyForm()
        self.from_edit = self._edit("studyFromEdit", defaults.start, "The first value of the range")
        self.to_edit = self._edit("studyToEdit", defaults.stop, "The last value of the range")
        self.count_edit = self._edit(
            "studyCountEdit", defaults.count, "How many runs, evenly spaced from From to To (1 to 10,000)"
        )
        self.list_edit = self._edit(
            "studyListEdit", "", "Or the values themselves, separated by commas (used instead of the range when given)"
        )
        self.list_edit.setPlaceholderText("or a list: 1, 2, 5, 10")
        self.metric_combo = self._combo(
            "studyMetricCombo", METRIC_CHOICES, "What the plot shows of each run; the tooltips give every figure"
        )
        self.tolerance_edit = self._edit(
            "studyToleranceEdit",
            defaults.tolerance,
            "Settling time is the time until |δ| stays below this many metres (blank: 2 % of the first |δ|). "
            "A study keeps the tolerance it ran with: change it, then Run study again",
        )
        self.tolerance_edit.setPlaceholderText("2 % of |δ0|")
        self.study_combo = QComboBox()
        self.study_combo.setObjectName("studyChoiceCombo")
        self.study_combo.setToolTip(wrap_tip("The window's studies (saved with the session): choose one to see it"))
        self.study_combo.setPlaceholderText("no study yet")
        self.study_combo.activated.connect(self.study_chosen)
        self.note = QLabel()
        self.note.setObjectName("studyNoteLabel")
        self.note.setWordWrap(True)
        self.plot = StudyPlot()
        self.metric_combo.currentIndexChanged.connect(
            lambda _: self.plot.show_study(self.plot.record, self.chosen_metric)
        )
        layout = QVBoxLayout(self)
        layout.addLayout(self._form())
        layout.addWidget(self.note)
        layout.addWidget(self._buttons())
        layout.addWidget(self.plot, 1)

    def _form(self) -> QFormLayout:
        """The fields, a row each: parameter, range, list, metric and tolerance, the studies."""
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
        form.addRow("Shown", self.study_combo)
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

    def _combo(self, name: str, choices: tuple[tuple[str, str], ...], tip: str) -> QComboBox:
        combo = QComboBox()
        combo.setObjectName(name)
        combo.setToolTip(wrap_tip(tip))
        for data, label in choices:
            combo.addItem(label, data)
        return combo

    @property
    def parameter(self) -> str:
        """The parameter chosen, by its name (``gain``)."""
        return str(self.parameter_combo.currentData())

    @property
    def chosen_metric(self) -> str:
        """The metric chosen, by its field name (``max_error``)."""
        return str(self.metric_combo.currentData())

    def form(self) -> StudyForm:
        """What the fields hold."""
        return StudyForm(
            self.parameter,
            self.from_edit.text(),
            self.to_edit.text(),
            self.count_edit.text(),
            self.list_edit.text(),
            metric=self.chosen_metric,
            tolerance=self.tolerance_edit.text(),
        )

    def show_form(self, form: StudyForm) -> None:
        """Put ``form`` in the fields (a parameter not offered now leaves the choice as it is)."""
        index = self.parameter_combo.findData(form.parameter)
        if index >= 0:
            self.parameter_combo.setCurrentIndex(index)
        for edit, text in (
            (self.from_edit, form.start),
            (self.to_edit, form.stop),
            (self.count_edit, form.count),
            (self.list_edit, form.listed),
            (self.tolerance_edit, form.tolerance),
        ):
            edit.setText(text)
        self.metric_combo.setCurrentIndex(max(0, self.metric_combo.findData(form.metric)))

    def offer(self, choices: tuple[tuple[str, str], ...]) -> None:
        """Offer these parameters (name, label), keeping the one chosen if it is still offered."""
        combo = self.parameter_combo
        if [(combo.itemData(k), combo.itemText(k)) for k in range(combo.count())] == list(choices):
            return
        chosen = self.parameter
        combo.clear()
        for name, label in choices:
            combo.addItem(label, name)
        combo.setCurrentIndex(max(0, combo.findData(chosen)))

    def list_studies(self, names: list[str], shown: int | None) -> None:
        """The window's studies in the list, ``shown`` (an index) chosen."""
        combo = self.study_combo
        combo.blockSignals(True)  # filling the list is not a user's choice
        combo.clear()
        combo.addItems(names)
        combo.setCurrentIndex(-1 if shown is None else shown)
        combo.blockSignals(False)

    def say(self, text: str, problem: bool = False) -> None:
        """Show ``text`` under the fields (in red for something to fix)."""
        self.note.setStyleSheet("color: #b00020;" if problem else "")
        self.note.setText(text)

    def set_running(self, running: bool) -> None:
        """Run study and the list off, Cancel on, while a study goes on (the plot shows that study)."""
        self.run_button.setEnabled(not running)
        self.cancel_button.setEnabled(running)
        self.study_combo.setEnabled(not running)

    def set_cancelling(self) -> None:
        """Cancel pressed: say so until the study has stopped."""
        self.cancel_button.setEnabled(False)
        self.say(CANCELLING)
