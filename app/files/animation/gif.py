"""A GIF written frame by frame as the frames come (Pillow encodes each one), so a long animation never sits in memory."""

from __future__ import annotations

import io
import struct
from typing import BinaryIO

import numpy as np

# Pillow is imported where a GIF is written: the window starts without it, and says so when it is missing.

# Each frame keeps what it does not redraw (disposal 1): a frame stores only the box where it differs from the last.
_KEEP_PREVIOUS = 1 << 2
# Loop forever (the NETSCAPE2.0 application extension, count 0).
_LOOP_FOREVER = b"\x21\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00"
_TRAILER = b"\x3b"


def _skip_sub_blocks(data: bytes, position: int) -> int:
    """The position just after the sub-blocks (each a length byte, then its bytes) starting at ``position``."""
    while data[position]:
        position += data[position] + 1
    return position + 1


def _palette_and_pixels(rgb: np.ndarray) -> tuple[bytes, int, bytes]:
    """``(colour table, table bits, LZW image data)`` of ``rgb`` as Pillow encodes it in a one-frame GIF."""
    from PIL import Image

    image = Image.fromarray(np.ascontiguousarray(rgb), "RGB")
    # No dithering: the canvas has few colours, and dither noise would differ from frame to frame.
    indexed = image.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    buffer = io.BytesIO()
    # Not interlaced: the frame descriptor written here says so.
    indexed.save(buffer, format="GIF", optimize=False, interlace=False)
    data = buffer.getvalue()
    flags = data[10]
    position = 13
    table, bits = b"", 0
    if flags & 0x80:
        bits = (flags & 0x07) + 1
        table = data[position : position + 3 * (1 << bits)]
        position += len(table)
    while data[position] == 0x21:  # extensions (Pillow may add one): skip them
        position = _skip_sub_blocks(data, position + 2)
    if data[position] != 0x2C:
        raise ValueError("Pillow wrote a GIF without an image")
    local_flags = data[position + 9]
    position += 10
    if local_flags & 0x80:
        bits = (local_flags & 0x07) + 1
        table = data[position : position + 3 * (1 << bits)]
        position += len(table)
    start = position
    end = _skip_sub_blocks(data, position + 1)  # after the LZW minimum code size byte
    return table, bits, data[start:end]


def _changed_box(previous: np.ndarray | None, rgb: np.ndarray) -> tuple[int, int, int, int]:
    """``(left, top, width, height)`` of the pixels that differ from ``previous`` (all of them for the first frame)."""
    height, width = rgb.shape[:2]
    if previous is None or previous.shape != rgb.shape:
        return 0, 0, width, height
    differs = np.any(previous != rgb, axis=2)
    rows = np.flatnonzero(differs.any(axis=1))
    if not rows.size:
        return 0, 0, 1, 1  # unchanged: one pixel redrawn as it was keeps the frame and its time
    columns = np.flatnonzero(differs.any(axis=0))
    return int(columns[0]), int(rows[0]), int(columns[-1] - columns[0] + 1), int(rows[-1] - rows[0] + 1)


class GifStream:
    """An animated GIF of ``width`` × ``height`` px at ``fps``, looping forever, written to ``file`` frame by frame.

    GIF delays are whole centiseconds: each frame's delay is rounded so that the frames'
    end times stay on ``k / fps`` (15 fps gives 7, 7, 6, 7, 7, 6… cs), not drifting.
    """

    def __init__(self, file: BinaryIO, width: int, height: int, fps: float) -> None:
        self._file = file
        self.width = width
        self.height = height
        self.fps = fps
        self.frames = 0
        self._previous: np.ndarray | None = None
        self._closed = False
        # No global colour table: every frame brings its own (the canvas's colours change as the run goes on).
        file.write(b"GIF89a" + struct.pack("<HHBBB", width, height, 0, 0, 0) + _LOOP_FOREVER)

    def _delay(self) -> int:
        """This frame's delay in centiseconds: up to the next multiple of 1/fps, rounded."""
        end = round(100 * (self.frames + 1) / self.fps)
        return max(1, end - round(100 * self.frames / self.fps))

    def append(self, rgb: np.ndarray) -> None:
        """Write one frame (an ``height`` × ``width`` × 3 uint8 array); ValueError if its size is not the GIF's."""
        if rgb.shape != (self.height, self.width, 3):
            raise ValueError(f"a frame of {rgb.shape[1]} × {rgb.shape[0]} px in a GIF of {self.width} × {self.height}")
        left, top, width, height = _changed_box(self._previous, rgb)
        table, bits, pixels = _palette_and_pixels(rgb[top : top + height, left : left + width])
        control = b"\x21\xf9\x04" + struct.pack("<BHBB", _KEEP_PREVIOUS, self._delay(), 0, 0)
        descriptor = b"\x2c" + struct.pack("<HHHHB", left, top, width, height, 0x80 | (bits - 1))
        self._file.write(control + descriptor + table + pixels)
        self._previous = rgb.copy()
        self.frames += 1

    def close(self) -> None:
        """End the GIF (its trailer); the file itself stays open for its owner to close."""
        if not self._closed:
            self._closed = True
            self._file.write(_TRAILER)
