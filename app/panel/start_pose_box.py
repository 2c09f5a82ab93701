"""The start-pose choice of the Parameters panel: on the path, offset by (δx0, δy0), or joint angles (q1, q2)."""

from __future__ import annotations

from PySide6.QtWidgets import QComboBox, QGridLayout, QLabel, QWidget

from app.model.start_choice import FIELD_LABELS, FIELD_NAMES, START_LABELS, UNITS, StartChoice, StartKind
from app.panel.choice_box import ChoiceBox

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


class StartPoseBox(ChoiceBox):
    """A choice of start pose and the two numbers of the chosen one (each choice keeps its own numbers).

    ``changed`` is emitted once for every user change.
    """

    def __init__(self, choice_box: QComboBox) -> None:
        super().__init__("startPoseCombo", choice_box, START_LABELS.items(), CHOICE_TIP)
        self.setObjectName("startPoseBox")
        for kind, names in FIELD_NAMES.items():
            self.add_row(kind, self._row(kind, names))

    def _row(self, kind: StartKind, names: tuple[str, str]) -> QWidget:
        row = QWidget()
        row.setObjectName(f"start{kind.capitalize()}Row")
        grid = QGridLayout(row)
        grid.setContentsMargins(0, 0, 0, 0)
        for column, name in enumerate(names):
            edit = self.number_field(name, TOOLTIPS[name])
            edit.setPlaceholderText(UNITS[kind])
            label = QLabel(f"{FIELD_LABELS[name]} ({UNITS[kind]})")
            label.setBuddy(edit)
            grid.addWidget(label, 0, 2 * column)
            grid.addWidget(edit, 0, 2 * column + 1)
        return row

    def choice(self) -> StartChoice:
        """The choice shown."""
        texts = {name: edit.text() for name, edit in self.edits.items()}
        offset, q = FIELD_NAMES[StartKind.OFFSET], FIELD_NAMES[StartKind.ANGLES]
        return StartChoice(
            StartKind(self.chosen),
            (texts[offset[0]], texts[offset[1]]),
            (texts[q[0]], texts[q[1]]),
        )

    def set_choice(self, choice: StartChoice) -> None:
        """Show ``choice`` without emitting ``changed``."""
        self.show_choice(choice.kind, choice.texts())
