"""The control-law choice of the Parameters panel: resolved rate, damped least squares (λ) or the transpose law (α)."""

from __future__ import annotations

from PySide6.QtWidgets import QComboBox, QHBoxLayout, QLabel, QWidget

from app.model.law_choice import FIELD_LABELS, FIELD_NAMES, LAW_LABELS, LawChoice, LawKind
from app.panel.choice_box import ChoiceBox

CHOICE_TIP = (
    "How the command u = ẋ* − Kδ becomes joint rates. Resolved rate (the original): dq/dt = J⁻¹u, exact tracking, "
    "undefined where the arm is stretched out or folded (the run stops with SINGULAR_CONFIGURATION_ERROR). "
    "Damped least squares: dq/dt = Jᵀ(JJᵀ + λ²I)⁻¹u, defined everywhere, a small error near those poses for bounded "
    "joint rates. Jacobian transpose: dq/dt = αJᵀu, no inverse at all; the tip lags a moving path"
)
TOOLTIPS: dict[str, str] = {
    "dampingEdit": "λ (m), the damping of damped least squares: 0 is resolved rate; larger keeps the joint rates "
    "smaller near a singular pose (|dq/dt| ≤ |u| / 2λ) and leaves a larger error there. 0.01 to 0.1 m is usual",
    "alphaEdit": "α (1/m²), the gain of the transpose law dq/dt = αJᵀu: larger follows more closely, until α K |J|² h "
    "passes the solver's stability limit (a warning says so)",
}


class LawBox(ChoiceBox):
    """A choice of control law and, under it, the number of the chosen law when it has one (λ or α)."""

    def __init__(self, choice_box: QComboBox) -> None:
        super().__init__("lawCombo", choice_box, LAW_LABELS.items(), CHOICE_TIP)
        self.setObjectName("lawBox")
        for kind, name in FIELD_NAMES.items():
            row = QWidget()
            row.setObjectName(f"law{kind.name.capitalize()}Row")
            line = QHBoxLayout(row)
            line.setContentsMargins(0, 0, 0, 0)
            edit = self.number_field(name, TOOLTIPS[name])
            label = QLabel(FIELD_LABELS[name])
            label.setBuddy(edit)
            line.addWidget(label)
            line.addWidget(edit, 1)
            self.add_row(kind, row)

    def choice(self) -> LawChoice:
        """The choice shown."""
        texts = {name: edit.text() for name, edit in self.edits.items()}
        return LawChoice(
            LawKind(self.chosen), texts[FIELD_NAMES[LawKind.DAMPED]], texts[FIELD_NAMES[LawKind.TRANSPOSE]]
        )

    def set_choice(self, choice: LawChoice) -> None:
        """Show ``choice`` without emitting ``changed``."""
        self.show_choice(choice.kind, choice.texts())
