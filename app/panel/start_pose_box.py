"""The start-pose choice of the Parameters panel: on the path, offset by (δx0, δy0), or joint angles (q1, q2)."""

from __future__ import annotations

from PySide6.QtCore import QSignalBlocker, Signal
from PySide6.QtWidgets import QComboBox, QGridLayout, QLabel, QLineEdit, QVBoxLayout, QWidget

from app.model.start_choice import FIELD_LABELS, FIELD_NAMES, START_LABELS, UNITS, StartChoice, StartKind
from app.model.texts import wrap_tip

TOOLTIPS: dict[str, str] = {
    "startDxEdit": "δx0 (m): how far right of the first reference point the tip starts",
    "startDyEdit": "δy0 (m): how far above the first reference point the tip starts",
    "startQ1Edit": "q1 (rad): the shoulder angle the run starts from; a number or a formula such as pi/4",
    "startQ2Edit": "q2 (rad): the elbow angle the run starts from; not 0 or ±π, where the arm is singular",
}
CHOICE_TIP = (
    "Where each run starts. On the path (the original): at the inverse kinematics of the first "
    "point, so the error δ starts at zero. Off it, the feedback term −Kδ is seen at work: |δ| dies "
    "out as |δ0|·e^(−K t), drawn dashed in the δ plot"
)


class StartPoseBox(QWidget):
    """A choice of start pose and the two numbers of the chosen one (each choice keeps its own numbers).

    ``changed`` is emitted once for every user change.
    """

    changed = Signal()

    def __init__(self, choice_box: QComboBox, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("startPoseBox")
        self.combo = choice_box
        self.combo.setObjectName("startPoseCombo")
        for kind, label in START_LABELS.items():
            self.combo.addItem(label, str(kind))
        self.combo.setToolTip(wrap_tip(CHOICE_TIP))
        self.edits: dict[str, QLineEdit] = {}
        self.rows: dict[StartKind, QWidget] = {}
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.combo)
        for kind, names in FIELD_NAMES.items():
            self.rows[kind] = self._row(kind, names)
            layout.addWidget(self.rows[kind])
        self.combo.currentIndexChanged.connect(self._kind_chosen)
        self._show_rows()

    def _row(self, kind: StartKind, names: tuple[str, str]) -> QWidget:
        row = QWidget()
        row.setObjectName(f"start{kind.capitalize()}Row")
        grid = QGridLayout(row)
        grid.setContentsMargins(0, 0, 0, 0)
        for column, name in enumerate(names):
            edit = QLineEdit()
            edit.setObjectName(name)
            edit.setPlaceholderText(UNITS[kind])
            edit.setToolTip(wrap_tip(TOOLTIPS[name]))
            edit.textChanged.connect(self._edited)
            self.edits[name] = edit
            label = QLabel(f"{FIELD_LABELS[name]} ({UNITS[kind]})")
            label.setBuddy(edit)
            grid.addWidget(label, 0, 2 * column)
            grid.addWidget(edit, 0, 2 * column + 1)
        return row

    def fields(self) -> dict[str, QWidget]:
        """The number fields by objectName, for the panel to mark when invalid."""
        return dict(self.edits)

    def choice(self) -> StartChoice:
        """The choice shown."""
        texts = {name: edit.text() for name, edit in self.edits.items()}
        offset, q = FIELD_NAMES[StartKind.OFFSET], FIELD_NAMES[StartKind.ANGLES]
        return StartChoice(
            StartKind(self.combo.currentData()),
            (texts[offset[0]], texts[offset[1]]),
            (texts[q[0]], texts[q[1]]),
        )

    def set_choice(self, choice: StartChoice) -> None:
        """Show ``choice`` without emitting ``changed``."""
        blockers = [QSignalBlocker(widget) for widget in (self, self.combo, *self.edits.values())]
        self.combo.setCurrentIndex(max(0, self.combo.findData(str(choice.kind))))
        for name, text in choice.texts().items():
            if self.edits[name].text() != text:
                self.edits[name].setText(text)
        del blockers
        self._show_rows()

    def _edited(self, _text: str) -> None:
        self.changed.emit()

    def _kind_chosen(self) -> None:
        self._show_rows()
        self.changed.emit()

    def _show_rows(self) -> None:
        kind = StartKind(self.combo.currentData())
        for row_kind, row in self.rows.items():
            row.setVisible(row_kind is kind)
