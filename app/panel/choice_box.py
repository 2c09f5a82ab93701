"""A choice of the Parameters panel with number fields of its own: a combo, and a row of fields shown for each choice
that has any (the start pose, the control law)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from PySide6.QtCore import QSignalBlocker, Signal
from PySide6.QtWidgets import QComboBox, QLineEdit, QVBoxLayout, QWidget

from app.model.texts import wrap_tip


class ChoiceBox(QWidget):
    """A combo box of choices (their values as data) and, under it, the row of the chosen one; each choice keeps the
    text of its own fields when another is chosen.

    ``changed`` is emitted once for every user change.
    """

    changed = Signal()

    def __init__(self, name: str, combo: QComboBox, labels: Iterable[tuple[str, str]], tip: str) -> None:
        super().__init__()
        self.combo = combo
        self.combo.setObjectName(name)
        for value, label in labels:
            self.combo.addItem(label, str(value))
        self.combo.setToolTip(wrap_tip(tip))
        self.edits: dict[str, QLineEdit] = {}
        self.rows: dict[str, QWidget] = {}
        self._layout = QVBoxLayout(self)
        self._layout.setContentsMargins(0, 0, 0, 0)
        self._layout.addWidget(self.combo)
        self.combo.currentIndexChanged.connect(self._chosen)

    def add_row(self, value: str, row: QWidget) -> None:
        """``row`` is shown while ``value`` is chosen."""
        self.rows[value] = row
        self._layout.addWidget(row)
        self._show_rows()

    def number_field(self, name: str, tip: str) -> QLineEdit:
        """A new field named ``name`` whose edits are changes of the choice."""
        edit = QLineEdit()
        edit.setObjectName(name)
        edit.setToolTip(wrap_tip(tip))
        edit.textChanged.connect(self._edited)
        self.edits[name] = edit
        return edit

    def fields(self) -> dict[str, QWidget]:
        """The number fields by objectName, for the panel to mark when invalid."""
        return dict(self.edits)

    @property
    def chosen(self) -> str:
        """The value of the choice shown."""
        return str(self.combo.currentData())

    def show_choice(self, value: str, texts: Mapping[str, str]) -> None:
        """Show choice ``value`` and the fields' ``texts`` (by objectName) without emitting ``changed``."""
        blockers = [QSignalBlocker(widget) for widget in (self, self.combo, *self.edits.values())]
        self.combo.setCurrentIndex(max(0, self.combo.findData(value)))
        for name, text in texts.items():
            if self.edits[name].text() != text:
                self.edits[name].setText(text)
        del blockers
        self._show_rows()

    def _edited(self, _text: str) -> None:
        self.changed.emit()

    def _chosen(self) -> None:
        self._show_rows()
        self.changed.emit()

    def _show_rows(self) -> None:
        chosen = self.chosen
        for value, row in self.rows.items():
            row.setVisible(value == chosen)
