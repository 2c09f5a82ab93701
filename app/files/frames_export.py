"""File → Export animation frames…: a run replayed as numbered PNG files of the arm canvas (with, if chosen, a caption
and a δ plot), rendered off-screen."""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from PySide6.QtCore import QObject, QSize
from PySide6.QtGui import QPixmap

import numpy as np

from app.canvas.canvas import STATIC_POINTS_PER_RUN, ArmCanvas
from app.files.frame_view import FrameExtras, FrameView
from app.model import Run
from app.model.jobs import Clock
from app.services.progress import SlicedExport
from core import FileError

# Frames per second of simulated time: smooth enough to watch, few enough files for a short run.
FRAMES_PER_SECOND = 25.0
# A long run gets a lower rate rather than thousands of files.
MAX_FRAMES = 400
# Used when the window's canvas has no size yet (never shown).
FALLBACK_SIZE = QSize(800, 600)


@dataclass(frozen=True)
class FramePlan:
    """Which sample each frame shows: the last one at or before ``times[k]``; ``fps`` is the rate used."""

    times: np.ndarray
    indices: np.ndarray
    fps: float

    def __len__(self) -> int:
        return int(self.times.size)


def plan_frames(t: np.ndarray, fps: float = FRAMES_PER_SECOND, max_frames: int = MAX_FRAMES) -> FramePlan:
    """Frames every ``1/fps`` s of simulated time from the first sample to the last (always drawn), the rate lowered
    so that at most ``max_frames`` remain.

    >>> plan = plan_frames(np.arange(1001) * 0.001)  # 1 s at h = 1 ms
    >>> len(plan), plan.fps, plan.indices[:3].tolist(), int(plan.indices[-1])
    (26, 25.0, [0, 40, 80], 1000)
    """
    t = np.asarray(t, dtype=float)
    if not t.size:
        return FramePlan(np.empty(0), np.empty(0, dtype=int), fps)
    duration = float(t[-1] - t[0])
    if duration <= 0.0:
        return FramePlan(t[-1:].copy(), np.array([t.size - 1]), fps)
    # The small slack keeps a duration of exactly n frames from gaining an (n+1)-th by rounding.
    count = int(math.ceil(duration * fps - 1e-9)) + 1
    if count > max_frames:
        count = max_frames
        fps = (max_frames - 1) / duration
    times = np.minimum(t[0] + np.arange(count) / fps, t[-1])
    # Sample times are sums of h: a frame time equal to a sample's up to rounding must still show that sample.
    slack = 1e-9 * max(1.0, abs(float(t[0])), abs(float(t[-1])))
    indices = np.clip(np.searchsorted(t, times + slack, side="right") - 1, 0, t.size - 1)
    return FramePlan(times, indices, fps)


def frame_name(run_number: int, frame: int) -> str:
    """``run3_frame_0001.png`` for the first frame of run 3."""
    return f"run{run_number}_frame_{frame:04d}.png"


def _remove_tree_quietly(path: Path) -> None:
    shutil.rmtree(path, ignore_errors=True)


class CanvasFrames(SlicedExport):
    """A run replayed frame by frame on a hidden canvas of its own, from a zero-interval QTimer.

    The shared part of the animation exports: the frame plan, the hidden canvas and
    what each frame shows (``extras``: a caption above the canvas, a δ plot beneath, within
    ``size``). Subclasses say where each rendered frame goes (:meth:`_save_frame`), and open,
    commit and discard their target. The window's canvas is never touched.
    """

    def __init__(
        self,
        run: Run,
        size: QSize,
        clock: Clock,
        timer_name: str,
        parent: QObject | None = None,
        fps: float = FRAMES_PER_SECOND,
        max_frames: int = MAX_FRAMES,
        extras: FrameExtras | None = None,
    ) -> None:
        super().__init__(clock, timer_name, parent)
        self.run = run
        self.extras = FrameExtras() if extras is None else extras
        self.size = size if size.width() > 0 and size.height() > 0 else FALLBACK_SIZE
        result = run.result
        self.requested_fps = fps
        self.plan = plan_frames(result.t, fps, max_frames)
        self.written = 0
        self._canvas: ArmCanvas | None = None
        self._view: FrameView | None = None
        # The trace is drawn thinned like a finished run's; each frame adds its own last sample exactly.
        self._stride = max(1, int(math.ceil(len(result) / STATIC_POINTS_PER_RUN)))

    @property
    def fraction(self) -> float:
        """Share of the frames written so far."""
        return self.written / len(self.plan) if len(self.plan) else 1.0

    def _check_run(self) -> None:
        """FILE_ERROR if the run has nothing to show."""
        if not len(self.run.result):
            raise FileError(f"Run {self.run.number} has no samples: there is nothing to animate.")

    def _make_canvas(self) -> ArmCanvas:
        """A hidden canvas showing the run's arm and its whole reference, in a frame of the export's size."""
        canvas = ArmCanvas(self._clock)
        self._view = FrameView(canvas, self.run, self.size, self.extras)
        canvas.colour_run(self.run.number)
        if self.run.arm is not None:
            # The run's own arm: the panel's lengths may have changed since it ran.
            canvas.set_arm(self.run.arm)
        path_x, path_y = self.run.path
        canvas.run_references.setData(
            np.asarray(path_x, dtype=float), np.asarray(path_y, dtype=float), connect="finite"
        )
        return canvas

    def _draw_frame(self, canvas: ArmCanvas, frame: int) -> None:
        result = self.run.result
        index = int(self.plan.indices[frame])
        stride = self._stride
        trace_x = np.append(result.x[: index + 1 : stride], result.x[index])
        trace_y = np.append(result.y[: index + 1 : stride], result.y[index])
        canvas.trace.setData(trace_x, trace_y)
        if self.run.arm is not None:
            canvas.show_pose(self.run.arm, float(result.q1[index]), float(result.q2[index]))
        canvas.target.setData([float(result.x[index] - result.dx[index])], [float(result.y[index] - result.dy[index])])
        last = frame == len(self.plan) - 1
        if last and result.failed:
            # Where an error ended the run, marked as the window marks it, once the arm gets there.
            canvas.stop_markers.setData([float(result.x[-1] - result.dx[-1])], [float(result.y[-1] - result.dy[-1])])
        assert self._view is not None
        self._view.show_sample(index)

    def _grab_frame(self) -> QPixmap:
        """The frame drawn last: the canvas with its caption and δ plot."""
        assert self._view is not None
        return self._view.grab_frame()

    def _save_frame(self, canvas: ArmCanvas, frame: int) -> None:
        """Put frame number ``frame`` (from 0), drawn on ``canvas``, where the export collects them; FILE_ERROR on failure."""
        raise NotImplementedError

    def _work_until(self, deadline: float) -> bool:
        canvas = self._canvas
        assert canvas is not None
        while self.written < len(self.plan):
            self._draw_frame(canvas, self.written)
            self._save_frame(canvas, self.written)
            self.written += 1
            # At least one frame per slice, so the export always moves on.
            if self.written < len(self.plan) and self._clock() >= deadline:
                return False
        return True

    def _drop_canvas(self) -> None:
        # The view holds the canvas: deleting it deletes both.
        if self._view is not None:
            self._view.deleteLater()
            self._view = None
        self._canvas = None


class FramesExport(CanvasFrames):
    """Renders a run's frames as numbered PNG files, one at a time on a hidden canvas.

    Frames go to a temporary folder beside ``folder``; only a complete set is renamed to
    ``run<N>_frames`` (or ``_2``, ``_3``… if that exists). ``ended`` carries
    ``(path, error)`` as :class:`app.services.progress.CsvExport`'s does.
    """

    def __init__(
        self,
        folder: str | Path,
        run: Run,
        size: QSize,
        clock: Clock,
        parent: QObject | None = None,
        fps: float | None = None,
        max_frames: int | None = None,
        extras: FrameExtras | None = None,
    ) -> None:
        # Read when called, not when defined, so a changed module setting applies.
        super().__init__(
            run,
            size,
            clock,
            "framesExportTimer",
            parent,
            FRAMES_PER_SECOND if fps is None else fps,
            MAX_FRAMES if max_frames is None else max_frames,
            extras,
        )
        self.folder = Path(folder)
        self._temporary: Path | None = None

    @property
    def name(self) -> str:
        """The folder the frames end up in, before any ``_2`` is added: ``run3_frames``."""
        return f"run{self.run.number}_frames"

    def summary(self, written: Path) -> str:
        """What to tell the user once ``written`` holds every frame, including the rate used."""
        rate = f"{self.plan.fps:.3g} frames per simulated second"
        if self.plan.fps < self.requested_fps:
            rate += f" (lowered from {self.requested_fps:g} to keep at most {len(self.plan)} frames)"
        shown = [
            name for name, wanted in (("caption", self.extras.caption), ("δ plot", self.extras.delta_plot)) if wanted
        ]
        # Set in Export animation…, which has the check boxes: say so, or a user would not know where.
        extras = f", with the {' and '.join(shown)} set in Export animation…" if shown else ""
        return f"Saved {len(self.plan)} frames of run {self.run.number} at {rate}{extras} to {written}"

    def _open(self) -> None:
        """Create the temporary folder and the hidden canvas; FILE_ERROR if the folder cannot be used."""
        self._check_run()
        if not self.folder.is_dir():
            problem = "is not a folder" if self.folder.exists() else "does not exist"
            raise FileError(f"Cannot save frames to {str(self.folder)!r}: it {problem}.")
        try:
            self._temporary = Path(tempfile.mkdtemp(prefix=f".{self.name}.", suffix=".tmp", dir=self.folder))
        except OSError as exc:
            raise FileError(f"Cannot save frames to {str(self.folder)!r}: {exc.strerror or exc}.") from None
        self._canvas = self._make_canvas()

    def _save_frame(self, canvas: ArmCanvas, frame: int) -> None:
        assert self._temporary is not None
        path = self._temporary / frame_name(self.run.number, frame + 1)
        if not self._grab_frame().save(str(path), "PNG"):
            raise FileError(
                f"Cannot write the frame {str(path)!r}: the folder may be full or read-only. No frames were kept."
            )

    def _commit(self) -> Path:
        """Rename the complete temporary folder to a name not yet taken; FILE_ERROR (frames removed) on failure."""
        temporary = self._temporary
        assert temporary is not None
        target = self.folder / self.name
        number = 2
        while target.exists():
            target = self.folder / f"{self.name}_{number}"
            number += 1
        try:
            # mkdtemp makes a private folder; the result should look like any folder the user makes.
            mask = os.umask(0)
            os.umask(mask)
            os.chmod(temporary, 0o777 & ~mask)
            os.rename(temporary, target)
        except OSError as exc:
            raise FileError(
                f"Cannot save frames to {str(target)!r}: {exc.strerror or exc}. No frames were kept."
            ) from None
        self._temporary = None
        return target

    def _discard(self) -> None:
        if self._temporary is not None:
            _remove_tree_quietly(self._temporary)
            self._temporary = None
        self._drop_canvas()
