"""A two-parameter study as a colour map, without Qt: each cell's metric, the failed cells' colours, the axes' ticks.

:func:`map_cells` turns a grid study's summaries into what the map draws: the metric of each
cell (log10 of it when the figures span more than a decade), the colour range, and an RGBA
layer that paints every failed cell in its status's colour (the points' colours of
:mod:`app.model.studies`), so that where runs start to fail (Euler's K·h = 2) is an edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from app.model.studies import spans_decades, status_colour
from core.study import Study, StudyRecord, linear_values
from core.vocabulary import RunStatus

#: Cells with no figure for the metric although their run did not fail (a run that never settled) are this grey.
NO_FIGURE_COLOUR = "#c8c8c8"
#: An axis of the map is labelled at this many of its values at most.
MOST_TICKS = 7


def rgba(colour: str) -> tuple[int, int, int, int]:
    """``#rrggbb`` as opaque (r, g, b, a) bytes."""
    return int(colour[1:3], 16), int(colour[3:5], 16), int(colour[5:7], 16), 255


@dataclass(frozen=True, eq=False)
class MapCells:
    """What the map of a grid study draws for one metric.

    ``image`` is ``(len(values), len(second_values))``: each cell's metric (log10 of it when
    ``log``), NaN where there is none (not run yet, failed, or no figure); ``levels`` its colour
    range; ``overlay`` the RGBA bytes of the failed and figure-less cells (transparent elsewhere);
    ``failed`` how many cells failed with each status, ``no_figure`` how many ran but have no figure.
    """

    image: np.ndarray
    levels: tuple[float, float]
    log: bool
    overlay: np.ndarray
    failed: dict[RunStatus, int]
    no_figure: int


def map_cells(record: StudyRecord, metric: str) -> MapCells:
    """The map of ``record``'s cells run so far by ``metric``."""
    study = record.study
    shape = study.shape
    figures = np.full(shape, np.nan)
    overlay = np.zeros((*shape, 4), dtype=np.uint8)
    failed: dict[RunStatus, int] = {}
    no_figure = 0
    for index, line in enumerate(record.summaries):
        cell = study.cell(index)
        value = line.metric(metric)
        if line.status.failed:
            overlay[cell] = rgba(status_colour(line.status))
            failed[line.status] = failed.get(line.status, 0) + 1
        elif value is None or not math.isfinite(value):
            overlay[cell] = rgba(NO_FIGURE_COLOUR)
            no_figure += 1
        else:
            figures[cell] = value
    found = figures[np.isfinite(figures)]
    log = spans_decades(found[found > 0].tolist())
    with np.errstate(divide="ignore", invalid="ignore"):
        image = np.where(figures > 0, np.log10(figures), np.nan) if log else figures
    shown = image[np.isfinite(image)]
    low, high = (float(shown.min()), float(shown.max())) if shown.size else (0.0, 1.0)
    if low == high:
        low, high = low - 0.5, high + 0.5  # one colour for all: the middle of the map's range
    return MapCells(image, (low, high), log, overlay, failed, no_figure)


def _round_step(span: float) -> float:
    """A step of 1, 2 or 5 times a power of ten that cuts ``span`` in about :data:`MOST_TICKS` - 1 parts."""
    rough = span / (MOST_TICKS - 1)
    power = 10 ** math.floor(math.log10(rough))
    return float(next(factor * power for factor in (1, 2, 5, 10) if factor * power >= rough))


def axis_ticks(values: tuple[float, ...]) -> list[tuple[float, str]]:
    """Ticks for a map axis in cell coordinates (cell i at i), at most :data:`MOST_TICKS`.

    Evenly spaced values (a range) get round numbers where they fall between the cells; other
    values (a list) are labelled at cells of their own, the ends included.

    Example:
        >>> axis_ticks((0.0, 0.25, 0.5, 0.75, 1.0))[:3]
        [(0.0, '0'), (0.8, '0.2'), (1.6, '0.4')]
        >>> axis_ticks((1.0, 2.0, 5.0))
        [(0.0, '1'), (1.0, '2'), (2.0, '5')]
    """
    count = len(values)
    first, last = values[0], values[-1]
    if count > 2 and last > first and linear_values(first, last, count) == values:
        step = _round_step(last - first)
        per_cell = (last - first) / (count - 1)
        start = math.ceil(first / step - 1e-9)
        ticks = [k * step for k in range(start, math.floor(last / step + 1e-9) + 1)]
        return [((tick - first) / per_cell, f"{tick:.6g}") for tick in ticks]
    chosen = (
        sorted({round(k * (count - 1) / (MOST_TICKS - 1)) for k in range(MOST_TICKS)})
        if count > MOST_TICKS
        else list(range(count))
    )
    return [(float(index), f"{values[index]:.4g}") for index in chosen]


def log_ticks(low: float, high: float) -> list[tuple[float, str]]:
    """Ticks of a colour bar whose values are log10 of the figures, from ``low`` to ``high``: at 1, 2 and 5 times
    each power of ten (the powers only over more than two decades), or at its two ends when none falls inside.

    Example:
        >>> log_ticks(-3.0, -1.5)
        [(-3.0, '0.001'), (-2.69897, '0.002'), (-2.30103, '0.005'), (-2.0, '0.01'), (-1.69897, '0.02')]
    """
    factors = (1.0,) if high - low > 2 else (1.0, 2.0, 5.0)
    ticks = [
        (round(power + math.log10(factor), 6), f"{factor * 10.0**power:.3g}")
        for power in range(math.floor(low), math.ceil(high) + 1)
        for factor in factors
        if low - 1e-9 <= power + math.log10(factor) <= high + 1e-9
    ]
    return ticks or [(low, f"{10**low:.3g}"), (high, f"{10**high:.3g}")]


def cell_at(study: Study, x: float, y: float) -> int | None:
    """The run whose cell holds the point ``(x, y)`` of the map (cell i, j spans i ± ½, j ± ½), or ``None``."""
    count_x, count_y = study.shape
    i, j = math.floor(x + 0.5), math.floor(y + 0.5)
    if not (0 <= i < count_x and 0 <= j < count_y):
        return None
    return i * count_y + j
