"""Growing buffers for drawing: a doubling buffer that keeps every sample, and a decimating one of bounded size."""

from __future__ import annotations

import math

import numpy as np


class GrowingColumns:
    """Columns of float64 that grow by doubling; every appended sample is kept (strokes, cursor paths)."""

    def __init__(self, columns: int, initial_capacity: int = 256) -> None:
        self._data = np.empty((columns, max(1, initial_capacity)))
        self._count = 0

    def __len__(self) -> int:
        return self._count

    def append(self, *values: float) -> None:
        """Add one sample, one value per column."""
        if self._count == self._data.shape[1]:
            self._data = np.concatenate((self._data, np.empty_like(self._data)), axis=1)
        self._data[:, self._count] = values
        self._count += 1

    def extend(self, *columns: np.ndarray) -> None:
        """Add a block of samples, one array per column, all of the same length."""
        length = len(columns[0])
        while self._count + length > self._data.shape[1]:
            self._data = np.concatenate((self._data, np.empty_like(self._data)), axis=1)
        for row, values in enumerate(columns):
            self._data[row, self._count : self._count + length] = values
        self._count += length

    def column(self, index: int) -> np.ndarray:
        """A view of column ``index`` (valid until the next append)."""
        return self._data[index, : self._count]

    def copy_columns(self) -> tuple[np.ndarray, ...]:
        """Independent copies of every column."""
        return tuple(self._data[i, : self._count].copy() for i in range(self._data.shape[0]))

    def clear(self) -> None:
        """Forget every sample (keeps the memory)."""
        self._count = 0


class DecimatedSeries:
    """A bounded-size picture of a growing signal: every ``stride``-th sample plus the latest one.

    The stride starts at 1 and doubles whenever ``capacity`` would be exceeded, so a
    run of any length is drawn from at most ``capacity + 1`` points and appending is
    O(new samples). Kept samples are those whose index is a multiple of the stride, so
    halving the buffer keeps a uniform spacing.
    """

    def __init__(self, columns: int, capacity: int = 8192) -> None:
        if capacity < 2:
            raise ValueError("capacity must be at least 2")
        self.capacity = capacity
        # One spare slot holds the latest sample when it is not a kept one.
        self._data = np.empty((columns, capacity + 1))
        self._count = 0
        self._seen = 0
        self._stride = 1
        self._latest: np.ndarray | None = None

    def __len__(self) -> int:
        """Number of points to draw."""
        return self._count + (1 if self._tail_needed() else 0)

    @property
    def stride(self) -> int:
        """Samples of the signal per kept point."""
        return self._stride

    def clear(self) -> None:
        """Forget every sample and return to stride 1."""
        self._count = 0
        self._seen = 0
        self._stride = 1
        self._latest = None

    def append(self, *columns: np.ndarray) -> None:
        """Add a block of consecutive samples, one array per column, all of the same length."""
        length = len(columns[0])
        if length == 0:
            return
        while True:
            offset = (-self._seen) % self._stride
            kept = 0 if offset >= length else (length - 1 - offset) // self._stride + 1
            if self._count + kept <= self.capacity:
                break
            self._halve()
        if kept:
            end = self._count + kept
            for row, values in enumerate(columns):
                self._data[row, self._count : end] = values[offset :: self._stride]
            self._count = end
        self._latest = np.array([values[-1] for values in columns], dtype=float)
        self._seen += length

    def column(self, index: int) -> np.ndarray:
        """Points of column ``index`` to draw, ending with the latest sample (a view, valid until the next change)."""
        if self._tail_needed():
            self._data[:, self._count] = self._latest
            return self._data[index, : self._count + 1]
        return self._data[index, : self._count]

    def _tail_needed(self) -> bool:
        # The latest sample is kept already when its index is a multiple of the stride.
        return self._seen > 0 and (self._seen - 1) % self._stride != 0

    def _halve(self) -> None:
        kept = self._data[:, : self._count : 2]
        self._count = kept.shape[1]
        self._data[:, : self._count] = kept.copy()
        self._stride *= 2


def _turning(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cumulative length along the polyline at each point, and cumulative absolute turning up to each point.

    A zero-length step has no heading; the turn is counted where the path moves on again.
    """
    dx, dy = np.diff(x), np.diff(y)
    steps = np.hypot(dx, dy)
    length = np.concatenate(([0.0], np.cumsum(steps)))
    turn = np.zeros(len(x))
    moving = np.flatnonzero(steps > 0.0)
    if moving.size > 1:
        heading = np.arctan2(dy[moving], dx[moving])
        change = np.diff(heading)
        # Wrapped to [-pi, pi]: the turn between two headings, not the difference of their angles.
        turn[moving[1:]] = np.abs((change + np.pi) % (2.0 * np.pi) - np.pi)
    return length, np.cumsum(turn)


def _longest_chord(length: np.ndarray, turning: np.ndarray, start: int, limit: float) -> int:
    """The farthest point ``j`` the chord from ``start`` may reach with every point between within the bound.

    A stretch of path of length L that turns by Θ in all stays within L·Θ/2 of its chord
    (within (L/2)·sin Θ for Θ ≤ π/2, within L/2 always), so ``L·Θ ≤ limit`` (= 2 × the
    tolerance) keeps every dropped point within the tolerance. The product only grows with
    ``j``: an exponential then a binary search finds the farthest ``j``.
    """
    last = len(length) - 1
    base_length, base_turning = length[start], turning[start]

    def fits(j: int) -> bool:
        return bool((length[j] - base_length) * (turning[j - 1] - base_turning) <= limit)

    good, step = start + 1, 1
    while good < last:
        probe = min(last, good + step)
        if not fits(probe):
            bad = probe
            break
        good, step = probe, step * 2
    else:
        return last
    while bad - good > 1:
        middle = (good + bad) // 2
        if fits(middle):
            good = middle
        else:
            bad = middle
    return good


# Before the chords are chosen, a point in the same grid cell as the point before it is dropped: cells this
# share of the tolerance wide. It is within a cell's diagonal of a point kept, so the chords get what is left.
CELL_SHARE = 0.125


def _cell_changes(x: np.ndarray, y: np.ndarray, cell: float) -> np.ndarray:
    """Indices of the points that are in another grid cell than the point before them (the first and last too)."""
    with np.errstate(invalid="ignore", over="ignore"):
        column, row = np.floor(x / cell), np.floor(y / cell)
    changed = np.ones(len(x), dtype=bool)
    changed[1:-1] = (column[1:-1] != column[:-2]) | (row[1:-1] != row[:-2])
    return np.flatnonzero(changed)


def pixel_points(x: np.ndarray, y: np.ndarray, tolerance: float) -> np.ndarray:
    """Indices of the points of the polyline ``(x, y)`` to draw so that no dropped point is farther than
    ``tolerance`` from the drawn one (and no drawn point farther from the full one); the first and last are kept."""
    count = len(x)
    if count <= 2 or not tolerance > 0.0:
        return np.arange(count)
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    cell = CELL_SHARE * tolerance
    # Dense samples (a long run, a fine step) are mostly many to a cell: the costly part below sees few of them.
    candidates = _cell_changes(x, y, cell)
    length, turning = _turning(x[candidates], y[candidates])
    limit = 2.0 * (tolerance - cell * math.sqrt(2.0))
    kept = [0]
    while kept[-1] < len(candidates) - 1:
        kept.append(_longest_chord(length, turning, kept[-1], limit))
    return candidates[np.asarray(kept)]


def thin_to_pixels(x: np.ndarray, y: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """The polyline ``(x, y)`` with the points a drawing ``tolerance`` (half a pixel, in data units) cannot show dropped."""
    kept = pixel_points(x, y, tolerance)
    return np.asarray(x)[kept], np.asarray(y)[kept]


# A chord still open after this many samples is closed: its end is kept, so a long straight stretch
# never makes a frame look at an ever longer tail.
OPEN_CHORD_SAMPLES = 4096


class PixelTrace:
    """A growing path thinned as it grows to what the pixels can show (see :func:`pixel_points`).

    The first ``as_given`` samples are drawn as they are (cheap to paint); from then on,
    points already decided are kept and the samples since the last kept point (the open
    chord) are looked at again with each new block, so appending costs O(new samples +
    open chord) and the drawn path is always within ``tolerance`` of every sample.
    """

    def __init__(self, tolerance: float = 0.0, as_given: int = 0) -> None:
        self.tolerance = tolerance
        self.as_given = as_given
        self._kept = GrowingColumns(2)
        self._open = np.empty((2, 0))
        self._thinning = False

    def __len__(self) -> int:
        """Number of points to draw."""
        return len(self._kept) + (1 if self._open.shape[1] > 1 else 0)

    def clear(self, tolerance: float | None = None) -> None:
        """Forget every sample (and use ``tolerance`` from now on, when given)."""
        if tolerance is not None:
            self.tolerance = tolerance
        self._kept.clear()
        self._open = np.empty((2, 0))
        self._thinning = False

    def append(self, x: np.ndarray, y: np.ndarray) -> None:
        """Add a block of consecutive samples."""
        if not len(x):
            return
        if not self._thinning:
            if len(self._kept) + len(x) <= self.as_given:
                self._kept.extend(x, y)
                return
            # From here on the path is thinned, from its first sample.
            self._thinning = True
            self._open = np.vstack((self._kept.column(0), self._kept.column(1)))
            self._kept.clear()
        path = np.concatenate((self._open, np.vstack((x, y))), axis=1)
        if not len(self._kept):
            self._kept.append(path[0, 0], path[1, 0])
        kept = pixel_points(path[0], path[1], self.tolerance)
        # The last index is the open chord's end, not decided yet: a later sample may let it reach farther.
        self._kept.extend(path[0, kept[1:-1]], path[1, kept[1:-1]])
        start = int(kept[-2]) if len(kept) > 1 else 0
        if path.shape[1] - start > OPEN_CHORD_SAMPLES:
            self._kept.append(path[0, -1], path[1, -1])
            start = path.shape[1] - 1
        self._open = path[:, start:].copy()

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """The points to draw, ending with the latest sample (new arrays)."""
        x, y = self._kept.column(0), self._kept.column(1)
        if self._open.shape[1] > 1:
            return np.append(x, self._open[0, -1]), np.append(y, self._open[1, -1])
        return x.copy(), y.copy()
