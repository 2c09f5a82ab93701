"""The Study dialog (Simulation → Study…): parameter(s), ranges, metric, Run study / Cancel, the studies, the plot or map."""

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
    QStackedWidget,
    QVBoxLayout,
    QWidget,
)

from app.model.studies import METRIC_CHOICES, STUDY_CHOICES
from app.model.study_form import NO_SECOND, StudyForm
from app.model.texts import wrap_tip
from app.study.study_map import StudyMap
from app.study.study_plot import StudyPlot
from core.study import StudyRecord

CANCELLING = "Cancelling… (the runs done are kept)"


class StudyDialog(QDialog):
    """The fields of a study, Run study / Cancel, a note, the window's studies and their plot or map; not modal.

    ``run_requested`` and ``cancel_requested`` are the two buttons; ``study_chosen`` carries the
    index of the study picked from the list (``studyChoiceCombo``). A study of one parameter is
    drawn in ``plot``, a grid of two in ``map``.
    """

    run_requested = Signal()
    cancel_requested = Signal()
    study_chosen = Signal(int)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("studyDialog")
        self.setWindowTitle("Study")
        self.setModal(False)
        self._make_fields()
        self.study_combo = QComboBox()
        self.study_combo.setObjectName("studyChoiceCombo")
        self.study_combo.setToolTip(wrap_tip("The window's studies (saved with the session): choose one to see it"))
        self.study_combo.setPlaceholderText("no study yet")
        self.study_combo.activated.connect(self.study_chosen)
        self.note = QLabel()
        self.note.setObjectName("studyNoteLabel")
        self.note.setWordWrap(True)
        self.plot = StudyPlot()
        self.map = StudyMap()
        self.views = QStackedWidget()
        self.views.setObjectName("studyViews")
        self.views.addWidget(self.plot)
        self.views.addWidget(self.map)
        self.metric_combo.currentIndexChanged.connect(lambda _: self.show_study(self.shown_record))
        self.second_combo.currentIndexChanged.connect(lambda _: self._second_fields_enabled())
        self._second_fields_enabled()
        layout = QVBoxLayout(self)
        layout.addLayout(self._form())
        layout.addWidget(self.note)
        layout.addWidget(self._buttons())
        layout.addWidget(self.views, 1)

    def _make_fields(self) -> None:
        defaults = StudyForm()
        self.parameter_combo = self._combo("studyParameterCombo", STUDY_CHOICES, "The parameter each run changes")
        self.from_edit = self._edit("studyFromEdit", defaults.start, "The first value of the range")
        self.to_edit = self._edit("studyToEdit", defaults.stop, "The last value of the range")
        self.count_edit = self._edit(
            "studyCountEdit", defaults.count, "How many runs, evenly spaced from From to To (1 to 10,000)"
        )
        self.list_edit = self._edit(
            "studyListEdit", "", "Or the values themselves, separated by commas (used instead of the range when given)"
        )
        self.list_edit.setPlaceholderText("or a list: 1, 2, 5, 10")
        self.second_combo = self._combo(
            "studySecondParameterCombo",
            ((NO_SECOND, "none: one parameter, a plot"), *STUDY_CHOICES),
            "A second parameter makes the study a grid: each value of the first with every value of the second, "
            "drawn as a map",
        )
        self.second_from_edit = self._edit("studySecondFromEdit", defaults.second_start, "The second's first value")
        self.second_to_edit = self._edit("studySecondToEdit", defaults.second_stop, "The second's last value")
        self.second_count_edit = self._edit(
            "studySecondCountEdit",
            defaults.second_count,
            "How many values of the second (the grid has count × count runs)",
        )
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

    def _second_fields_enabled(self) -> None:
        chosen = self.second_parameter != NO_SECOND
        for edit in (self.second_from_edit, self.second_to_edit, self.second_count_edit):
            edit.setEnabled(chosen)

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
        second_row = QHBoxLayout()
        second_row.addWidget(self.second_combo, 1)
        for label, edit in (
            ("from", self.second_from_edit),
            ("to", self.second_to_edit),
            ("count", self.second_count_edit),
        ):
            second_row.addWidget(QLabel(label))
            second_row.addWidget(edit)
        form.addRow("Across", second_row)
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
    def second_parameter(self) -> str:
        """The second parameter chosen (:data:`app.model.study_form.NO_SECOND`: none)."""
        return str(self.second_combo.currentData())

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
            self.second_parameter,
            self.second_from_edit.text(),
            self.second_to_edit.text(),
            self.second_count_edit.text(),
            self.chosen_metric,
            self.tolerance_edit.text(),
        )

    def show_form(self, form: StudyForm) -> None:
        """Put ``form`` in the fields (a parameter not offered now leaves the choice as it is)."""
        for combo, name in ((self.parameter_combo, form.parameter), (self.second_combo, form.second_parameter)):
            index = combo.findData(name)
            if index >= 0:
                combo.setCurrentIndex(index)
        for edit, text in (
            (self.from_edit, form.start),
            (self.to_edit, form.stop),
            (self.count_edit, form.count),
            (self.list_edit, form.listed),
            (self.second_from_edit, form.second_start),
            (self.second_to_edit, form.second_stop),
            (self.second_count_edit, form.second_count),
            (self.tolerance_edit, form.tolerance),
        ):
            edit.setText(text)
        self.metric_combo.setCurrentIndex(max(0, self.metric_combo.findData(form.metric)))

    def offer(self, choices: tuple[tuple[str, str], ...]) -> None:
        """Offer these parameters (name, label), as the first and the second, keeping those chosen if still offered."""
        for combo, offered in (
            (self.parameter_combo, choices),
            (self.second_combo, ((NO_SECOND, self.second_combo.itemText(0)), *choices)),
        ):
            if [(combo.itemData(k), combo.itemText(k)) for k in range(combo.count())] == list(offered):
                continue
            chosen = combo.currentData()
            combo.clear()
            for name, label in offered:
                combo.addItem(label, name)
            combo.setCurrentIndex(max(0, combo.findData(chosen)))

    @property
    def shown_record(self) -> StudyRecord | None:
        """The study the plot or the map shows."""
        view = self.views.currentWidget()
        assert isinstance(view, StudyPlot | StudyMap)
        return view.record

    def paint_now(self) -> None:
        """Repaint the plot or the map at once (not at the event loop's next turn)."""
        view = self.map.view if self.views.currentWidget() is self.map else self.plot
        view.viewport().repaint()

    def show_study(self, record: StudyRecord | None, metric: str | None = None) -> None:
        """Show ``record`` by ``metric`` (the one chosen when not given): a grid in the map, else in the plot."""
        grid = record is not None and record.study.is_grid
        view: StudyPlot | StudyMap = self.map if grid else self.plot
        other: StudyPlot | StudyMap = self.plot if grid else self.map
        other.show_study(None)
        self.views.setCurrentWidget(view)
        view.show_study(record, self.chosen_metric if metric is None else metric)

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
        """Cancel pressed: say so, painted at once, while the study stops (its end says how it ended)."""
        self.cancel_button.setEnabled(False)
        self.say(CANCELLING)
        self.note.repaint()
