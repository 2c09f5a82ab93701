"""The Study dialog (Simulation → Study…): parameter, range or list, Run study / Cancel, and the plot of max |δ| per run."""

from __future__ import annotations

import math

from PySide6.QtCore import QPoint, QPointF, Signal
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

import pyqtgraph as pg

from app.model.studies import LABELS, STUDY_CHOICES, axis_floor, plotted_error, point_tip, status_colour
from app.model.texts import wrap_tip
from core.study import StudyRecord
from core.vocabulary import RunStatus

POINT_SIZE = 9


class StudyPlot(pg.PlotWidget):
    """Max |δ| of each run against the studied value, on a log axis; one scatter item per status, made once.

    ``point_clicked`` carries the index of the run clicked (its place in the study's values).
    """

    point_clicked = Signal(int)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent, background="w")
        self.setObjectName("studyPlot")
        for name in ("left", "bottom"):
            axis = self.getAxis(name)
            axis.setPen(pg.mkPen("k"))
            axis.setTextPen(pg.mkPen("k"))
        self.setMinimumSize(520, 300)
        self.showGrid(x=True, y=True, alpha=0.25)
        # The points are given as log10(max |δ|); the axis labels them as powers of ten.
        self.getAxis("left").setLogMode(True)
        self.getAxis("left").enableAutoSIPrefix(False)  # powers of ten already: no "(x0.001)" on the label
        self.setLabel("left", "max |δ| (m)")
        self.legend = self.addLegend(offset=(-10, -10), labelTextColor="k", brush=pg.mkBrush(255, 255, 255, 220))
        self._items: dict[RunStatus, pg.ScatterPlotItem] = {}
        self.record: StudyRecord | None = None

    def _item(self, status: RunStatus) -> pg.ScatterPlotItem:
        """The points of one status, made the first time that status appears and updated with setData after."""
        item = self._items.get(status)
        if item is None:
            colour = status_colour(status)
            item = pg.ScatterPlotItem(
                size=POINT_SIZE,
                pen=pg.mkPen("k", width=0.5),
                brush=pg.mkBrush(colour),
                hoverable=True,
                hoverSize=POINT_SIZE + 4,
                tip=self._tip,
            )
            item.setObjectName(f"studyPoints_{status}")
            item.sigClicked.connect(self._clicked)
            self.addItem(item)
            self._items[status] = item
        return item

    def show_study(self, record: StudyRecord | None) -> None:
        """Plot ``record``'s runs (nothing for ``None``)."""
        self.record = record
        self.legend.clear()
        groups: dict[RunStatus, list[int]] = {}
        summaries = () if record is None else record.summaries
        for index, line in enumerate(summaries):
            groups.setdefault(line.status, []).append(index)
        floor = axis_floor(summaries)
        for status in sorted(set(groups) | set(self._items), key=str):
            indices = groups.get(status, [])
            item = self._item(status)
            assert record is not None or not indices
            xs = [record.study.values[k] for k in indices] if record is not None else []
            ys = [math.log10(plotted_error(summaries[k], floor)) for k in indices]
            item.setData(x=xs, y=ys, data=indices)
            if indices:
                self.legend.addItem(item, f"{status} ({len(indices)})")
        if record is not None:
            self.setLabel("bottom", LABELS.get(record.study.parameter, record.study.parameter))
        if summaries:
            # Fitted now (not at the next paint), so a point's pixel is known as soon as it is drawn.
            self.getPlotItem().getViewBox().autoRange()

    def _tip(self, x: float, y: float, data: object) -> str:
        assert self.record is not None
        index = int(data)  # type: ignore[call-overload]  # the run's index, set with setData
        return point_tip(self.record.study.parameter, self.record.study.values[index], self.record.summaries[index])

    def _clicked(self, _item: pg.ScatterPlotItem, points: list[pg.SpotItem], _event: object) -> None:
        if len(points):
            self.point_clicked.emit(int(points[0].data()))

    def point_pixel(self, index: int) -> QPoint:
        """Where run ``index``'s point is on this widget's viewport, in pixels (tests click there)."""
        assert self.record is not None
        summaries = self.record.summaries
        y = math.log10(plotted_error(summaries[index], axis_floor(summaries)))
        scene = self.getPlotItem().getViewBox().mapViewToScene(QPointF(self.record.study.values[index], y))
        return self.mapFromScene(scene)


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
        form = QFormLayout()
        form.addRow("Parameter", self.parameter_combo)
        range_row = QHBoxLayout()
        for label, edit in (("From", self.from_edit), ("to", self.to_edit), ("count", self.count_edit)):
            range_row.addWidget(QLabel(label))
            range_row.addWidget(edit)
        form.addRow("Range", range_row)
        form.addRow("Values", self.list_edit)
        self.note = QLabel()
        self.note.setObjectName("studyNoteLabel")
        self.note.setWordWrap(True)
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
        self.plot = StudyPlot()
        layout = QVBoxLayout(self)
        layout.addLayout(form)
        layout.addWidget(self.note)
        layout.addWidget(buttons)
        layout.addWidget(self.plot, 1)

    def _edit(self, name: str, text: str, tip: str) -> QLineEdit:
        edit = QLineEdit(text)
        edit.setObjectName(name)
        edit.setToolTip(wrap_tip(tip))
        return edit

    @property
    def parameter(self) -> str:
        """The parameter chosen, by its name (``gain``)."""
        return str(self.parameter_combo.currentData())

    def say(self, text: str, problem: bool = False) -> None:
        """Show ``text`` under the fields (in red for something to fix)."""
        self.note.setStyleSheet("color: #b00020;" if problem else "")
        self.note.setText(text)

    def set_running(self, running: bool) -> None:
        """Run study off and Cancel on while a study goes on."""
        self.run_button.setEnabled(not running)
        self.cancel_button.setEnabled(running)
