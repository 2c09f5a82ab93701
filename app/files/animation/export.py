"""The animation export: a run's frames rendered on a hidden canvas, converted to RGB arrays and streamed to a GIF or MP4."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO, Protocol

from PySide6.QtCore import QObject, QSize, Qt
from PySide6.QtGui import QImage

import numpy as np

from app.canvas.canvas import ArmCanvas
from app.files.animation.gif import GifStream
from app.files.animation.settings import (
    FORMATS,
    MAX_ANIMATION_FRAMES,
    AnimationFormat,
    AnimationSettings,
    install_command,
)
from app.files.frame_view import FrameExtras
from app.files.frames_export import CanvasFrames
from app.model import Run
from app.model.jobs import Clock
from core import FileError

# What a writer raises when the disk is full or its ffmpeg fails (imageio raises RuntimeError or ValueError then):
# each becomes FILE_ERROR, so the export always ends and removes its temporary file.
WRITE_ERRORS = (OSError, RuntimeError, ValueError)


def _reason(exc: Exception) -> str:
    """The system's words for an OSError ("No space left on device"), else the exception's message."""
    return str(getattr(exc, "strerror", None) or exc)


def image_to_rgb(image: QImage, width: int, height: int) -> np.ndarray:
    """``image`` as a ``height`` × ``width`` × 3 uint8 array (scaled to that size first if it differs, as on a HiDPI screen)."""
    if (image.width(), image.height()) != (width, height):
        image = image.scaled(
            width, height, Qt.AspectRatioMode.IgnoreAspectRatio, Qt.TransformationMode.SmoothTransformation
        )
    image = image.convertToFormat(QImage.Format.Format_RGB888)
    # Rows are padded to 4 bytes: take each row's pixels only.
    rows = np.frombuffer(image.constBits(), dtype=np.uint8, count=image.bytesPerLine() * height)
    return rows.reshape(height, image.bytesPerLine())[:, : 3 * width].reshape(height, width, 3).copy()


class FrameWriter(Protocol):
    """Where an animation's frames go, one RGB array at a time."""

    def append(self, rgb: np.ndarray) -> None:
        """Add one frame."""

    def close(self) -> None:
        """Finish the file (everything appended is in it)."""


class _GifWriter:
    """A :class:`GifStream` on a file of its own."""

    def __init__(self, path: Path, settings: AnimationSettings) -> None:
        import PIL.Image  # noqa: F401  (fails here, with the package's name, rather than at the first frame)

        self._file: BinaryIO = open(path, "wb")  # noqa: SIM115  (closed in close(), after the last frame)
        self._stream = GifStream(self._file, settings.width, settings.height, settings.fps)

    def append(self, rgb: np.ndarray) -> None:
        self._stream.append(rgb)

    def close(self) -> None:
        try:
            if not self._file.closed:
                self._stream.close()
        finally:
            self._file.close()


class _Mp4Writer:
    """imageio's ffmpeg writer (the ffmpeg that imageio-ffmpeg's wheel brings): H.264, yuv420p, at the chosen rate."""

    def __init__(self, path: Path, settings: AnimationSettings) -> None:
        import imageio.v2 as imageio
        import imageio_ffmpeg

        imageio_ffmpeg.get_ffmpeg_exe()  # RuntimeError now, not at the first frame, if the wheel has no ffmpeg
        self._writer: Any = imageio.get_writer(
            str(path),
            format="FFMPEG",
            mode="I",
            fps=settings.fps,
            codec="libx264",
            pixelformat="yuv420p",
            quality=7,
            # The size is checked even (yuv420p needs it): never let imageio resize the frames.
            macro_block_size=1,
            ffmpeg_log_level="error",
        )

    def append(self, rgb: np.ndarray) -> None:
        self._writer.append_data(rgb)

    def close(self) -> None:
        self._writer.close()


_WRITERS: dict[AnimationFormat, Callable[[Path, AnimationSettings], FrameWriter]] = {
    AnimationFormat.GIF: _GifWriter,
    AnimationFormat.MP4: _Mp4Writer,
}


def _open_writer(path: Path, settings: AnimationSettings) -> FrameWriter:
    """The writer for ``settings.format`` on ``path``; FILE_ERROR naming the package if a library is missing."""
    info = FORMATS[settings.format]
    try:
        return _WRITERS[settings.format](path, settings)
    except ImportError as exc:
        packages = [package for _, package in info.packages]
        raise FileError(
            f"Cannot write {info.label}: a library it needs is missing ({exc}). "
            f"Install it with {install_command(packages)}, then restart twolink."
        ) from None
    except OSError as exc:
        raise FileError(f"Cannot write {str(path)!r}: {_reason(exc)}. Choose a folder you can write to.") from None
    except RuntimeError as exc:
        raise FileError(
            f"Cannot write {info.label}: {exc}. Reinstall it: {install_command(['imageio-ffmpeg'])}"
        ) from None


class AnimationExport(CanvasFrames):
    """Writes a run as a GIF or MP4 at ``path``: frames rendered in slices, streamed to a temporary file, then renamed.

    The temporary file sits beside ``path`` and replaces it (``os.replace``) only once
    complete: a cancelled or failed export leaves an earlier file at ``path`` as it was and
    no temporary file. ``ended`` carries ``(path, error)`` as the other exports' does.
    """

    def __init__(
        self, path: str | Path, run: Run, settings: AnimationSettings, clock: Clock, parent: QObject | None = None
    ) -> None:
        super().__init__(
            run,
            QSize(settings.width, settings.height),
            clock,
            "animationExportTimer",
            parent,
            settings.frames_per_simulated_second,
            MAX_ANIMATION_FRAMES,
            FrameExtras(settings.caption, settings.delta_plot),
        )
        self.path = Path(path)
        self.settings = settings
        self._temporary: Path | None = None
        self._writer: FrameWriter | None = None

    @property
    def speed(self) -> float:
        """Simulated seconds per second of the animation: the chosen speed, or more if the run needed fewer frames."""
        return self.settings.fps / self.plan.fps if self.plan.fps > 0 else self.settings.speed

    def summary(self, written: Path) -> str:
        """What to tell the user once ``written`` holds the animation."""
        settings = self.settings
        seconds = len(self.plan) / settings.fps
        speed = f"{self.speed:.3g}× speed"
        if self.speed > settings.speed * (1 + 1e-9):
            speed += f" (raised from {settings.speed:g}× to keep at most {len(self.plan)} frames)"
        return (
            f"Saved run {self.run.number} as {FORMATS[settings.format].label}: {len(self.plan)} frames, "
            f"{settings.width} × {settings.height} px, {settings.fps} fps, {seconds:.3g} s at {speed}, to {written}"
        )

    def _open(self) -> None:
        """Create the temporary file, its writer and the hidden canvas; FILE_ERROR if the folder cannot be used."""
        self._check_run()
        folder = self.path.parent
        if not folder.is_dir():
            problem = "is not a folder" if folder.exists() else "does not exist"
            raise FileError(f"Cannot save the animation in {str(folder)!r}: it {problem}.")
        try:
            handle, name = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".tmp" + self.path.suffix, dir=folder)
            os.close(handle)
        except OSError as exc:
            raise FileError(
                f"Cannot save the animation in {str(folder)!r}: {exc.strerror or exc}. "
                "Choose a folder you can write to."
            ) from None
        self._temporary = Path(name)
        try:
            self._writer = _open_writer(self._temporary, self.settings)
        except FileError:
            # Nothing else removes it: a work that fails to open is never discarded.
            self._discard()
            raise
        self._canvas = self._make_canvas()

    def _save_frame(self, canvas: ArmCanvas, frame: int) -> None:
        assert self._writer is not None
        rgb = image_to_rgb(self._grab_frame().toImage(), self.settings.width, self.settings.height)
        try:
            self._writer.append(rgb)
        except WRITE_ERRORS as exc:
            raise FileError(
                f"Cannot write frame {frame + 1} to {str(self.path)!r}: {_reason(exc)}. "
                "The folder may be full; nothing was written."
            ) from None

    def _commit(self) -> Path:
        """Finish the file and put it at :attr:`path`; FILE_ERROR (an earlier file kept) on failure."""
        writer, temporary = self._writer, self._temporary
        assert writer is not None and temporary is not None
        try:
            self._writer = None
            writer.close()
            # mkstemp makes a private file; the result should look like any file the user makes.
            mask = os.umask(0)
            os.umask(mask)
            os.chmod(temporary, 0o666 & ~mask)
            os.replace(temporary, self.path)
        except WRITE_ERRORS as exc:
            raise FileError(
                f"Cannot save the animation to {str(self.path)!r}: {_reason(exc)}. "
                "Nothing was written (an earlier file is unchanged)."
            ) from None
        self._temporary = None
        return self.path

    def _discard(self) -> None:
        if self._writer is not None:
            with contextlib.suppress(Exception):  # a writer failing to close changes nothing: its file goes anyway
                self._writer.close()
            self._writer = None
        if self._temporary is not None:
            with contextlib.suppress(OSError):
                self._temporary.unlink()
            self._temporary = None
        self._drop_canvas()
