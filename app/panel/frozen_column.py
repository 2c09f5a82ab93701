"""A table's first column kept in view while its other columns scroll sideways: Qt's "frozen column" example, a second
view over the same model and selection that shows only that column, laid over the table's left edge."""

from __future__ import annotations

from PySide6.QtCore import QModelIndex, QPersistentModelIndex, Qt
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QAbstractItemView, QFrame, QHeaderView, QTableView


class FrozenColumn(QTableView):
    """Column 0 of ``table``, over the table's own: rows scroll with the table's, selection is the table's, and a
    press here puts the keyboard focus in the table (where the arrows and Ctrl+A act). The table calls
    :meth:`place` when its geometry changes and :meth:`keep_clear` when it scrolls to a cell."""

    def __init__(self, table: QTableView) -> None:
        super().__init__(table)
        self._table = table
        self.setModel(table.model())
        self.setSelectionModel(table.selectionModel())
        self.setSelectionBehavior(table.selectionBehavior())
        self.setSelectionMode(table.selectionMode())
        self.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.setIconSize(table.iconSize())
        self.setFrameShape(QFrame.Shape.NoFrame)
        self.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        self.setVerticalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        self.setVerticalScrollMode(table.verticalScrollMode())
        self.setToolTip(table.toolTip())
        # A right click goes on to the table, which shows its own actions.
        self.setContextMenuPolicy(Qt.ContextMenuPolicy.NoContextMenu)
        self.verticalHeader().hide()
        self.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.Fixed)
        table.viewport().stackUnder(self)
        model = table.model()
        model.columnsInserted.connect(self._hide_scrolling_columns)
        model.modelReset.connect(self._hide_scrolling_columns)
        self._hide_scrolling_columns()
        table.horizontalHeader().sectionResized.connect(self._column_resized)
        table.verticalHeader().sectionResized.connect(lambda row, _old, size: self.setRowHeight(row, size))
        self.verticalScrollBar().valueChanged.connect(table.verticalScrollBar().setValue)
        table.verticalScrollBar().valueChanged.connect(self.verticalScrollBar().setValue)
        self.setColumnWidth(0, table.columnWidth(0))
        self.place()

    def _hide_scrolling_columns(self, *_: object) -> None:
        for column in range(1, self.model().columnCount()):
            self.setColumnHidden(column, True)

    def _column_resized(self, column: int, _old: int, size: int) -> None:
        if column == 0:
            self.setColumnWidth(0, size)
            self.place()

    def place(self) -> None:
        """Over the table's first column: from its header's top to its viewport's bottom, as wide as the column."""
        table = self._table
        header = table.horizontalHeader()
        self.horizontalHeader().setFixedHeight(header.height())
        frame = table.frameWidth()
        left = frame + (table.verticalHeader().width() if table.verticalHeader().isVisible() else 0)
        self.setGeometry(left, frame, table.columnWidth(0), header.height() + table.viewport().height())

    def keep_clear(self, index: QModelIndex | QPersistentModelIndex, sideways: int) -> None:
        """After the table scrolled to ``index`` from ``sideways`` (its horizontal scroll before): the frozen column is
        always in view, so the table goes back to where the user scrolled it; a cell of another column is moved out
        from under this view."""
        bar = self._table.horizontalScrollBar()
        if index.column() == 0:
            bar.setValue(sideways)
            return
        left = self._table.visualRect(index).left()
        if left < self.width():
            bar.setValue(bar.value() - (self.width() - left))

    def mousePressEvent(self, event: QMouseEvent) -> None:
        self._table.setFocus(Qt.FocusReason.MouseFocusReason)
        super().mousePressEvent(event)
