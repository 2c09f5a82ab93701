"""What showing the law's terms costs a frame (offscreen): 1x playback of the report's benchmark, the overlay on and off.

Each frame is the tick of the frame loop (the samples since the last frame drawn, the terms
computed and set) and the paint it asks for (the canvas and the time plots, the regions that
changed), timed together as the main thread's CPU time (the machine is shared: wall time would
count the waits for a core too), on a clock the benchmark drives, so the frames are the same ones
with and without the overlay. Windows with the overlay on and off
alternate in the same process; the medians and 95th percentiles of all their frames are compared.
"""

from __future__ import annotations

import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
os.environ.setdefault("PYQTGRAPH_QT_LIB", "PySide6")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import PySide6  # noqa: E402  (PySide6 before pyqtgraph)
from PySide6.QtCore import QSettings, qInstallMessageHandler  # noqa: E402
from PySide6.QtWidgets import QApplication  # noqa: E402

import pyqtgraph as pg  # noqa: E402

from app.window.gui import create_application  # noqa: E402
from app.window.main_window import MainWindow  # noqa: E402
from core import Arm, Simulator  # noqa: E402
from core.law_terms import latest_law_terms  # noqa: E402

FRAME = 1 / 60
FRAMES = 240  # 4 s of the 6 s benchmark
ROUNDS = 3
# The overlay may add at most this to the median frame: 15% of a 60 Hz frame's 16.7 ms.
TARGET_ADDED_SECONDS = 0.0025


def quiet_offscreen_note(kind, context, message: str) -> None:
    if "propagateSizeHints" not in message:
        sys.stderr.write(message + "\n")


class DrivenClock:
    now = 1000.0

    def __call__(self) -> float:
        return self.now


def choose(combo, data) -> None:
    combo.setCurrentIndex(combo.findData(data))


def frame_times(folder: str, law_shown: bool) -> list[float]:
    """Seconds of each frame (tick and the paint it asks for) of 1x playback, with the law's terms shown or not."""
    clock = DrivenClock()
    settings = QSettings(os.path.join(folder, f"bench-{time.monotonic_ns()}.ini"), QSettings.Format.IniFormat)
    window = MainWindow(settings=settings, clock=clock)
    window.resize(1360, 880)
    window.show()
    for _ in range(5):
        QApplication.processEvents()
    controls = window.controls
    choose(controls.preset_combo, "benchmark")
    choose(controls.plot_mode_combo, "PLOT_WITH_LINKS")
    choose(controls.speed_combo, 1.0)
    if window.commands.show_law.isChecked() != law_shown:
        window.commands.show_law.trigger()
    window.commands.run.trigger()
    times = []
    for _ in range(FRAMES):
        clock.now += FRAME
        started = time.thread_time()
        window.runner.tick()
        QApplication.processEvents()  # the paint the tick asked for (only the region that changed)
        times.append(time.thread_time() - started)
    assert window.canvas.law_overlay.feed_forward.isVisible() == law_shown
    window.commands.stop.trigger()
    window.model.runs.mark_exported()
    window.close()
    window.deleteLater()
    QApplication.processEvents()
    return times


def terms_alone() -> float:
    """CPU seconds for one :func:`latest_law_terms` of a running offline run (median of 2,000)."""
    from core import Reference

    reference = Reference.from_expression("0.7*cos(10*t)", "0.7*sin(10*t) + 0.01", 0.0, 6.0, 0.001)
    simulator = Simulator(Arm(1.0, 0.8), reference, vmax=100.0)
    simulator.advance(3000)
    times = []
    for _ in range(2000):
        started = time.thread_time()
        latest_law_terms(simulator)
        times.append(time.thread_time() - started)
    return statistics.median(times)


def p95(values: list[float]) -> float:
    return sorted(values)[math.ceil(0.95 * len(values)) - 1]


def main() -> int:
    qInstallMessageHandler(quiet_offscreen_note)
    create_application()
    print(f"the law's terms on the canvas — offscreen, PySide6 {PySide6.__version__}, pyqtgraph {pg.__version__}")
    off: list[float] = []
    on: list[float] = []
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(ROUNDS):  # interleaved: the machine's load falls on both alike
            off += frame_times(folder, law_shown=False)
            on += frame_times(folder, law_shown=True)
    ratio = statistics.median(on) / statistics.median(off)
    added = statistics.median(on) - statistics.median(off)
    print(
        f"  1x playback of the report's benchmark, {ROUNDS} x {FRAMES} frames each, tick + paint, CPU time: "
        f"overlay off median {statistics.median(off) * 1e3:.2f} ms (p95 {p95(off) * 1e3:.2f}), "
        f"on median {statistics.median(on) * 1e3:.2f} ms (p95 {p95(on) * 1e3:.2f})"
    )
    print(
        f"  the overlay adds {added * 1e3:.2f} ms to the median frame, ratio {ratio:.3f} "
        f"(target <= {TARGET_ADDED_SECONDS * 1e3:g} ms)  {'ok' if added <= TARGET_ADDED_SECONDS else 'MISSED'}"
    )
    print(f"  latest_law_terms alone: {terms_alone() * 1e6:.1f} µs (median of 2,000)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
