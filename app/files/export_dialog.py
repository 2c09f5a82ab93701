"""What the export dialogs share: the row they end with (Export…, which then asks where, and Cancel) and how they
are shown."""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from PySide6.QtWidgets import QDialog, QDialogButtonBox, QPushButton

AnyDialog = TypeVar("AnyDialog", bound=QDialog)


def export_buttons(dialog: QDialog, name: str) -> tuple[QDialogButtonBox, QPushButton]:
    """Export… and Cancel, wired to ``dialog``'s accept and reject; the Export button is named ``name``."""
    buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Ok | QDialogButtonBox.StandardButton.Cancel)
    export_button = buttons.button(QDialogButtonBox.StandardButton.Ok)
    export_button.setObjectName(name)
    export_button.setText("Export…")
    buttons.accepted.connect(dialog.accept)
    buttons.rejected.connect(dialog.reject)
    return buttons, export_button


def show_export_dialog(dialog: AnyDialog, exported: Callable[[], object], closed: Callable[[], None]) -> AnyDialog:
    """Show ``dialog`` over its window without waiting (tests and the event loop go on); ``exported`` runs at its
    Export…, ``closed`` once it closed either way, and then it is deleted."""
    dialog.finished.connect(closed)
    # Deferred: the handlers of this close still read the dialog's choices.
    dialog.finished.connect(dialog.deleteLater)
    dialog.accepted.connect(exported)
    dialog.open()
    return dialog
