"""Edit → Undo and Redo: the model's edits (app/model/edits.py) on a QUndoStack, undone and redone on Ctrl+Z, Ctrl+Shift+Z.

What the stack keeps and when it forgets (see docs/ARCHITECTURE.md, *Undo*):

- a drawn stroke, a deletion of runs and Clear are pushed as they are made; a new one drops
  what could be redone (Qt's rule);
- Run in Draw then simulate is pushed once its runs are made: undoing it takes its runs out and
  puts back the strokes it took, so the stroke, Clear and deletion edits before it apply again;
- opening a session replaces every run and stroke: the stack is emptied;
- while a run goes or runs are replayed, Undo and Redo are disabled (``UiState.undo_enabled``).
"""

from __future__ import annotations

from PySide6.QtCore import QObject
from PySide6.QtGui import QAction, QKeySequence, QUndoCommand, QUndoStack

from app.model import WindowModel
from app.model.edits import Edit, Edits
from app.services.messages import MessageCenter


class EditCommand(QUndoCommand):
    """One model edit on the stack; it was made before it was pushed, so the stack's first redo does nothing."""

    def __init__(self, edit: Edit) -> None:
        super().__init__(edit.text)
        self.edit = edit
        self._made = True

    def redo(self) -> None:
        if self._made:
            self._made = False
            return
        self.edit.redo()

    def undo(self) -> None:
        self.edit.undo()


class UndoHistory(QObject):
    """The window's undo stack; ``edits`` gives the commands that make the edits it keeps."""

    def __init__(
        self,
        model: WindowModel,
        undo_action: QAction,
        redo_action: QAction,
        messages: MessageCenter,
        parent: QObject | None = None,
    ) -> None:
        super().__init__(parent)
        self.edits = Edits(model)
        self.stack = QUndoStack(self)
        self.stack.setObjectName("undoStack")
        self._undo_action = undo_action
        self._redo_action = redo_action
        self._messages = messages
        self._allowed = True
        self.edits.made.connect(self._push)
        self.edits.outdated.connect(self._forget)
        undo_action.triggered.connect(self.undo)
        redo_action.triggered.connect(self.redo)
        self.stack.indexChanged.connect(self._update_actions)
        self.stack.cleanChanged.connect(self._update_actions)
        self._update_actions()

    def set_allowed(self, allowed: bool) -> None:
        """Allow Undo and Redo or not (the window's state: not while a run goes)."""
        self._allowed = allowed
        self._update_actions()

    def undo(self) -> None:
        """Edit → Undo: take back the last edit."""
        if self._allowed and self.edits.allowed and self.stack.canUndo():
            text = self.stack.undoText()
            self.stack.undo()
            self._messages.info(f"Undone: {text} — Redo ({_keys(self._redo_action)}) makes it again")

    def redo(self) -> None:
        """Edit → Redo: make the last undone edit again."""
        if self._allowed and self.edits.allowed and self.stack.canRedo():
            text = self.stack.redoText()
            self.stack.redo()
            self._messages.info(f"Redone: {text} — Undo ({_keys(self._undo_action)}) takes it back")

    def _push(self, edit: Edit) -> None:
        """Keep ``edit``, made just now, and say what it did when the model has not (a deletion, Clear)."""
        self.stack.push(EditCommand(edit))
        if edit.made_text is not None:
            self._messages.info(f"{edit.made_text} — Undo ({_keys(self._undo_action)}) takes it back")

    def edits_on_stack(self) -> list[Edit]:
        """Every edit on the stack, oldest first (those after :meth:`QUndoStack.index` were undone)."""
        commands = (self.stack.command(index) for index in range(self.stack.count()))
        return [command.edit for command in commands if isinstance(command, EditCommand)]

    def _forget(self) -> None:
        """Drop every edit: none applies to the runs and strokes of an opened session."""
        self.stack.clear()

    def _update_actions(self, *_: object) -> None:
        stack, allowed = self.stack, self._allowed
        self._undo_action.setEnabled(allowed and stack.canUndo())
        self._redo_action.setEnabled(allowed and stack.canRedo())
        self._undo_action.setText(f"Undo {stack.undoText()}" if stack.canUndo() else "Undo")
        self._redo_action.setText(f"Redo {stack.redoText()}" if stack.canRedo() else "Redo")


def _keys(action: QAction) -> str:
    """The first shortcut of ``action``, as the platform writes it."""
    shortcuts = action.shortcuts()
    return shortcuts[0].toString(QKeySequence.SequenceFormat.NativeText) if shortcuts else "no shortcut"
