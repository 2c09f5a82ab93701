"""What the δ plot's envelope costs (offscreen): a run started off its path against the same run on it, in one process.

Two figures, medians of interleaved repeats of CPU time (this thread): ``TimePlots.show_run`` of a finished 1e6-sample run
(the run in focus), and one frame of a run going (``append`` of 17 samples with the plot's
6,000-point buffer full, then the paint). Target: a frame off the path within 1.5× of one on it
and under 16.7 ms, so playback keeps 60 fps with the envelope drawn.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
os.environ.setdefault("PYQTGRAPH_QT_LIB", "PySide6")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from PySide6.QtCore import QEvent, qInstallMessageHandler  # noqa: E402
from PySide6.QtWidgets import QApplication  # noqa: E402

import core  # noqa: E402
from app.plots.plots import TimePlots  # noqa: E402
from core import SampleBlock  # noqa: E402

REPEATS = 7
FRAME_SAMPLES = 17  # 1x playback at h = 1 ms and 60 fps
FRAMES = 700  # enough to fill the 6,000-point buffer and measure it full
TARGET_FRAME_RATIO = 1.5
FRAME_BUDGET = 1 / 60


def timed(action: Callable[[], None], application: QApplication) -> float:
    """CPU seconds of ``action`` and the paint it causes: the engineers' shared cores make wall time noisy."""
    started = time.thread_time()
    action()
    application.processEvents()  # the paint
    return time.thread_time() - started


def frame_time(plots: TimePlots, run: core.RunResult, application: QApplication) -> float:
    """Median time of the last 200 frames of a run played from its start."""
    plots.begin_run(float(run.t[0]), None)
    plots.envelope.begin(run.gain)
    rows = run.columns()[: FRAMES * FRAME_SAMPLES]
    times = []
    for k in range(0, len(rows), FRAME_SAMPLES):
        block = SampleBlock.from_rows(rows[k : k + FRAME_SAMPLES].copy())
        times.append(timed(lambda block=block: plots.append(block), application))
    return statistics.median(times[-200:])


def main() -> int:
    qInstallMessageHandler(lambda *args: None)  # the offscreen platform's size-hint notes
    application = QApplication.instance() or QApplication(sys.argv)
    plots = TimePlots()
    plots.resize(900, 300)
    plots.show()
    application.processEvents()
    arm = core.Arm(1.0, 0.8)
    reference = core.Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 1000.0, 0.001)
    on_path = core.simulate(arm, reference, 1.0, 5.0, "euler")
    off_path = core.simulate(arm, reference, 1.0, 5.0, "euler", start_offset=(0.05, -0.03))
    runs = {"on the path": on_path, "off the path": off_path}
    shown: dict[str, list[float]] = {name: [] for name in runs}
    frames: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(REPEATS):  # interleaved, so both see the same machine
        for name, run in runs.items():
            shown[name].append(timed(lambda run=run: plots.show_run(run), application))
            frames[name].append(frame_time(plots, run, application))
    show_on, show_off = (statistics.median(shown[name]) for name in runs)
    frame_on, frame_off = (statistics.median(frames[name]) for name in runs)
    ratio = frame_off / frame_on
    ok = ratio <= TARGET_FRAME_RATIO and frame_off < FRAME_BUDGET
    print(f"δ envelope, CPU time, medians of {REPEATS} interleaved repeats (offscreen)")
    print(
        f"  show_run, {len(on_path):,} samples: on the path {show_on * 1e3:.1f} ms, off the path "
        f"{show_off * 1e3:.1f} ms (ratio {show_off / show_on:.2f})"
    )
    print(f"  frame while a run goes (buffer full): on the path {frame_on * 1e3:.2f} ms, off the path "
          f"{frame_off * 1e3:.2f} ms (ratio {ratio:.2f}; target <= {TARGET_FRAME_RATIO} and < 16.7 ms): "
          f"{'ok' if ok else 'MISSED'}")  # fmt: skip
    # The widget goes before the application does: left to the end of main(), the order was Python's, and the
    # process ended in a segmentation fault in 3 of 5 runs of make bench.
    plots.close()
    plots.deleteLater()
    QApplication.sendPostedEvents(None, QEvent.Type.DeferredDelete)
    return 0


if __name__ == "__main__":
    sys.exit(main())
