"""Scrubbing a 1e6-sample run in the window (offscreen): the time per frame to move the playhead and repaint.

A frame is one move of the playhead (as a slider drag or the plots' cursor would make) followed by the
event loop painting what it made dirty, so what is timed is what a user waits for: the arm, the
cursor on every time plot, the slider and the readouts redrawn. Median and 95th percentile over the frames, for
the default two plots and for all five.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
os.environ.setdefault("PYQTGRAPH_QT_LIB", "PySide6")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import PySide6  # noqa: E402,F401  (PySide6 before pyqtgraph)
from PySide6.QtCore import QSettings, qInstallMessageHandler  # noqa: E402
from PySide6.QtWidgets import QApplication  # noqa: E402

import numpy as np  # noqa: E402

import core  # noqa: E402
from app.plots.plot_panels import Panel  # noqa: E402
from app.window.gui import create_application  # noqa: E402
from app.window.main_window import MainWindow  # noqa: E402

SAMPLES = 1_000_000
FRAMES = 300
#: A frame at 60 Hz: scrubbing keeps up when the 95th percentile is under it.
TARGET_FRAME_MS = 1000 / 60


def quiet_offscreen_note(kind, context, message: str) -> None:
    if "propagateSizeHints" not in message:
        print(f"Qt: {message}", file=sys.stderr)


def long_run() -> core.RunResult:
    """The report's circle, 1e6 samples at h = 1 ms (1,000 s), Euler."""
    h = 0.001
    t = np.arange(SAMPLES) * h
    reference = core.Reference(t, 0.6 * np.cos(t), 0.6 * np.sin(t), h=h)
    return core.simulate(core.Arm(1.0, 0.8), reference, vmax=1.0, solver="euler")


def frame_times(window: MainWindow, fractions: np.ndarray) -> list[float]:
    playhead = window.model.playhead
    app = QApplication.instance()
    times = []
    for fraction in fractions:
        start = time.perf_counter()
        playhead.seek_fraction(float(fraction))
        # What the move made dirty is painted here (the canvas repaints only the changed items' bounds).
        app.processEvents()
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    qInstallMessageHandler(quiet_offscreen_note)
    create_application()
    settings = QSettings(
        os.path.join(os.environ.get("TMPDIR", "/tmp"), "twolink-bench-scrub.ini"), QSettings.Format.IniFormat
    )
    settings.clear()
    window = MainWindow(settings=settings)
    window.resize(1360, 880)
    window.show()
    QApplication.processEvents()
    built = time.perf_counter()
    result = long_run()
    built = time.perf_counter() - built
    run = window.model.runs.add(result)
    window.model.select([run.number])
    QApplication.processEvents()
    # A drag back and forth over the whole run, in uneven steps, as a hand moves.
    rng = np.random.default_rng(1)
    fractions = np.clip(np.cumsum(rng.normal(0.0, 0.02, FRAMES)) % 2.0, 0.0, 2.0)
    fractions = np.where(fractions > 1.0, 2.0 - fractions, fractions)
    rows = []
    for label, panels in (("2 plots (δ, q)", (Panel.ERROR, Panel.ANGLES)), ("all 5 plots", tuple(Panel))):
        window.time_plots.set_panels(panels)
        QApplication.processEvents()
        frame_times(window, fractions[:20])  # warm: first paints build the plots' caches
        times = frame_times(window, fractions)
        median = statistics.median(times) * 1e3
        p95 = float(np.percentile(times, 95)) * 1e3
        rows.append((label, median, p95))
    print(f"Scrubbing a run of {len(result):,} samples ({built:.1f} s to compute), {FRAMES} frames, offscreen")
    print(f"  {'plots':<16} {'median ms':>10} {'p95 ms':>8}  target p95 < {TARGET_FRAME_MS:.1f} ms")
    for label, median, p95 in rows:
        verdict = "PASS" if p95 < TARGET_FRAME_MS else "MISS"
        print(f"  {label:<16} {median:>10.2f} {p95:>8.2f}  {verdict}")
    window.model.runs.mark_exported()
    window.close()


if __name__ == "__main__":
    main()
