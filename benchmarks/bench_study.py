"""Benchmark of a study as the window runs it: the batch's pace, how soon the first points are on screen, and Cancel.

1. ``core.study.StudyRun``: 1,000 gains of the window's default Given signal (Example 1, 1,101 samples, Euler)
   against one ``core.simulate`` run, in run-steps per second, medians taking turns in one process; then the
   time of one step for a few step widths, which is what the window cannot repaint during.
2. The window (offscreen): a 1,000-run study typed in Simulation → Study…, from the click on Run study to the
   first paint of the plot with points (target under 0.3 s).
3. Cancel: a 10,000-run study, the click on the dialog's Cancel posted from another thread at a random moment
   (as a user's click arrives, mid-slice), to the study's end (target under 0.2 s); with the panel's
   resolved-rate law, and with damped least squares, whose runs go one by one.
"""

from __future__ import annotations

import os
import random
import statistics
import sys
import tempfile
import threading
import time
from dataclasses import replace
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
os.environ.setdefault("PYQTGRAPH_QT_LIB", "PySide6")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from PySide6.QtCore import (  # noqa: E402
    QEvent,
    QEventLoop,
    QObject,
    QPointF,
    QSettings,
    Qt,
    QTimer,
    qInstallMessageHandler,
)
from PySide6.QtGui import QMouseEvent  # noqa: E402
from PySide6.QtWidgets import QApplication  # noqa: E402

from app.model import session_mapping  # noqa: E402
from app.model.studies import StepSizer  # noqa: E402
from app.window.gui import create_application  # noqa: E402
from app.window.main_window import MainWindow  # noqa: E402
from core import DampedLeastSquares, simulate  # noqa: E402
from core.session import RunRecord  # noqa: E402
from core.study import Study, StudyRun, linear_values  # noqa: E402

RUNS = 1000
TURNS = 5
WIDTHS = (45, 90, 180, 360, 1000)
TARGET_FIRST_POINTS = 0.3
TARGET_CANCEL = 0.2
CANCELS = 8


def verdict(ok: bool) -> str:
    return "PASS" if ok else "MISS"


def timed_study(study: Study, width: int) -> float:
    """Seconds for every run of ``study`` in steps of ``width`` runs."""
    run = StudyRun(study)
    started = time.perf_counter()
    while not run.step(width):
        pass
    return time.perf_counter() - started


def measure_core() -> None:
    base = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, l1=1, l2=0.8, vmax=1, h=0.001, solver="euler")
    study = Study(base, "gain", linear_values(1, 100, RUNS))
    record = study.record(0)
    samples = StudyRun(study).samples_per_run()
    width = StepSizer(samples).most
    study_times, single_times = [], []
    for _ in range(TURNS):
        started = time.perf_counter()
        simulate(record.parameters.arm(), record.reference(), 1.0, 1.0, "euler")
        single_times.append(time.perf_counter() - started)
        study_times.append(timed_study(study, width))
    study_time, single_time = statistics.median(study_times), statistics.median(single_times)
    batch_rate, single_rate = RUNS * (samples - 1) / study_time, (samples - 1) / single_time
    print(f"study: {RUNS:,} runs x {samples:,} samples, Euler, {width} runs a step (the widest the window takes)")
    print(f"  study     {study_time * 1e3:8.1f} ms  {batch_rate / 1e6:6.2f} M run-steps/s")
    print(f"  simulate  {single_time * 1e3:8.2f} ms  {single_rate / 1e6:6.2f} M run-steps/s (one run)")
    print(f"  ratio     {batch_rate / single_rate:8.1f}x")
    for each in WIDTHS:
        total = statistics.median(timed_study(study, each) for _ in range(3))
        print(
            f"  {each:5d} runs a step: {total * 1e3:7.1f} ms for {RUNS:,} runs, {total / (RUNS / each) * 1e3:6.1f} ms a step"
        )


class FirstPointsPaint(QObject):
    """The time of the first paint of the study plot's viewport once it holds points."""

    def __init__(self, plot) -> None:
        super().__init__()
        self.plot = plot
        self.painted_at: float | None = None
        plot.viewport().installEventFilter(self)

    def eventFilter(self, watched, event) -> bool:
        if event.type() == QEvent.Type.Paint and self.painted_at is None:
            record = self.plot.record
            if record is not None and record.summaries:
                self.painted_at = time.perf_counter()
        return False


def new_window(folder: str) -> MainWindow:
    settings = QSettings(os.path.join(folder, f"bench-{time.monotonic_ns()}.ini"), QSettings.Format.IniFormat)
    window = MainWindow(settings=settings)
    window.resize(1360, 880)
    window.show()
    for _ in range(5):
        QApplication.processEvents()
    return window


def study_dialog(window: MainWindow, count: int):
    dialog = window.studies.open_dialog()
    for _ in range(5):
        QApplication.processEvents()
    dialog.from_edit.setText("1")
    dialog.to_edit.setText("100")
    dialog.count_edit.setText(str(count))
    dialog.list_edit.setText("")
    return dialog


def click(widget) -> None:
    """A real left click on ``widget``'s middle, sent at once."""
    centre = QPointF(widget.rect().center())
    for kind in (QEvent.Type.MouseButtonPress, QEvent.Type.MouseButtonRelease):
        event = QMouseEvent(kind, centre, centre, Qt.MouseButton.LeftButton, Qt.MouseButton.LeftButton,
                            Qt.KeyboardModifier.NoModifier)  # fmt: skip
        QApplication.sendEvent(widget, event)


def post_click(widget, posted: list[float]) -> None:
    """The click posted from another thread (as the windowing system delivers one), its time noted."""
    centre = QPointF(widget.rect().center())
    posted.append(time.perf_counter())
    for kind in (QEvent.Type.MouseButtonPress, QEvent.Type.MouseButtonRelease):
        QApplication.postEvent(
            widget,
            QMouseEvent(
                kind,
                centre,
                centre,
                Qt.MouseButton.LeftButton,
                Qt.MouseButton.LeftButton,
                Qt.KeyboardModifier.NoModifier,
            ),  # fmt: skip
        )


def wait_until(condition, seconds: float) -> None:
    """Run the event loop, as app.exec() does (sleeping between events), until ``condition`` or ``seconds``."""
    ends = time.perf_counter() + seconds
    loop = QEventLoop()
    while not condition() and time.perf_counter() < ends:
        QTimer.singleShot(5, loop.quit)
        loop.exec()


def first_points(folder: str) -> tuple[float, float, Study]:
    """Seconds from the click on Run study to the first paint of the plot with points, and to the end of the study."""
    window = new_window(folder)
    dialog = study_dialog(window, RUNS)
    probe = FirstPointsPaint(dialog.plot)
    started = time.perf_counter()
    click(dialog.run_button)
    study = window.studies.work.run.study
    wait_until(lambda: probe.painted_at is not None, 10.0)
    wait_until(lambda: window.studies.work is None, 60.0)
    ended = time.perf_counter()
    window.close()
    return (probe.painted_at or float("inf")) - started, ended - started, study


def cancel_time(folder: str, rng: random.Random) -> float:
    """Seconds from a click on Cancel, posted at a random moment of a 10,000-run study, to the study's end."""
    window = new_window(folder)
    dialog = study_dialog(window, 10_000)
    click(dialog.run_button)
    ended: list[float] = []
    window.studies.work.ended.connect(lambda *_: ended.append(time.perf_counter()))
    posted: list[float] = []
    timer = threading.Timer(0.2 + rng.random() * 0.4, post_click, (dialog.cancel_button, posted))
    timer.start()
    wait_until(lambda: bool(ended), 30.0)
    timer.join()
    window.close()
    return ended[0] - posted[0] if ended and posted else float("inf")


def with_damped_least_squares() -> None:
    """The panel's runs with damped least squares (as the panel's law choice makes them): a study's runs go one by one."""
    made = session_mapping.given_record

    def given_record(*arguments):
        record = made(*arguments)
        return replace(record, parameters=replace(record.parameters, law=DampedLeastSquares(0.05)))

    session_mapping.given_record = given_record  # type: ignore[assignment]


def main() -> None:
    qInstallMessageHandler(lambda kind, context, message: None)  # the offscreen platform's notes
    application = create_application()
    measure_core()
    rng = random.Random(19)
    with tempfile.TemporaryDirectory() as folder:
        measured = [first_points(folder) for _ in range(5)]
        first = statistics.median(seconds for seconds, _, _ in measured)
        whole = statistics.median(seconds for _, seconds, _ in measured)
        alone = statistics.median(timed_study(measured[0][2], StepSizer(1_101).most) for _ in range(3))
        print(
            f"window: a {RUNS:,}-run study (Example 1, RK4), Run study to its first points on screen: "
            f"{first * 1e3:6.1f} ms (median of 5; target < {TARGET_FIRST_POINTS * 1e3:.0f} ms) "
            f"{verdict(first < TARGET_FIRST_POINTS)}"
        )
        print(
            f"window: the whole study {whole * 1e3:7.1f} ms; core.study alone, in its widest steps, "
            f"{alone * 1e3:7.1f} ms"
        )
        for law in ("resolved rate", "damped least squares"):
            if law == "damped least squares":
                with_damped_least_squares()
            times = [cancel_time(folder, rng) for _ in range(CANCELS)]
            print(
                f"window: Cancel of a 10,000-run study ({law}), click to end: median {statistics.median(times) * 1e3:6.1f}"
                f" ms, worst {max(times) * 1e3:6.1f} ms of {CANCELS} (target < {TARGET_CANCEL * 1e3:.0f} ms) "
                f"{verdict(max(times) < TARGET_CANCEL)}"
            )
    application.processEvents()


if __name__ == "__main__":
    main()
