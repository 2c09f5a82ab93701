"""GUI speed on the report's benchmark (offscreen): frame times at 1x, a long run computed in the window against
core.simulate, as-fast-as-possible time, live follow and its lag, launch time; printed as a table at the end."""

from __future__ import annotations

import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
os.environ.setdefault("PYQTGRAPH_QT_LIB", "PySide6")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import PySide6  # noqa: E402  (PySide6 before pyqtgraph)
from PySide6.QtCore import QEvent, QEventLoop, QObject, QPointF, QSettings, Qt, qInstallMessageHandler  # noqa: E402
from PySide6.QtGui import QMouseEvent  # noqa: E402
from PySide6.QtWidgets import QApplication  # noqa: E402

import pyqtgraph as pg  # noqa: E402

import app.model.parameters  # noqa: E402
import core  # noqa: E402
from app.window.gui import create_application  # noqa: E402
from app.window.main_window import MainWindow  # noqa: E402

FRAME = 1 / 60
TARGET_FPS = 55.0
TARGET_FAST_SECONDS = 1.0
ORIGINAL_FAST_SECONDS = 10.93
TARGET_REAL_TIME_FACTOR = 1.0
TARGET_LAUNCH_SECONDS = 2.0
LIVE_SECONDS = 2.0
# The long run: the report's benchmark signal sampled 1,000,001 times (h = 1e-5 s over 10 s).
LONG_TMAX = 10.0
LONG_H = 1e-5
TARGET_FRAME_MS = 1000.0 / TARGET_FPS
TARGET_WINDOW_RATIO = 1.2
WINDOW_REPEATS = 5


def quiet_offscreen_note(kind, context, message: str) -> None:
    """Forward Qt's messages to stderr, except the offscreen platform's note that it cannot resize to size hints."""
    if "propagateSizeHints" not in message:
        print(f"Qt: {message}", file=sys.stderr)


def verdict(ok: bool) -> str:
    return "PASS" if ok else "MISS"


class PaintCounter(QObject):
    """Counts paints of a widget and calls back at each one."""

    def __init__(self, widget, on_paint=None) -> None:
        super().__init__()
        self.count = 0
        self._on_paint = on_paint
        widget.installEventFilter(self)

    def eventFilter(self, watched, event) -> bool:
        if event.type() == QEvent.Type.Paint:
            self.count += 1
            if self._on_paint is not None:
                self._on_paint()
        return False


def new_window(folder: str, clock=time.perf_counter, compute_in_thread: bool | None = None) -> MainWindow:
    settings = QSettings(os.path.join(folder, f"bench-{time.monotonic_ns()}.ini"), QSettings.Format.IniFormat)
    window = MainWindow(settings=settings, clock=clock, compute_in_thread=compute_in_thread)
    window.resize(1360, 880)
    window.show()
    for _ in range(5):
        QApplication.processEvents()
    return window


def close(window: MainWindow) -> None:
    window.model.runs.mark_exported()
    window.close()
    window.deleteLater()
    QApplication.processEvents()


def choose(combo, data) -> None:
    combo.setCurrentIndex(combo.findData(data))


def setup_benchmark(window: MainWindow, speed: float) -> None:
    controls = window.controls
    choose(controls.mode_combo, "OFFLINE_GIVEN")
    choose(controls.preset_combo, "benchmark")
    choose(controls.plot_mode_combo, "PLOT_WITH_LINKS")
    choose(controls.solver_combo, "rk4")
    choose(controls.speed_combo, speed)


def wait_for_end(window: MainWindow, timeout: float) -> None:
    deadline = time.perf_counter() + timeout
    while window.runner.is_running and time.perf_counter() < deadline:
        QApplication.processEvents()
        time.sleep(0.0005)


def playback_at_1x(folder: str) -> tuple[float, float, int]:
    """Frames per second painted while the benchmark plays at 1x, and the worst lag behind wall time at a paint."""
    window = new_window(folder)
    setup_benchmark(window, 1.0)
    state = {"start": math.nan, "lag": 0.0}

    def on_paint() -> None:
        job = window.runner.job
        if job is not None and not math.isnan(state["start"]):
            wall = time.perf_counter() - state["start"]
            state["lag"] = max(state["lag"], wall - (job.simulated_time - job.simulator.reference.tmin))

    counter = PaintCounter(window.canvas.viewport(), on_paint)
    plots_counter = PaintCounter(window.time_plots.viewport())
    window.commands.run.trigger()
    state["start"] = window.runner.started_at
    counter.count = plots_counter.count = 0
    started = time.perf_counter()
    wait_for_end(window, 30.0)
    elapsed = time.perf_counter() - started
    samples = len(window.model.runs[0].result)
    fps = min(counter.count, plots_counter.count) / elapsed
    close(window)
    return fps, state["lag"], samples


def as_fast_as_possible(folder: str) -> float:
    """Wall seconds from Run to the end of the benchmark, links drawn."""
    window = new_window(folder)
    setup_benchmark(window, math.inf)
    started = time.perf_counter()
    window.commands.run.trigger()
    wait_for_end(window, 60.0)
    elapsed = time.perf_counter() - started
    assert window.model.runs[0].result.ok
    close(window)
    return elapsed


def percentile(values: list[float], share: float) -> float:
    """The ``share`` quantile (0..1) of ``values``, interpolated."""
    ordered = sorted(values)
    position = share * (len(ordered) - 1)
    low = int(math.floor(position))
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (ordered[high] - ordered[low]) * (position - low)


class DrivenClock:
    """A clock the benchmark moves by one display frame per frame: the frame loop runs unthrottled."""

    now = 0.0

    def __call__(self) -> float:
        return self.now


def setup_long_run(window: MainWindow, plot_mode: str) -> None:
    """The report's benchmark signal with 1,000,001 samples, built afresh (no reference cached from an earlier window)."""
    app.model.parameters.GIVEN_SIGNALS.forget()
    app.model.parameters.GIVEN_CHECKS.forget()
    controls = window.controls
    choose(controls.mode_combo, "OFFLINE_GIVEN")
    choose(controls.preset_combo, "benchmark")
    choose(controls.plot_mode_combo, plot_mode)
    choose(controls.solver_combo, "rk4")
    choose(controls.speed_combo, 1.0)
    controls.tmin_spin.setValue(0.0)
    controls.tmax_spin.setValue(LONG_TMAX)
    controls.h_spin.setValue(LONG_H)
    for _ in range(3):
        QApplication.processEvents()


def long_playback_frame_times(folder: str) -> tuple[list[float], int, int, tuple[float, float]]:
    """Work per frame (ms: the tick that hands the samples on, then the repaint) while the 1e6-sample run plays at 1x.

    The clock moves 1/60 s per frame and frames run back to back, so the figure is the work
    a frame costs (computing its 1,667 samples, drawing, painting), not the 16 ms timer. Returns the
    frame times, the samples, the trace's points and :func:`trace_paint_times`.
    """
    clock = DrivenClock()
    window = new_window(folder, clock, compute_in_thread=True)
    setup_long_run(window, "PLOT_WITH_LINKS")
    window.commands.run.trigger()
    window.runner.timer.stop()  # this loop is the frame loop
    times = []
    while window.runner.is_running:
        clock.now += FRAME
        started = time.perf_counter()
        window.runner.tick()
        QApplication.processEvents()  # the repaint the tick asked for
        times.append((time.perf_counter() - started) * 1e3)
    points = len(window.canvas.trace.getData()[0])
    samples = len(window.model.runs[0].result)
    trace_paints = trace_paint_times(window)
    close(window)
    return times, samples, points, trace_paints


def trace_paint_times(window: MainWindow, repeats: int = 15) -> tuple[float, float]:
    """Median ms of a canvas repaint with the finished run's trace as drawn now and as drawn before issue 11
    (every n-th sample, 30,000 points), alternating on the same canvas."""
    canvas = window.canvas
    result = window.model.runs[0].result
    thinned = canvas.trace.getData()
    stride = int(math.ceil(len(result) / 30_000))
    strided = (result.x[::stride], result.y[::stride])
    times: dict[str, list[float]] = {"thinned": [], "strided": []}
    for _ in range(repeats):
        for name, data in (("thinned", thinned), ("strided", strided)):
            canvas.trace.setData(*data)
            QApplication.processEvents()
            started = time.perf_counter()
            canvas.viewport().repaint()
            times[name].append((time.perf_counter() - started) * 1e3)
    canvas.trace.setData(*thinned)
    return statistics.median(times["thinned"]), statistics.median(times["strided"])


def no_plot_in_window(folder: str) -> float:
    """Wall seconds from Run to the end of the 1e6-sample run in No-plot mode, the event loop waiting as in the app."""
    window = new_window(folder)
    setup_long_run(window, "NO_PLOT")
    loop = QEventLoop()
    window.runner.run_ended.connect(lambda *_: loop.quit())
    started = time.perf_counter()
    window.commands.run.trigger()
    if window.runner.is_running:
        loop.exec()
    elapsed = time.perf_counter() - started
    result = window.model.runs[0].result
    assert result.ok and len(result) == 1_000_001, result.message
    close(window)
    return elapsed


def simulate_alone() -> float:
    """Wall seconds of core.simulate on the same run, from a fresh reference (its lists not yet made)."""
    reference = core.Reference.from_expression("0.7*cos(10*t)", "0.7*sin(10*t) + 0.01", 0.0, LONG_TMAX, LONG_H)
    started = time.perf_counter()
    result = core.simulate(core.Arm(1.0, 0.8), reference, vmax=100.0, solver="rk4")
    elapsed = time.perf_counter() - started
    assert result.ok and len(result) == 1_000_001
    return elapsed


def send_mouse(window: MainWindow, kind: QEvent.Type, x: float, y: float) -> None:
    canvas = window.canvas
    point = canvas.viewport_point(x, y)
    held = kind != QEvent.Type.MouseButtonRelease
    button = Qt.MouseButton.NoButton if kind == QEvent.Type.MouseMove else Qt.MouseButton.LeftButton
    event = QMouseEvent(
        kind,
        QPointF(point),
        QPointF(canvas.viewport().mapToGlobal(point)),
        button,
        Qt.MouseButton.LeftButton if held else Qt.MouseButton.NoButton,
        Qt.KeyboardModifier.NoModifier,
    )
    QApplication.sendEvent(canvas.viewport(), event)


def cursor_path(t: float) -> tuple[float, float]:
    """A circle of radius 0.3 m around (1.0, 0.2) at 1 rad/s: 0.3 m/s, under vmax = 1 m/s."""
    return 1.0 + 0.3 * math.cos(t), 0.2 + 0.3 * math.sin(t)


def setup_live(window: MainWindow, solver: str) -> None:
    controls = window.controls
    choose(controls.mode_combo, "ONLINE")
    choose(controls.plot_mode_combo, "PLOT_WITH_LINKS")
    choose(controls.solver_combo, solver)
    controls.vmax_spin.setValue(1.0)
    controls.h_spin.setValue(1e-5)


def live_real_time_factor(folder: str, solver: str) -> tuple[float, int]:
    """Simulated seconds per wall second of the whole frame (push, step, draw, paint), the loop unthrottled."""

    class Clock:
        now = 0.0

        def __call__(self) -> float:
            return self.now

    clock = Clock()
    window = new_window(folder, clock)
    setup_live(window, solver)
    send_mouse(window, QEvent.Type.MouseButtonPress, *cursor_path(0.0))
    frames = int(round(LIVE_SECONDS / FRAME))
    started = time.perf_counter()
    for k in range(1, frames + 1):
        # Two mouse events per frame, as a mouse reporting at about 120 Hz would give.
        clock.now = (k - 0.5) * FRAME
        send_mouse(window, QEvent.Type.MouseMove, *cursor_path(clock.now))
        clock.now = k * FRAME
        send_mouse(window, QEvent.Type.MouseMove, *cursor_path(clock.now))
        window.runner.tick()
        QApplication.processEvents()  # the repaint the tick asked for
    send_mouse(window, QEvent.Type.MouseButtonRelease, *cursor_path(clock.now))
    elapsed = time.perf_counter() - started
    result = window.model.runs[0].result
    close(window)
    return result.duration / elapsed, len(result)


def live_in_real_time(folder: str, solver: str) -> tuple[float, float, float, float]:
    """On the real clock with the QTimer: the arm's time behind the cursor's at a frame's end (median, 95th
    percentile, worst), and the run's samples per simulated second."""
    window = new_window(folder)
    setup_live(window, solver)
    started = time.perf_counter()
    send_mouse(window, QEvent.Type.MouseButtonPress, *cursor_path(0.0))
    job = window.runner.job
    next_move = started
    while (now := time.perf_counter()) - started < LIVE_SECONDS:
        if now >= next_move:
            send_mouse(window, QEvent.Type.MouseMove, *cursor_path(now - started))
            next_move += 1 / 120
        QApplication.processEvents()
        time.sleep(0.0005)
    send_mouse(window, QEvent.Type.MouseButtonRelease, *cursor_path(time.perf_counter() - started))
    wait_for_end(window, 60.0)
    result = window.model.runs[0].result
    close(window)
    lags = job.lags
    return statistics.median(lags), percentile(lags, 0.95), job.max_lag, len(result) / max(result.duration, 1e-9)


LAUNCH_PROBE = r"""
import os, sys, tempfile, time
from PySide6.QtCore import QEvent, QObject, QSettings, QTimer
from app.window.gui import create_application
from app.window.main_window import MainWindow
application = create_application()
settings = QSettings(os.path.join(tempfile.mkdtemp(), "launch.ini"), QSettings.Format.IniFormat)
window = MainWindow(settings=settings)

class FirstPaint(QObject):
    def eventFilter(self, watched, event):
        if event.type() == QEvent.Type.Paint:
            print(repr(time.time()), flush=True)
            QTimer.singleShot(0, application.quit)
            watched.removeEventFilter(self)
        return False

probe = FirstPaint()
window.canvas.viewport().installEventFilter(probe)
window.show()
application.exec()
"""


def launch_to_first_paint() -> float:
    """Seconds from starting a new Python process to the canvas's first paint (median of 3)."""
    root = Path(__file__).resolve().parent.parent
    environment = dict(os.environ, QT_QPA_PLATFORM="offscreen", PYTHONPATH=str(root))
    times = []
    for _ in range(3):
        started = time.time()
        output = subprocess.run(
            [sys.executable, "-c", LAUNCH_PROBE],
            capture_output=True,
            text=True,
            env=environment,
            cwd=root,
            timeout=60,
            check=True,
        ).stdout
        times.append(float(output.strip().splitlines()[-1]) - started)
    return statistics.median(times)


class Table:
    """Rows of (measure, value, target, verdict), printed aligned at the end; each row is also printed as it comes."""

    def __init__(self) -> None:
        self.rows: list[tuple[str, str, str, str]] = []

    def add(self, measure: str, value: str, target: str = "", ok: bool | None = None) -> None:
        row = (measure, value, target, "" if ok is None else verdict(ok))
        self.rows.append(row)
        print(f"  {measure}: {value} {row[2]} {row[3]}".rstrip(), flush=True)

    def print(self) -> None:
        widths = [max(len(row[i]) for row in [("measure", "value", "target", ""), *self.rows]) for i in range(4)]
        header = ("measure", "value", "target", "")
        for row in (header, tuple("-" * w for w in widths), *self.rows):
            print("  ".join(cell.ljust(width) for cell, width in zip(row, widths, strict=True)).rstrip())


def measure_long_run(folder: str, table: Table) -> None:
    times, samples, points, (thinned_paint, strided_paint) = long_playback_frame_times(folder)
    median, p95 = statistics.median(times), percentile(times, 0.95)
    table.add(
        f"1x playback, {samples:,} samples, trace + links + plots: frame work p50",
        f"{median:.1f} ms ({1000 / median:.0f} fps)",
        f"<= {TARGET_FRAME_MS:.1f} ms",
        median <= TARGET_FRAME_MS,
    )
    table.add(
        f"  same, p95 (max {max(times):.1f} ms, {len(times)} frames, trace drawn from {points:,} points)",
        f"{p95:.1f} ms ({1000 / p95:.0f} fps)",
        f"<= {TARGET_FRAME_MS:.1f} ms",
        p95 <= TARGET_FRAME_MS,
    )
    table.add(
        f"  canvas repaint, finished run's trace thinned ({points:,} points) / every n-th (30,000, before)",
        f"{thinned_paint:.1f} / {strided_paint:.1f} ms (x{thinned_paint / strided_paint:.2f})",
    )
    window_times, core_times = [], []
    for _ in range(WINDOW_REPEATS):  # interleaved, so both see the same machine
        core_times.append(simulate_alone())
        window_times.append(no_plot_in_window(folder))
    in_window, alone = statistics.median(window_times), statistics.median(core_times)
    ratio = in_window / alone
    table.add(
        "No-plot run of 1,000,001 samples in the window (computed on its worker thread)",
        f"{in_window:.2f} s (" + ", ".join(f"{t:.2f}" for t in window_times) + ")",
    )
    table.add(
        "  core.simulate alone, same run, same process",
        f"{alone:.2f} s (" + ", ".join(f"{t:.2f}" for t in core_times) + ")",
    )
    table.add(
        f"  window / core.simulate, medians of {WINDOW_REPEATS}",
        f"{ratio:.2f}",
        f"<= {TARGET_WINDOW_RATIO:g}",
        ratio <= TARGET_WINDOW_RATIO,
    )


def measure_benchmark(folder: str, table: Table) -> None:
    fps, lag, samples = playback_at_1x(folder)
    table.add(
        f"1x playback ({samples} samples), paints per second (timer-capped)",
        f"{fps:.1f} fps",
        f">= {TARGET_FPS:g}",
        fps >= TARGET_FPS,
    )
    table.add(
        "  simulated time behind wall time at a paint, max",
        f"{lag * 1e3:.1f} ms",
        f"<= {FRAME * 1e3:.1f} ms",
        lag <= FRAME,
    )
    fast = statistics.median(as_fast_as_possible(folder) for _ in range(3))
    table.add(
        f"as fast as possible, links drawn (the original: {ORIGINAL_FAST_SECONDS} s)",
        f"{fast:.3f} s",
        f"<= {TARGET_FAST_SECONDS:g} s",
        fast <= TARGET_FAST_SECONDS,
    )


def measure_live(folder: str, table: Table) -> None:
    for solver in ("euler", "rk4"):
        factor, live_samples = live_real_time_factor(folder, solver)
        table.add(
            f"live {solver}: real-time factor, loop unthrottled ({live_samples:,} samples)",
            f"{factor:.2f}",
            f">= {TARGET_REAL_TIME_FACTOR:g}" if solver == "euler" else "(reported)",
            factor >= TARGET_REAL_TIME_FACTOR if solver == "euler" else None,
        )
        median, p95, worst, rate = live_in_real_time(folder, solver)
        table.add(
            f"live {solver}: arm behind cursor at a frame's end, p95 (median {median * 1e3:.1f}, max {worst * 1e3:.1f} ms)",
            f"{p95 * 1e3:.1f} ms",
            f"<= {FRAME * 1e3:.1f} ms",
            p95 <= FRAME,
        )


def main() -> int:
    qInstallMessageHandler(quiet_offscreen_note)
    create_application()
    pg.setConfigOption("mouseRateLimit", -1)
    print(
        f"twolink GUI benchmark — offscreen, PySide6 {PySide6.__version__}, pyqtgraph {pg.__version__}, "
        f"Python {sys.version.split()[0]}"
    )
    print("report's benchmark: x* = (0.7 cos 10t, 0.7 sin 10t + 0.01), t = 0:0.001:6, vmax = 100, l1 = 1, l2 = 0.8;")
    print(f"long run: the same signal on t = 0:{LONG_H:g}:{LONG_TMAX:g}; live: h = 1e-5, vmax = 1, scripted cursor")
    table = Table()
    with tempfile.TemporaryDirectory() as folder:
        measure_long_run(folder, table)
        measure_benchmark(folder, table)
        measure_live(folder, table)
    launch = launch_to_first_paint()
    table.add(
        "launch to first painted window",
        f"{launch:.2f} s",
        f"<= {TARGET_LAUNCH_SECONDS:g} s",
        launch <= TARGET_LAUNCH_SECONDS,
    )
    print()
    table.print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
