"""File → Export picture…: the canvas and/or the time plots as PNG or SVG at a chosen size, with pyqtgraph's exporters,
written atomically."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from PySide6.QtCore import QBuffer, QByteArray, QIODevice, QPoint, QRectF, QSize
from PySide6.QtGui import QColor, QImage, QPainter
from PySide6.QtSvg import QSvgGenerator

import pyqtgraph as pg
import pyqtgraph.exporters  # noqa: F401  (pg.exporters is not imported by pyqtgraph itself)

from core import FileError

CANVAS = "canvas"
PLOTS = "plots"
BOTH = "both"
# The save dialog's filters: what to draw and in which format.
PICTURE_FILTERS: dict[str, tuple[str, str]] = {
    "Canvas as PNG (*.png)": (CANVAS, "png"),
    "Canvas as SVG (*.svg)": (CANVAS, "svg"),
    "Time plots as PNG (*.png)": (PLOTS, "png"),
    "Time plots as SVG (*.svg)": (PLOTS, "svg"),
    "Canvas and time plots as PNG (*.png)": (BOTH, "png"),
}


#: A picture is at least this many pixels and at most this many on each side.
MIN_PICTURE_SIDE = 16
MAX_PICTURE_SIDE = 10_000
MIN_SCALE, MAX_SCALE = 0.25, 8.0


@dataclass(frozen=True)
class PictureSize:
    """How big a picture is: ``scale`` times its size on screen, or ``width`` pixels wide (``by_width``), the
    height following the view's proportions."""

    by_width: bool = False
    scale: float = 1.0
    width: int = 1920

    def factor(self, screen_width: float) -> float:
        """How many picture pixels each screen pixel becomes, for a view ``screen_width`` px wide.

        >>> PictureSize(scale=2.0).factor(534), PictureSize(by_width=True, width=1068).factor(534)
        (2.0, 2.0)
        """
        if self.by_width:
            return self.width / screen_width if screen_width > 0 else 1.0
        return self.scale

    def pixels(self, screen_width: float, screen_height: float) -> tuple[int, int]:
        """The picture's width and height in pixels for a view of that size on screen.

        >>> PictureSize(scale=2.0).pixels(534, 515)
        (1068, 1030)
        """
        factor = self.factor(screen_width)
        return round(screen_width * factor), round(screen_height * factor)

    def problem(self, screen_width: float, screen_height: float) -> str:
        """What is wrong with this size for a view of that size on screen, or "" when it can be written."""
        if not self.by_width and not MIN_SCALE <= self.scale <= MAX_SCALE:
            return f"The scale must be {MIN_SCALE:g}× to {MAX_SCALE:g}×, not {self.scale:g}×."
        width, height = self.pixels(screen_width, screen_height)
        if not (min(width, height) >= MIN_PICTURE_SIDE and max(width, height) <= MAX_PICTURE_SIDE):
            return (
                f"The picture would be {width} × {height} px: each side must be {MIN_PICTURE_SIDE} to "
                f"{MAX_PICTURE_SIDE:,} px. Choose a smaller size."
            )
        return ""


def choice_for(path: str, selected_filter: str) -> tuple[Path, str, str]:
    """``(path, what, format)`` from the dialog's answer: the file's suffix wins over the filter's format."""
    what, picture_format = PICTURE_FILTERS.get(selected_filter, (CANVAS, "png"))
    target = Path(path)
    suffix = target.suffix.lower().lstrip(".")
    if suffix in ("png", "svg"):
        picture_format = suffix
    else:
        target = target.with_name(target.name + f".{picture_format}")
    if what == BOTH and picture_format == "svg":
        # Two scenes make one picture only as pixels; SVG gets the canvas.
        what = CANVAS
    return target, what, picture_format


def _png(item: pg.GraphicsObject, factor: float) -> QImage:
    exporter = pg.exporters.ImageExporter(item)
    if factor != 1.0:
        # The exporter keeps the view's proportions: the height follows the width.
        exporter.parameters()["width"] = max(1, round(item.sceneBoundingRect().width() * factor))
    image = exporter.export(toBytes=True)
    if image is None or image.isNull():
        raise FileError("Cannot draw the picture: the view has no size yet.")
    return image


def _svg(item: pg.GraphicsObject, factor: float) -> bytes:
    """SVG of ``item`` ``factor`` times its size on screen, by pyqtgraph's exporter, or by Qt's own generator where
    that exporter fails."""
    rect = item.sceneBoundingRect()
    width, height = rect.width() * factor, rect.height() * factor
    try:
        exporter = pg.exporters.SVGExporter(item)
        exporter.parameters()["width"] = width
        return exporter.export(toBytes=True)
    except ValueError:
        # pyqtgraph 0.14 cannot parse the closing "Z" that recent Qt writes into SVG paths
        # (pyqtgraph issue #3485); Qt's generator draws the same scene, without per-item clipping.
        pass
    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.OpenModeFlag.WriteOnly)
    generator = QSvgGenerator()
    generator.setOutputDevice(buffer)
    generator.setSize(QSize(round(width), round(height)))
    generator.setViewBox(QRectF(0, 0, width, height))
    generator.setTitle("twolink")
    painter = QPainter(generator)
    painter.fillRect(QRectF(0, 0, width, height), QColor("white"))
    item.scene().render(painter, QRectF(0, 0, width, height), rect)
    painter.end()
    buffer.close()
    return bytes(data.data())


def _stacked(top: QImage, bottom: QImage) -> QImage:
    """Two pictures one above the other on white, as the window shows them."""
    image = QImage(max(top.width(), bottom.width()), top.height() + bottom.height(), QImage.Format.Format_ARGB32)
    image.fill(QColor("white"))
    painter = QPainter(image)
    painter.drawImage(QPoint(0, 0), top)
    painter.drawImage(QPoint(0, top.height()), bottom)
    painter.end()
    return image


def _write_atomically(path: Path, write: Callable[[str], None]) -> None:
    """``write`` a temporary file beside ``path``, then rename it over ``path``: a failure leaves an old file intact."""
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        problem = "is not a folder" if folder.exists() else "does not exist"
        raise FileError(f"Cannot save to {str(path)!r}: {str(folder)!r} {problem}.")
    try:
        descriptor, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
        os.close(descriptor)
    except OSError as exc:
        raise FileError(f"Cannot save to {str(path)!r}: {exc.strerror or exc}.") from None
    try:
        write(temporary)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(temporary, path.stat().st_mode & 0o7777 if path.exists() else 0o666 & ~mask)
        os.replace(temporary, path)
    except OSError as exc:
        _remove_quietly(temporary)
        raise FileError(f"Cannot save to {str(path)!r}: {exc.strerror or exc}. Nothing was overwritten.") from None
    except BaseException:
        _remove_quietly(temporary)
        raise


def _remove_quietly(path: str) -> None:
    with contextlib.suppress(OSError):
        os.unlink(path)


def picture_items(what: str, canvas: pg.PlotWidget, time_plots: pg.GraphicsLayoutWidget) -> list[pg.GraphicsObject]:
    """The items a picture of ``what`` draws, top to bottom."""
    items = {CANVAS: [canvas.getPlotItem()], PLOTS: [time_plots.ci], BOTH: [canvas.getPlotItem(), time_plots.ci]}
    return items[what]


def screen_size(items: list[pg.GraphicsObject]) -> tuple[float, float]:
    """The size on screen of ``items`` stacked (the widest sets the width), in pixels."""
    rects = [item.sceneBoundingRect() for item in items]
    return max(rect.width() for rect in rects), sum(rect.height() for rect in rects)


def export_picture(
    path: str | Path,
    what: str,
    picture_format: str,
    canvas: pg.PlotWidget,
    time_plots: pg.GraphicsLayoutWidget,
    size: PictureSize | None = None,
) -> Path:
    """Write the canvas (``"canvas"``), the time plots (``"plots"``) or both as ``"png"`` or ``"svg"`` at ``size``
    (as on screen when ``None``); FILE_ERROR on failure."""
    path = Path(path)
    chosen = picture_items(what, canvas, time_plots)
    size = PictureSize() if size is None else size
    problem = size.problem(*screen_size(chosen))
    if problem:
        raise FileError(f"Cannot save {str(path)!r}: {problem}")
    factor = size.factor(screen_size(chosen)[0])
    if picture_format == "svg":
        data = _svg(chosen[0], factor)

        def write(temporary: str) -> None:
            with open(temporary, "wb") as handle:
                handle.write(data)
    else:
        images = [_png(item, factor) for item in chosen]
        image = images[0] if len(images) == 1 else _stacked(*images)

        def write(temporary: str) -> None:
            if not image.save(temporary, "PNG"):  # type: ignore[call-overload]  # the stub wants bytes; PySide6 takes str
                raise OSError(f"could not write PNG data to {temporary!r}")

    _write_atomically(path, write)
    return path
