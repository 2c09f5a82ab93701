"""The map of a two-parameter study: the metric of each cell as a colour, with a colour bar; failed cells in their
status's colour, so where runs start to fail is an edge; hovering a cell tells its run, clicking it opens that run."""

from __future__ import annotations

from PySide6.QtCore import QPoint, QPointF, QRectF, Qt, Signal
from PySide6.QtWidgets import QLabel, QVBoxLayout, QWidget

import pyqtgraph as pg

from app.model.studies import LABELS, axis_label, point_tip, status_colour
from app.model.study_map import NO_FIGURE_COLOUR, MapCells, axis_ticks, cell_at, log_ticks, map_cells
from core.study import StudyRecord

#: The colours of the metric, low to high (perceptually even; no red or purple, which failed cells use).
COLOUR_MAP = "viridis"


class StudyMap(QWidget):
    """A grid study drawn as cells: x the first parameter's values, y the second's (cell i, j at (i, j)).

    ``view`` is the plot (an ImageItem of the metric with a ColorBarItem, and an ImageItem of
    the failed cells above it); ``legend_label`` names the failed cells' statuses in their
    colours. ``cell_clicked`` carries the index of the run clicked.
    """

    cell_clicked = Signal(int)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("studyMap")
        self.view = pg.PlotWidget(background="w")
        self.view.setObjectName("studyMapView")
        self.view.setMinimumSize(420, 220)
        for name in ("left", "bottom"):
            axis = self.view.getAxis(name)
            axis.setPen(pg.mkPen("k"))
            axis.setTextPen(pg.mkPen("k"))
        self.image = pg.ImageItem(axisOrder="col-major")  # image[i, j] is the cell at x = i, y = j
        self.overlay = pg.ImageItem(axisOrder="col-major")
        self.overlay.setZValue(1)
        self.view.addItem(self.image)
        self.view.addItem(self.overlay)
        self.bar = pg.ColorBarItem(
            colorMap=pg.colormap.get(COLOUR_MAP), interactive=False, width=16, colorMapMenu=False
        )
        self.bar.setImageItem(self.image, insert_in=self.view.getPlotItem())
        for name in ("left", "right"):
            self.bar.getAxis(name).setTextPen(pg.mkPen("k"))
            self.bar.getAxis(name).setPen(pg.mkPen("k"))
        self.legend_label = QLabel()
        self.legend_label.setObjectName("studyMapLegendLabel")
        self.legend_label.setWordWrap(True)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.view, 1)
        layout.addWidget(self.legend_label)
        self.record: StudyRecord | None = None
        self.shown_metric = "max_error"
        self.cells: MapCells | None = None
        scene = self.view.scene()
        scene.sigMouseMoved.connect(self._hovered)
        scene.sigMouseClicked.connect(self._clicked)

    def show_study(self, record: StudyRecord | None, metric: str | None = None) -> None:
        """Draw ``record``'s cells run so far (nothing for ``None``) by ``metric`` (the one shown when not given)."""
        self.record = record
        if metric is not None:
            self.shown_metric = metric
        if record is None or not record.study.is_grid:
            self.cells = None
            self.image.clear()
            self.overlay.clear()
            self.legend_label.setText("")
            return
        study = record.study
        cells = self.cells = map_cells(record, self.shown_metric)
        count_x, count_y = study.shape
        area = QRectF(-0.5, -0.5, count_x, count_y)
        self.image.setImage(cells.image, autoLevels=False, levels=cells.levels)
        self.image.setRect(area)
        self.overlay.setImage(cells.overlay, autoLevels=False)
        self.overlay.setRect(area)
        self.bar.setLevels(cells.levels)
        # Log10 of the figures on a log scale: labelled with the figures themselves.
        self.bar.axis.setTicks([log_ticks(*cells.levels)] if cells.log else None)
        self.bar.getAxis("left").setLabel(axis_label(self.shown_metric, study), color="k")
        assert study.second_parameter is not None
        for name, parameter, values in (
            ("bottom", study.parameter, study.values),
            ("left", study.second_parameter, study.second_values),
        ):
            self.view.getAxis(name).setTicks([axis_ticks(values)])
            self.view.setLabel(name, LABELS.get(parameter, parameter))
        self.view.getPlotItem().getViewBox().setRange(area, padding=0)
        self.legend_label.setText(self._legend(cells))

    def _legend(self, cells: MapCells) -> str:
        """The failed cells' statuses, each as a square of its colour, and the grey of a cell without the figure."""
        squares = [
            f"<span style='color:{status_colour(status)}'>■</span> {status} ({count})"
            for status, count in sorted(cells.failed.items(), key=lambda item: str(item[0]))
        ]
        if cells.no_figure:
            squares.append(f"<span style='color:{NO_FIGURE_COLOUR}'>■</span> no figure ({cells.no_figure})")
        if not squares:
            return "Cells coloured by the metric (the bar); none failed."
        return " &nbsp; ".join(["Cells coloured by the metric (the bar); failed ones by their status:", *squares])

    def _cell(self, scene_position: QPointF) -> int | None:
        if self.record is None or not self.record.study.is_grid:
            return None
        view = self.view.getPlotItem().getViewBox().mapSceneToView(scene_position)
        index = cell_at(self.record.study, view.x(), view.y())
        return index if index is not None and index < len(self.record.summaries) else None

    def _hovered(self, scene_position: QPointF) -> None:
        index = self._cell(scene_position)
        box = self.view.getPlotItem().getViewBox()
        if index is None or self.record is None:
            box.setToolTip("")
            return
        line = self.record.summaries[index]
        box.setToolTip(point_tip(self.record.study, index, line, self.shown_metric))

    def _clicked(self, event: object) -> None:
        button = event.button()  # type: ignore[attr-defined]  # pyqtgraph's MouseClickEvent
        if button != Qt.MouseButton.LeftButton:
            return
        index = self._cell(event.scenePos())  # type: ignore[attr-defined]
        if index is not None:
            self.cell_clicked.emit(index)

    def cell_pixel(self, index: int) -> QPoint:
        """The middle of run ``index``'s cell on the view's viewport, in pixels (tests click there)."""
        assert self.record is not None
        i, j = self.record.study.cell(index)
        scene = self.view.getPlotItem().getViewBox().mapViewToScene(QPointF(i, j))
        return self.view.mapFromScene(scene)
