"""What an animation export writes (format, frame rate, size, speed), checked, and the packages each format needs."""

from __future__ import annotations

import importlib.util
import math
from dataclasses import dataclass
from enum import StrEnum

from app.files.frame_view import MIN_HEIGHT_WITH_DELTA_PLOT


class AnimationFormat(StrEnum):
    """The file formats an animation can be written in; the value is the file's suffix without the dot."""

    GIF = "gif"
    MP4 = "mp4"


@dataclass(frozen=True)
class FormatInfo:
    """How a format is named, what it needs installed, and its defaults and limits."""

    label: str
    packages: tuple[tuple[str, str], ...]
    """``(module imported, package pip installs)`` for every library the format needs."""
    fps: int
    width: int
    height: int
    max_fps: int

    @property
    def suffix(self) -> str:
        """``.gif``."""
        return "." + self.label.split()[0].lower()


FORMATS: dict[AnimationFormat, FormatInfo] = {
    # Small enough to put in a page or a chat; GIF players honour delays of 2 centiseconds at the least.
    AnimationFormat.GIF: FormatInfo("GIF", (("PIL", "pillow"),), 15, 480, 360, 50),
    # Sharper and far smaller per second than a GIF; H.264 in yuv420p plays everywhere.
    AnimationFormat.MP4: FormatInfo(
        "MP4 (H.264)", (("imageio", "imageio"), ("imageio_ffmpeg", "imageio-ffmpeg")), 30, 960, 720, 120
    ),
}
MIN_WIDTH, MIN_HEIGHT = 64, 48
MAX_WIDTH, MAX_HEIGHT = 3840, 2160
MIN_SPEED, MAX_SPEED = 0.05, 100.0
#: A long run is sped up rather than written as tens of thousands of frames.
MAX_ANIMATION_FRAMES = 3000


@dataclass(frozen=True)
class AnimationSettings:
    """One export's choices: ``speed`` is simulated seconds per second of the animation (1 = real time); ``caption``
    puts the run, its law, K and t above the arm, ``delta_plot`` δx and δy beneath it, both within the size."""

    format: AnimationFormat = AnimationFormat.GIF
    fps: int = FORMATS[AnimationFormat.GIF].fps
    width: int = FORMATS[AnimationFormat.GIF].width
    height: int = FORMATS[AnimationFormat.GIF].height
    speed: float = 1.0
    caption: bool = True
    delta_plot: bool = False

    @classmethod
    def defaults(cls, animation_format: AnimationFormat) -> AnimationSettings:
        """The format's own frame rate and size, at real-time speed.

        >>> mp4 = AnimationSettings.defaults(AnimationFormat.MP4)
        >>> mp4.fps, mp4.width, mp4.height, mp4.speed, mp4.caption, mp4.delta_plot
        (30, 960, 720, 1.0, True, False)
        """
        info = FORMATS[animation_format]
        return cls(animation_format, info.fps, info.width, info.height, 1.0)

    @property
    def frames_per_simulated_second(self) -> float:
        """How many frames each second of the run gets: the rate divided by the speed."""
        return self.fps / self.speed

    def problem(self) -> str:
        """What is wrong with these choices and how to fix it, or "" when they can be written.

        >>> AnimationSettings(AnimationFormat.MP4, 30, 961, 720).problem()
        'MP4 (H.264) needs an even width and height: use 960 or 962 instead of 961.'
        """
        info = FORMATS[self.format]
        if not 1 <= self.fps <= info.max_fps:
            return f"The frame rate must be 1 to {info.max_fps} frames per second for {info.label}, not {self.fps}."
        if not (MIN_WIDTH <= self.width <= MAX_WIDTH and MIN_HEIGHT <= self.height <= MAX_HEIGHT):
            return (
                f"The size must be {MIN_WIDTH}–{MAX_WIDTH} × {MIN_HEIGHT}–{MAX_HEIGHT} px, "
                f"not {self.width} × {self.height}."
            )
        if not (math.isfinite(self.speed) and MIN_SPEED <= self.speed <= MAX_SPEED):
            return f"The speed must be {MIN_SPEED:g}× to {MAX_SPEED:g}× real time, not {self.speed:g}×."
        if self.delta_plot and self.height < MIN_HEIGHT_WITH_DELTA_PLOT:
            return (
                f"The δ plot needs frames at least {MIN_HEIGHT_WITH_DELTA_PLOT} px high, not {self.height}: "
                "make them taller or untick δ plot."
            )
        if self.format is AnimationFormat.MP4:
            for value in (self.width, self.height):
                if value % 2:
                    return f"{info.label} needs an even width and height: use {value - 1} or {value + 1} instead of {value}."
        return ""


def missing_packages(animation_format: AnimationFormat) -> list[str]:
    """The pip names of the libraries ``animation_format`` needs that cannot be imported here (none: ``[]``).

    Found without importing them (the window starts no slower); a module blocked in
    ``sys.modules`` counts as missing, as an import would fail.
    """
    missing = []
    for module, package in FORMATS[animation_format].packages:
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            missing.append(package)
    return missing


def install_command(packages: list[str]) -> str:
    """``python -m pip install imageio imageio-ffmpeg``."""
    return "python -m pip install " + " ".join(packages)


def missing_note(animation_format: AnimationFormat, packages: list[str]) -> str:
    """Why ``animation_format`` cannot be written, and the command that fixes it.

    >>> missing_note(AnimationFormat.GIF, ["pillow"])
    'GIF needs the package pillow, which is not installed: python -m pip install pillow'
    """
    label = FORMATS[animation_format].label
    what = "the package" if len(packages) == 1 else "the packages"
    verb = "which is" if len(packages) == 1 else "which are"
    return f"{label} needs {what} {' and '.join(packages)}, {verb} not installed: {install_command(packages)}"


def missing_by_format() -> dict[AnimationFormat, list[str]]:
    """For every format whose libraries are not all importable, the pip names missing."""
    found = {animation_format: missing_packages(animation_format) for animation_format in AnimationFormat}
    return {animation_format: packages for animation_format, packages in found.items() if packages}
