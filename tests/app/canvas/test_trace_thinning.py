"""Long traces and references are drawn thinned to the pixels: never more than half a pixel from the full curve."""

from __future__ import annotations

import numpy as np
import pytest

from app.canvas.canvas import DRAWN_AS_GIVEN_POINTS
from app.canvas.decimation import OPEN_CHORD_SAMPLES, PixelTrace, pixel_points, thin_to_pixels
from tests.app.helpers import DrivenClock, choose, pixel_size


def matched(full: np.ndarray, drawn: np.ndarray) -> list[int]:
    """The index in ``full`` of each point of ``drawn``, in order (a thinned curve keeps points of the full one)."""
    indices, position = [], 0
    rows = [tuple(row) for row in full]
    for point in map(tuple, drawn):
        while rows[position] != point:
            position += 1
        indices.append(position)
    if rows[-1] == tuple(drawn[-1]):
        indices[-1] = len(full) - 1  # a point repeated at the end: the drawn one is the last
    return indices


def to_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point to the segment from ``a`` to ``b``."""
    ab = b - a
    along = np.clip(((points - a) @ ab) / max(float(ab @ ab), 1e-300), 0.0, 1.0)
    return np.hypot(*(points - (a + along[:, None] * ab)).T)


def to_segments(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point (n, 2) to each segment from ``a[k]`` to ``b[k]`` (k, 2): shape (k, n)."""
    ab = (b - a)[:, None, :]
    from_a = points[None, :, :] - a[:, None, :]
    along = np.clip((from_a * ab).sum(axis=2) / np.maximum((ab * ab).sum(axis=2), 1e-300), 0.0, 1.0)
    return np.hypot(*np.moveaxis(points[None, :, :] - (a[:, None, :] + along[:, :, None] * ab), 2, 0))


def assert_within(full: np.ndarray, drawn: np.ndarray, tolerance: float, scale=lambda p: p) -> None:
    """Every point of the full curve near the drawn one, and every point of the drawn one near the full one.

    Checked chord by chord: the full curve between two drawn points against the segment joining them
    (``scale`` maps data to the units of ``tolerance``, e.g. viewport pixels).
    """
    indices = matched(full, drawn)
    assert indices[0] == 0 and indices[-1] == len(full) - 1
    full, share = scale(full), np.linspace(0.0, 1.0, 9)[:, None]
    worst = 0.0
    for first, last in zip(indices[:-1], indices[1:], strict=True):
        a, b, stretch = full[first], full[last], full[first : last + 1]
        worst = max(worst, float(to_segment(stretch, a, b).max()))
        if len(stretch) > 2:
            on_chord = a + share * (b - a)
            gaps = to_segments(on_chord, stretch[:-1], stretch[1:])  # each point on the chord to each segment
            worst = max(worst, float(np.min(gaps, axis=0).max()))
    assert worst <= tolerance * (1 + 1e-9)


def paths() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(11)
    t = np.linspace(0.0, 6.0, 6001)
    walk = np.cumsum(rng.normal(0.0, 0.01, (4000, 2)), axis=0)
    zigzag = np.column_stack((np.linspace(0.0, 1.0, 3000), 0.05 * np.sign(np.sin(np.linspace(0.0, 40.0, 3000)))))
    back_and_forth = np.column_stack(
        (np.concatenate((np.linspace(0, 1, 1500), np.linspace(1, 0.2, 1500))), 0 * t[:3000])
    )
    resting = np.repeat(np.column_stack((np.cos(t[::10]), np.sin(t[::10]))), 5, axis=0)  # every point five times
    return {
        "loops": np.column_stack((0.7 * np.cos(10 * t), 0.7 * np.sin(10 * t) + 0.01)),
        "random walk": walk,
        "zigzag": zigzag,
        "back and forth": back_and_forth,
        "resting": resting,
        "spiral": np.column_stack((t / 6 * np.cos(20 * t), t / 6 * np.sin(20 * t))),
    }


@pytest.mark.parametrize("name", list(paths()))
@pytest.mark.parametrize("tolerance", [0.0005, 0.003])
def test_a_thinned_curve_stays_within_tolerance_of_the_full_one(name, tolerance):
    full = paths()[name]
    x, y = thin_to_pixels(full[:, 0], full[:, 1], tolerance)
    drawn = np.column_stack((x, y))
    assert_within(full, drawn, tolerance)
    assert (drawn[0] == full[0]).all() and (drawn[-1] == full[-1]).all()


def test_thinning_drops_what_the_pixels_cannot_show():
    full = paths()["loops"]  # ten loops of a 0.7 m circle
    kept = pixel_points(full[:, 0], full[:, 1], 0.5 * 0.005)  # half a 5 mm pixel
    assert len(kept) < len(full) / 5
    straight = np.linspace(0.0, 1.0, 50_000)
    assert len(pixel_points(straight, 2 * straight, 1e-3)) == 2
    assert list(pixel_points(straight, straight, 0.0)) == list(range(50_000))  # no tolerance: nothing dropped


@pytest.mark.parametrize("name", list(paths()))
def test_a_trace_thinned_as_it_grows_stays_within_the_tolerance(name):
    full = paths()[name]
    rng = np.random.default_rng(3)
    trace = PixelTrace(0.002, as_given=500)
    start = 0
    while start < len(full):
        stop = start + int(rng.integers(1, 400))
        trace.append(full[start:stop, 0], full[start:stop, 1])
        start = stop
        x, y = trace.points()
        assert (x[-1], y[-1]) == (full[min(stop, len(full)) - 1, 0], full[min(stop, len(full)) - 1, 1])
        if stop <= 500:
            np.testing.assert_array_equal(x, full[:stop, 0])  # short: drawn as given
    assert_within(full, np.column_stack(trace.points()), 0.002)
    trace.clear()
    assert len(trace) == 0 and len(trace.points()[0]) == 0


def test_a_long_straight_stretch_keeps_its_open_chord_short():
    trace = PixelTrace(0.001)
    line = np.linspace(0.0, 1.0, 10 * OPEN_CHORD_SAMPLES)
    for start in range(0, len(line), 1000):
        trace.append(line[start : start + 1000], 0.5 * line[start : start + 1000])
        assert trace._open.shape[1] <= OPEN_CHORD_SAMPLES + 1000
    assert_within(np.column_stack((line, 0.5 * line)), np.column_stack(trace.points()), 0.001)


def in_pixels(canvas):
    """Maps data points (n, 2) to viewport pixels, as the canvas draws them."""
    origin = canvas.viewport_point(0.0, 0.0)
    scale = 1.0 / pixel_size(canvas)
    return lambda points: np.column_stack((origin.x() + points[:, 0] * scale, origin.y() - points[:, 1] * scale))


def columns(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.column_stack((x, y))


def test_playback_draws_a_thinned_trace_within_one_pixel(make_window, qtbot):
    """And so does the finished run; the signal waiting for Run is drawn thinned too."""
    clock = DrivenClock()
    window = make_window(clock)
    choose(window.controls.preset_combo, "benchmark")
    window.controls.h_spin.setValue(0.0001)  # 60,001 samples over 6 s
    choose(window.controls.speed_combo, 1.0)
    window.commands.run.trigger()
    job = window.runner.job
    for _ in range(150):  # 2.5 seconds at 1x
        clock.advance(1 / 60)
        window.runner.tick()
    played = job.simulator.result()
    assert len(played) > 2 * DRAWN_AS_GIVEN_POINTS
    canvas = window.canvas
    x, y = canvas.trace.getData()
    assert len(x) < len(played) / 10
    assert (x[-1], y[-1]) == (played.x[-1], played.y[-1])  # the trace reaches the arm's tip
    assert_within(columns(played.x, played.y), columns(x, y), 1.0, in_pixels(canvas))
    # The signal waiting for Run (60,001 points) is drawn thinned too, under the trace.
    pending_x, pending_y = canvas.pending_references.getData()
    assert len(pending_x) < 60_001 / 10
    reference = window.model.given_reference
    assert_within(columns(reference.x, reference.y), columns(pending_x, pending_y), 1.0, in_pixels(canvas))
    thinned = canvas._references_drawn.made
    with qtbot.waitSignal(window.runner.run_ended):
        clock.advance(10.0)
        window.runner.tick()
    result = window.model.runs[0].result
    x, y = canvas.trace.getData()  # the finished run, selected
    assert len(x) < len(result) / 10
    assert_within(columns(result.x, result.y), columns(x, y), 1.0, in_pixels(canvas))
    reference_x, reference_y = canvas.run_references.getData()
    assert len(reference_x) < len(result) / 10
    # The finished run's reference is the preview's, thinned once: drawn the same, not thinned again.
    np.testing.assert_array_equal(reference_x, pending_x)
    assert canvas._references_drawn.made == thinned


def test_short_runs_are_drawn_from_every_sample(make_window, qtbot):
    window = make_window(DrivenClock())
    choose(window.controls.speed_combo, float("inf"))
    with qtbot.waitSignal(window.runner.run_ended):
        window.commands.run.trigger()
        while window.runner.is_running:
            window.runner.tick()
    result = window.model.runs[0].result
    assert len(result) <= DRAWN_AS_GIVEN_POINTS
    np.testing.assert_array_equal(window.canvas.trace.getData()[0], result.x)
