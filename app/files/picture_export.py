"""File → Export picture…: the canvas and/or the time plots as PNG or SVG with pyqtgraph's exporters, written atomically."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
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


def _png(item: pg.GraphicsObject) -> QImage:
    image = pg.exporters.ImageExporter(item).export(toBytes=True)
    if image is None or image.isNull():
        raise FileError("Cannot draw the picture: the view has no size yet.")
    return image


def _svg(item: pg.GraphicsObject) -> bytes:
    """SVG of ``item`` by pyqtgraph's exporter, or by Qt's own generator where that exporter fails."""
    try:
        return pg.exporters.SVGExporter(item).export(toBytes=True)
    except ValueError:
        # pyqtgraph 0.14 cannot parse the closing "Z" that recent Qt writes into SVG paths
        # (pyqtgraph issue #3485); Qt's generator draws the same scene, without per-item clipping.
        pass
    rect = item.sceneBoundingRect()
    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.OpenModeFlag.WriteOnly)
    generator = QSvgGenerator()
    generator.setOutputDevice(buffer)
    generator.setSize(QSize(int(rect.width()), int(rect.height())))
    generator.setViewBox(QRectF(0, 0, rect.width(), rect.height()))
    generator.setTitle("twolink")
    painter = QPainter(generator)
    painter.fillRect(QRectF(0, 0, rect.width(), rect.height()), QColor("white"))
    item.scene().render(painter, QRectF(0, 0, rect.width(), rect.height()), rect)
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


def export_picture(
    path: str | Path, what: str, picture_format: str, canvas: pg.PlotWidget, time_plots: pg.GraphicsLayoutWidget
) -> Path:
    """Write the canvas (``"canvas"``), the time plots (``"plots"``) or both as ``"png"`` or ``"svg"``; FILE_ERROR on failure."""
    path = Path(path)
    items = {CANVAS: [canvas.getPlotItem()], PLOTS: [time_plots.ci], BOTH: [canvas.getPlotItem(), time_plots.ci]}
    chosen = items[what]
    if picture_format == "svg":
        data = _svg(chosen[0])

        def write(temporary: str) -> None:
            with open(temporary, "wb") as handle:
                handle.write(data)
    else:
        images = [_png(item) for item in chosen]
        image = images[0] if len(images) == 1 else _stacked(*images)

        def write(temporary: str) -> None:
            if not image.save(temporary, "PNG"):  # type: ignore[call-overload]  # the stub wants bytes; PySide6 takes str
                raise OSError(f"could not write PNG data to {temporary!r}")

    _write_atomically(path, write)
    return path
