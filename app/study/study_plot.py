"""The plot of a one-parameter study: each run's metric against its value, points coloured by status, log axes as needed."""

from __future__ import annotations

import math

from PySide6.QtCore import QPoint, QPointF, Signal
from PySide6.QtGui import QBrush, QPen
from PySide6.QtWidgets import QWidget

import pyqtgraph as pg

from app.model.studies import LABELS, StudyPoints, axis_label, decade_text, point_tip, status_colour, study_points
from core.study import StudyRecord
from core.vocabulary import RunStatus

POINT_SIZE = 9
#: A run drawn at the axis floor (no figure, or zero on a log axis) is an open triangle pointing down.
FLOOR_SYMBOL = "t"


class StudyAxis(pg.AxisItem):
    """An axis whose logarithmic ticks are labelled at 1, 2 and 5 times a power of ten only, as plain numbers
    (pyqtgraph's own labels every minor tick, which run into each other over a decade or two)."""

    def logTickStrings(self, values: list[float], scale: float, spacing: float) -> list[str]:
        return [decade_text(10 ** float(value) * scale) for value in values]


class StudyPlot(pg.PlotWidget):
    """A metric of each run against the studied value; one scatter item per status, made once.

    An axis is logarithmic when its values span more than a decade
    (:func:`app.model.studies.study_points`). ``point_clicked`` carries the index of the run
    clicked (its place in the study's values).
    """

    point_clicked = Signal(int)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent, background="w", axisItems={name: StudyAxis(name) for name in ("left", "bottom")})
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
        # Made once: each status's fill and floor outline, the points' outline and the floor points' fill.
        self._brushes: dict[RunStatus, QBrush] = {}
        self._floor_pens: dict[RunStatus, QPen] = {}
        self._outline, self._hollow = pg.mkPen("k", width=0.5), pg.mkBrush("w")
        # Not drawn: the legend's sample of a run at the floor.
        self._floor_sample = pg.ScatterPlotItem(
            size=POINT_SIZE, symbol=FLOOR_SYMBOL, pen=pg.mkPen("#555555"), brush=pg.mkBrush("w")
        )
        self.record: StudyRecord | None = None
        self.shown_metric = "max_error"
        self.points: StudyPoints | None = None

    def _item(self, status: RunStatus) -> pg.ScatterPlotItem:
        """The points of one status, made the first time that status appears and updated with setData after."""
        item = self._items.get(status)
        if item is None:
            colour = status_colour(status)
            self._brushes[status] = pg.mkBrush(colour)
            self._floor_pens[status] = pg.mkPen(colour, width=1.5)
            item = pg.ScatterPlotItem(
                size=POINT_SIZE,
                pen=self._outline,
                brush=self._brushes[status],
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
        points = self.points
        for status in sorted(set(groups) | set(self._items), key=str):
            indices = groups.get(status, [])
            self._draw(self._item(status), status, indices)
            if indices:
                self.legend.addItem(self._items[status], f"{status} ({len(indices)})")
        if record is not None and points is not None:
            if points.at_floor:
                self.legend.addItem(self._floor_sample, f"no figure: at the floor ({len(points.at_floor)})")
            self.getAxis("bottom").setLogMode(points.log_x)
            self.getAxis("left").setLogMode(points.log_y)
            self.setLabel("bottom", LABELS.get(record.study.parameter, record.study.parameter))
            self.setLabel("left", axis_label(self.shown_metric, record.study))
        if summaries and record is not None and points is not None:
            # Fitted now (not at the next paint), so a point's pixel is known as soon as it is drawn; across, every
            # value of the study from the first points on, so the axis stays put while the points come.
            box = self.getPlotItem().getViewBox()
            box.autoRange()
            ends = [min(record.study.values), max(record.study.values)]
            low, high = (math.log10(end) for end in ends) if points.log_x else ends
            box.setXRange(low, high, padding=0.05)

    def _draw(self, item: pg.ScatterPlotItem, status: RunStatus, indices: list[int]) -> None:
        """The points of one status: filled circles, or open triangles for those drawn at the floor."""
        points = self.points
        if points is None:
            item.setData(x=[], y=[], data=[])
            return
        xs, ys = [points.x[k] for k in indices], [points.y[k] for k in indices]
        if not points.at_floor.intersection(indices):
            # One style for all (a study of thousands of runs would make as many pens and brushes otherwise).
            item.setData(x=xs, y=ys, data=indices, symbol="o", brush=self._brushes[status], pen=self._outline)
            return
        floor = [k in points.at_floor for k in indices]
        item.setData(
            x=xs,
            y=ys,
            data=indices,
            symbol=[FLOOR_SYMBOL if low else "o" for low in floor],
            brush=[self._hollow if low else self._brushes[status] for low in floor],
            pen=[self._floor_pens[status] if low else self._outline for low in floor],
        )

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
