"""The plot of a one-parameter study: each run's metric against its value, points coloured by status, log axes as needed."""

from __future__ import annotations

from PySide6.QtCore import QPoint, QPointF, Signal
from PySide6.QtWidgets import QWidget

import pyqtgraph as pg

from app.model.studies import LABELS, StudyPoints, metric_label, point_tip, status_colour, study_points
from core.study import StudyRecord
from core.vocabulary import RunStatus

POINT_SIZE = 9


class StudyPlot(pg.PlotWidget):
    """A metric of each run against the studied value; one scatter item per status, made once.

    An axis is logarithmic when its values span more than a decade
    (:func:`app.model.studies.study_points`). ``point_clicked`` carries the index of the run
    clicked (its place in the study's values).
    """

    point_clicked = Signal(int)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent, background="w")
        self.setObjectName("studyPlot")
        for name in ("left", "bottom"):
            axis = self.getAxis(name)
            axis.setPen(pg.mkPen("k"))
            axis.setTextPen(pg.mkPen("k"))
            axis.enableAutoSIPrefix(False)  # powers of ten on a log axis: no "(x0.001)" on the label
        self.setMinimumSize(420, 220)
        self.showGrid(x=True, y=True, alpha=0.25)
        self.legend = self.addLegend(offset=(-10, -10), labelTextColor="k", brush=pg.mkBrush(255, 255, 255, 220))
        self._items: dict[RunStatus, pg.ScatterPlotItem] = {}
        self.record: StudyRecord | None = None
        self.shown_metric = "max_error"
        self.points: StudyPoints | None = None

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

    def show_study(self, record: StudyRecord | None, metric: str | None = None) -> None:
        """Plot ``record``'s runs so far (nothing for ``None``) by ``metric`` (the one shown when not given)."""
        self.record = record
        if metric is not None:
            self.shown_metric = metric
        self.legend.clear()
        groups: dict[RunStatus, list[int]] = {}
        summaries = () if record is None else record.summaries
        for index, line in enumerate(summaries):
            groups.setdefault(line.status, []).append(index)
        self.points = None if record is None else study_points(record, self.shown_metric)
        for status in sorted(set(groups) | set(self._items), key=str):
            indices = groups.get(status, [])
            item = self._item(status)
            points = self.points
            xs = [points.x[k] for k in indices] if points is not None else []
            ys = [points.y[k] for k in indices] if points is not None else []
            item.setData(x=xs, y=ys, data=indices)
            if indices:
                self.legend.addItem(item, f"{status} ({len(indices)})")
        if record is not None and self.points is not None:
            self.getAxis("bottom").setLogMode(self.points.log_x)
            self.getAxis("left").setLogMode(self.points.log_y)
            self.setLabel("bottom", LABELS.get(record.study.parameter, record.study.parameter))
            self.setLabel("left", metric_label(self.shown_metric, record.study))
        if summaries:
            # Fitted now (not at the next paint), so a point's pixel is known as soon as it is drawn.
            self.getPlotItem().getViewBox().autoRange()

    def _tip(self, x: float, y: float, data: object) -> str:
        assert self.record is not None and self.points is not None
        index = int(data)  # type: ignore[call-overload]  # the run's index, set with setData
        line = self.record.summaries[index]
        return point_tip(self.record.study, index, line, self.shown_metric, index in self.points.at_floor)

    def _clicked(self, _item: pg.ScatterPlotItem, points: list[pg.SpotItem], _event: object) -> None:
        if len(points):
            self.point_clicked.emit(int(points[0].data()))

    def point_pixel(self, index: int) -> QPoint:
        """Where run ``index``'s point is on this widget's viewport, in pixels (tests click there)."""
        assert self.points is not None
        view = QPointF(self.points.x[index], self.points.y[index])
        return self.mapFromScene(self.getPlotItem().getViewBox().mapViewToScene(view))
