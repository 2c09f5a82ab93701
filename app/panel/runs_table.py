"""The runs table: a Qt view of the window model's runs, its rows selecting runs in the model, each run's colour in
its row (kept in view when the parameter columns, chosen from the header's context menu, scroll sideways), and the
compared runs' labels in their tooltips."""

from __future__ import annotations

from functools import cache
from typing import Any

from PySide6.QtCore import (
    QAbstractTableModel,
    QItemSelection,
    QItemSelectionModel,
    QModelIndex,
    QObject,
    QPersistentModelIndex,
    QPoint,
    QSettings,
    QSize,
    Qt,
)
from PySide6.QtGui import QAction, QColor, QIcon, QPainter, QPixmap, QResizeEvent
from PySide6.QtWidgets import QAbstractItemView, QHeaderView, QMenu, QTableView, QWidget

from app.model import Run, WindowModel
from app.model.colours import run_colour, run_colour_name
from app.model.run_columns import PARAMETER_COLUMNS, ShownColumns, parameter_cell
from app.model.run_labels import run_labels
from app.model.runs import RunList
from app.model.texts import STATUS_LABELS, status_label, wrap_tip
from app.panel.frozen_column import FrozenColumn
from core import Mode

MODE_LABELS = {Mode.GIVEN: "Given", Mode.DRAWN: "Drawn", Mode.LIVE: "Live"}
HEADERS = ("#", "Mode", "Samples", "Dur. (s)", "max |δ| (m)", "Status")
HEADER_TIPS = (
    "Run number",
    "How the reference was given: a given signal, a drawn stroke, or live follow",
    "Number of samples computed",
    "Duration: simulated time covered, in seconds",
    "Largest tracking error |δ| = |x − x*| over the run, in metres",
    "ok, stopped, or a short form of the error that ended the run (hover for its code and message)",
)
# The widest text each column shows (a run has at most 10,000,000 samples), for its width.
WIDEST = ("999", "Drawn", "10,000,000", "0.0001234", "1.23e-05", max(STATUS_LABELS.values(), key=len))
STATUS_COLUMN = 5
#: The side of the colour swatch in the Run column, in pixels.
SWATCH_SIZE = 12
#: Pixels between the swatch and the run's number.
SWATCH_GAP = 6
#: Where the shown parameter columns are kept between launches (their keys, comma-separated).
COLUMNS_SETTING = "runsTable/parameterColumns"
# Pixels each side of a cell's text, for the style's margins and the sort indicator's room.
CELL_PADDING = 6
NO_PARENT = QModelIndex()

Index = QModelIndex | QPersistentModelIndex


class RunsTableModel(QAbstractTableModel):
    """The rows of a :class:`app.model.runs.RunList`, one per run; it keeps no runs of its own.

    The list tells what changed after the fact; the row count shown here follows it, so
    views always see the rows announced by ``beginInsertRows`` and the like.
    """

    def __init__(self, runs: RunList, columns: ShownColumns, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._runs = runs
        self._rows = len(runs)
        # The parameter columns as views were last told of them (the list changes before they hear of it).
        self._columns = columns
        self._extra = columns.columns
        # The compared runs' labels, by number (none when fewer than two runs are selected).
        self._labels: dict[int, str] = {}
        columns.inserted.connect(self._column_inserted)
        columns.removed.connect(self._column_removed)
        runs.added.connect(self._run_added)
        # Before the list lets go of them: while Qt removes the rows one by one (and moves the
        # current row, which the view reports), every row it may read is still the run it shows.
        runs.removing.connect(self._runs_removing)
        runs.reset.connect(self._runs_reset)

    def rowCount(self, parent: Index = NO_PARENT) -> int:
        return 0 if parent.isValid() else self._rows

    def columnCount(self, parent: Index = NO_PARENT) -> int:
        return 0 if parent.isValid() else len(HEADERS) + len(self._extra)

    def headerData(self, section: int, orientation: Qt.Orientation, role: int = Qt.ItemDataRole.DisplayRole) -> Any:
        if orientation != Qt.Orientation.Horizontal or not 0 <= section < self.columnCount():
            return None
        extra = section - len(HEADERS)
        if role == Qt.ItemDataRole.DisplayRole:
            return HEADERS[section] if extra < 0 else self._extra[extra].header
        if role == Qt.ItemDataRole.ToolTipRole:
            tip = HEADER_TIPS[section] if extra < 0 else self._extra[extra].tip
            return wrap_tip(f"{tip} (right-click to choose the parameter columns)")
        return None

    def data(self, index: Index, role: int = Qt.ItemDataRole.DisplayRole) -> Any:
        if not index.isValid() or not 0 <= index.row() < self._rows:
            return None
        run = self._runs[index.row()]
        column = index.column()
        if role == Qt.ItemDataRole.DisplayRole:
            extra = column - len(HEADERS)
            return _cell(run, column) if extra < 0 else parameter_cell(run, self._extra[extra])
        if role == Qt.ItemDataRole.DecorationRole and column == 0:
            return _swatch(run_colour(run.number))
        if role == Qt.ItemDataRole.ToolTipRole:
            return wrap_tip(_tooltip(run, column, self._labels.get(run.number)))
        if role == Qt.ItemDataRole.TextAlignmentRole and self._is_numeric(column):
            return int(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
        return None

    def _is_numeric(self, column: int) -> bool:
        extra = column - len(HEADERS)
        return column in (0, 2, 3, 4) if extra < 0 else self._extra[extra].numeric

    def run(self, row: int) -> Run:
        """The run shown in ``row``."""
        return self._runs[row]

    def set_compared(self, labels: dict[int, str]) -> None:
        """The labels of the runs compared now, by number, for their tooltips (none when one run or none is shown)."""
        self._labels = labels

    def _run_added(self, row: int) -> None:
        self.beginInsertRows(NO_PARENT, row, row)
        self._rows += 1
        self.endInsertRows()

    def _runs_removing(self, rows: list[int]) -> None:
        for row in rows:  # highest first, so the rows below are still where they were
            self.beginRemoveRows(NO_PARENT, row, row)
            self._rows -= 1
            self.endRemoveRows()

    def _runs_reset(self) -> None:
        self.beginResetModel()
        self._rows = len(self._runs)
        self.endResetModel()

    def _column_inserted(self, position: int) -> None:
        column = len(HEADERS) + position
        self.beginInsertColumns(NO_PARENT, column, column)
        self._extra = self._columns.columns
        self.endInsertColumns()

    def _column_removed(self, position: int) -> None:
        column = len(HEADERS) + position
        self.beginRemoveColumns(NO_PARENT, column, column)
        self._extra = self._columns.columns
        self.endRemoveColumns()


@cache
def _swatch(colour: tuple[int, int, int]) -> QIcon:
    """A square of ``colour`` with a grey edge, the same in a selected row (Qt would tint it with the highlight)."""
    pixmap = QPixmap(SWATCH_SIZE, SWATCH_SIZE)
    pixmap.fill(QColor(*colour))
    painter = QPainter(pixmap)
    painter.setPen(QColor(90, 90, 90))
    painter.drawRect(0, 0, SWATCH_SIZE - 1, SWATCH_SIZE - 1)
    painter.end()
    icon = QIcon()
    for mode in (QIcon.Mode.Normal, QIcon.Mode.Selected, QIcon.Mode.Active):
        icon.addPixmap(pixmap, mode)
    return icon


def _tooltip(run: Run, column: int, label: str | None = None) -> str:
    """What hovering ``run``'s cell in ``column`` tells; a compared run's starts with its ``label``."""
    result = run.result
    if column == 0:
        colour = run_colour_name(run.number)
        return f"Run {run.number} is drawn in {colour}" if label is None else f"{label}\nDrawn in {colour}"
    if result.message:
        status = f"{result.status}: {result.message}"
        return status if label is None else f"{label}\n{status}"
    return f"{label or f'Run {run.number}'}: {result.solver}, h = {result.h:g} s, vmax = {result.vmax:g} m/s"


def _cell(run: Run, column: int) -> str | None:
    result = run.result
    if column == 0:
        return str(run.number)
    if column == 1:
        return MODE_LABELS.get(result.mode, result.mode)
    if column == 2:
        return f"{len(result):,}"
    if column == 3:
        return f"{result.duration:.4g}"
    if column == 4:
        return f"{result.max_error:.3g}"  # computed once per run, not per repaint
    if column == STATUS_COLUMN:
        return status_label(result.status)
    return None


class RunsTable(QTableView):
    """The table of runs: selecting rows selects runs in the model, and the model's selection is what it shows."""

    def __init__(self, model: WindowModel, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("runsTable")
        self.window_model = model
        self.shown_columns = ShownColumns()
        self.table_model = RunsTableModel(model.runs, self.shown_columns, self)
        self.setModel(self.table_model)
        self.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        self.setSelectionMode(QAbstractItemView.SelectionMode.ExtendedSelection)
        self.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        # Tab and Shift+Tab leave the table (arrows move within it): with Qt's default they moved cell by cell,
        # wrapping, so focus never left, and each step selected the row it reached, collapsing a selection.
        self.setTabKeyNavigation(False)
        self.setIconSize(QSize(SWATCH_SIZE, SWATCH_SIZE))
        self.verticalHeader().hide()
        # By pixel: by column, the first column shown would be the one under the frozen number column.
        self.setHorizontalScrollMode(QAbstractItemView.ScrollMode.ScrollPerPixel)
        header = self.horizontalHeader()
        header.setSectionResizeMode(QHeaderView.ResizeMode.Interactive)
        header.setStretchLastSection(True)
        widths = [self._column_width(HEADERS[column], widest) for column, widest in enumerate(WIDEST)]
        widths[0] += SWATCH_SIZE + SWATCH_GAP
        for column, width in enumerate(widths):
            header.resizeSection(column, width)
        # Never narrower than its default columns: the dock cannot be squeezed (nor restored) to hide Status,
        # and the table scrolls sideways only once the user adds parameter columns.
        self.setMinimumWidth(sum(widths) + 2 * self.frameWidth() + self.verticalScrollBar().sizeHint().width())
        self.setContextMenuPolicy(Qt.ContextMenuPolicy.ActionsContextMenu)
        self.setToolTip(wrap_tip("Runs: select one or more to show them; Ctrl+E exports the selection (or all)"))
        self.columns_menu = self._make_columns_menu()
        header.setContextMenuPolicy(Qt.ContextMenuPolicy.CustomContextMenu)
        header.customContextMenuRequested.connect(self._header_menu_requested)
        self.table_model.columnsInserted.connect(self._columns_inserted)
        #: The run's number and colour swatch, in view however far the parameter columns scroll.
        self.frozen_column = FrozenColumn(self)
        self.frozen_column.setObjectName("runsFrozenColumn")
        frozen_header = self.frozen_column.horizontalHeader()
        frozen_header.setContextMenuPolicy(Qt.ContextMenuPolicy.CustomContextMenu)
        frozen_header.customContextMenuRequested.connect(
            lambda position: self._open_columns_menu(frozen_header.viewport().mapToGlobal(position))
        )
        self._showing = False
        self.selectionModel().selectionChanged.connect(self._user_selected)
        self.selectionModel().currentChanged.connect(self._user_selected)
        model.selection_changed.connect(self.show_selection)

    def _column_width(self, header_text: str, widest: str) -> int:
        """Pixels for a column from the longest text it shows: sizing to contents elides short words on some styles."""
        cells = self.fontMetrics().horizontalAdvance(widest)
        return max(cells, self.horizontalHeader().fontMetrics().horizontalAdvance(header_text)) + 2 * CELL_PADDING

    # ------------------------------------------------------------ parameter columns
    def _make_columns_menu(self) -> QMenu:
        """The header's context menu, made once: a checkable action per parameter column."""
        menu = QMenu(self)
        menu.setObjectName("runsColumnsMenu")
        menu.setToolTipsVisible(True)
        menu.addSection("Parameter columns")
        for column in PARAMETER_COLUMNS:
            action = QAction(column.header, menu)
            action.setObjectName(f"showColumn_{column.key}")
            action.setCheckable(True)
            action.setToolTip(wrap_tip(column.tip))
            action.toggled.connect(lambda shown, key=column.key: self.shown_columns.set_shown(key, shown))
            menu.addAction(action)
        return menu

    def column_action(self, key: str) -> QAction:
        """The menu action that shows or hides the parameter column ``key``."""
        action = self.columns_menu.findChild(QAction, f"showColumn_{key}")
        assert action is not None, key
        return action

    def _header_menu_requested(self, position: QPoint) -> None:
        # A scroll area's menu position is in its viewport.
        self._open_columns_menu(self.horizontalHeader().viewport().mapToGlobal(position))

    def _open_columns_menu(self, where: QPoint) -> None:
        for column in PARAMETER_COLUMNS:
            self.column_action(column.key).setChecked(self.shown_columns.is_shown(column.key))
        self.columns_menu.popup(where)  # popup, not exec: the window goes on while it is open

    def _columns_inserted(self, _parent: QModelIndex, first: int, last: int) -> None:
        header = self.horizontalHeader()
        for section in range(first, last + 1):
            column = self.shown_columns.columns[section - len(HEADERS)]
            header.resizeSection(section, self._column_width(column.header, column.widest))
        # The selected rows do not grow into a new column by themselves: select them whole again.
        rows = QItemSelection()
        for index in self.selectionModel().selectedIndexes():
            rows.select(index, index)
        self._showing = True
        try:
            flags = QItemSelectionModel.SelectionFlag.Select | QItemSelectionModel.SelectionFlag.Rows
            self.selectionModel().select(rows, flags)
        finally:
            self._showing = False

    def restore(self, settings: QSettings) -> None:
        """Show the parameter columns chosen at the last launch."""
        self.shown_columns.show_only(ShownColumns.keys_in_setting(settings.value(COLUMNS_SETTING, "")))

    def save(self, settings: QSettings) -> None:
        """Remember the shown parameter columns for the next launch."""
        settings.setValue(COLUMNS_SETTING, self.shown_columns.to_setting())

    # ------------------------------------------------------------ the frozen number column
    def resizeEvent(self, event: QResizeEvent) -> None:
        super().resizeEvent(event)
        self.frozen_column.place()

    def updateGeometries(self) -> None:
        super().updateGeometries()
        if hasattr(self, "frozen_column"):  # Qt lays the table out before its frozen column exists
            self.frozen_column.place()

    def scrollTo(
        self, index: Index, hint: QAbstractItemView.ScrollHint = QAbstractItemView.ScrollHint.EnsureVisible
    ) -> None:
        sideways = self.horizontalScrollBar().value()
        super().scrollTo(index, hint)
        self.frozen_column.keep_clear(index, sideways)

    # ------------------------------------------------------------ selection
    def selected_numbers(self) -> list[int]:
        """The numbers of the runs whose rows are selected, in table order."""
        rows = sorted({index.row() for index in self.selectionModel().selectedRows()})
        return [self.table_model.run(row).number for row in rows if row < self.table_model.rowCount()]

    def _user_selected(self, *_: object) -> None:
        if self._showing:
            return
        current = self.selectionModel().currentIndex()
        rows = self.table_model.rowCount()
        focus = self.table_model.run(current.row()).number if current.isValid() and current.row() < rows else None
        self.window_model.select(self.selected_numbers(), focus)

    def show_selection(self) -> None:
        """Select the rows of the model's selection (signals flow: the view repaints, the model sees no change)."""
        selection = self.window_model.selection
        runs = self.window_model.runs
        compared = self.window_model.selected_runs
        self.table_model.set_compared(run_labels(compared) if len(compared) > 1 else {})
        selection_model = self.selectionModel()
        # Not by blocking the selection model's signals: the view must hear of the change to repaint.
        self._showing = True
        try:
            if self.selected_numbers() != list(selection.numbers):
                chosen = QItemSelection()
                last_column = self.table_model.columnCount() - 1
                for number in selection.numbers:
                    row = runs.row_of(number)
                    if row is not None:
                        chosen.select(self.table_model.index(row, 0), self.table_model.index(row, last_column))
                selection_model.select(chosen, QItemSelectionModel.SelectionFlag.ClearAndSelect)
            focus_row = None if selection.focus is None else runs.row_of(selection.focus)
            if focus_row is not None and selection_model.currentIndex().row() != focus_row:
                focus_index = self.table_model.index(focus_row, 0)
                selection_model.setCurrentIndex(focus_index, QItemSelectionModel.SelectionFlag.NoUpdate)
                self.scrollTo(focus_index)
        finally:
            self._showing = False
