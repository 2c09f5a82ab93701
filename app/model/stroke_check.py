"""Check before run: which parts of a drawn stroke or a given signal leave the ring or exceed vmax, and a note saying
where and by how much (no Qt)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from app.model.start_choice import start_error, start_tip
from core import Arm, Elbow, Reference, RunStatus, Violation
from core.checks import shown
from core.start import StartPose


@dataclass(frozen=True)
class StrokeCheck:
    """A stroke (or a given signal) as Run would replay it, and where it breaks the arm's rules.

    ``reference`` is what Run simulates (retimed when asked). The masks are over the
    samples of ``drawn``, the path at the speed it was drawn (or given): ``unreachable`` where a
    sample is outside the ring, ``too_fast`` where the segment to the next sample
    exceeds vmax on either axis (with retiming on, these are the parts that will be
    slowed down, and ``retimed`` is True). ``violation`` is where the run would stop.
    ``refused_start`` is where the tip was asked to start when the start pose cannot be used (an offset start point
    outside the ring, a singular pose): the run stops there before its first step, at ``violation``.
    """

    drawn: Reference
    reference: Reference
    unreachable: np.ndarray
    too_fast: np.ndarray
    retimed: bool
    violation: Violation | None
    note: str
    refused_start: tuple[float, float] | None = None

    @property
    def ok(self) -> bool:
        """True when the run will follow the whole stroke."""
        return self.violation is None


def _runs_of(mask: np.ndarray) -> list[tuple[int, int]]:
    """``(first, last)`` sample indices of each stretch of True in ``mask``."""
    padded = np.concatenate(([False], mask, [False])).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def _segments(mask: np.ndarray) -> np.ndarray:
    """Samples to draw for the segments starting at the True samples (each reaches its next sample)."""
    shown = mask.copy()
    shown[1:] |= mask[:-1]
    return shown


def segment_curve(reference: Reference, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The flagged segments of ``reference`` as one curve broken by NaN (for ``connect='finite'``)."""
    if not mask.any():
        return np.empty(0), np.empty(0)
    shown = _segments(mask)
    return np.where(shown, reference.x, np.nan), np.where(shown, reference.y, np.nan)


def _speed_note(drawn: Reference, too_fast: np.ndarray, vmax: float) -> str:
    stretches = _runs_of(too_fast)
    speed = np.maximum(np.abs(drawn.vx), np.abs(drawn.vy))
    # The longest stretch says most: a mouse's one-pixel jitter can make a stretch of one sample.
    first, last = max(stretches, key=lambda stretch: stretch[1] - stretch[0])
    # The segment from sample `last` ends at the next sample's time.
    end = min(last + 1, len(drawn) - 1)
    peak = float(np.max(speed[first : last + 1]))
    text = f"too fast {shown(drawn.t[first], 2)} s–{shown(drawn.t[end], 2)} s at up to {peak:.3g} m/s over vmax {vmax:g} m/s"
    if len(stretches) > 1:
        text += f" (and {len(stretches) - 1} more stretch{'es' if len(stretches) > 2 else ''})"
    return text


def _ring_note(drawn: Reference, unreachable: np.ndarray, arm: Arm, with_time: bool) -> str:
    r = np.hypot(drawn.x, drawn.y)
    # How far outside the ring each sample is: beyond the outer circle, or inside the inner one.
    outside = np.maximum(r - arm.outer_radius, arm.inner_radius - r)
    outside = np.where(unreachable, outside, -math.inf)
    k = int(np.argmax(outside))
    # Rounded before formatting so a coordinate a hair under zero does not read "-0.00".
    x, y = round(float(drawn.x[k]), 2) + 0.0, round(float(drawn.y[k]), 2) + 0.0
    text = f"leaves the ring by {shown(max(float(outside[k]), 0.0), 2)} m at ({shown(x, 2)}, {shown(y, 2)})"
    # A retimed stroke reaches that point later than it was drawn: the place says enough.
    return text + f", t = {shown(drawn.t[k], 2)} s" if with_time else text


@dataclass(frozen=True)
class Start:
    """Where a run starts (``pose``: ``None`` on its path) and the elbow that places it, as the panel says."""

    pose: StartPose | None = None
    elbow: Elbow = Elbow.UP


def check_stroke(
    t: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    arm: Arm,
    vmax: float,
    h: float,
    retime: bool = False,
    start: Start = Start(),
) -> StrokeCheck:
    """Check a stroke drawn at times ``t`` as Run would replay it, started at ``start``; raises SimulationError for a
    stroke that cannot be a reference."""
    drawn = Reference.from_stroke(t, x, y, h)
    reference = Reference.from_stroke(t, x, y, h, retime_vmax=vmax) if retime else drawn
    return check_path(drawn, reference, arm, vmax, retime, start=start)


def check_given(given: Reference, arm: Arm, vmax: float, retime: bool = False) -> StrokeCheck:
    """Check a given signal as Run would simulate it (retimed to vmax when asked); raises SimulationError when it cannot be."""
    return check_path(given, given.retimed(vmax) if retime else given, arm, vmax, retime, as_made="as given")


def check_path(
    drawn: Reference,
    reference: Reference,
    arm: Arm,
    vmax: float,
    retime: bool,
    as_made: str = "drawn",
    start: Start = Start(),
) -> StrokeCheck:
    """Where ``drawn`` leaves the ring or is too fast, and where ``reference`` (what Run simulates) would stop, started
    at ``start``.

    ``as_made`` names ``drawn`` in the note of a retimed path ("drawn", "as given").
    """
    unreachable = drawn.unreachable_mask(arm)
    # The last sample repeats the previous speed (forward difference); it is no segment of its own.
    too_fast = drawn.too_fast_mask(vmax).copy()
    too_fast[-1] = False
    violation = reference.check(arm, vmax)
    parts, tip = [], None
    refused = _refused_start(reference, arm, start, violation)
    if refused is not None:
        violation, words, tip = refused
        parts.append(words)
    if too_fast.any():
        speed_note = _speed_note(drawn, too_fast, vmax)
        if retime:
            retimed, made = reference.tmax - reference.tmin, drawn.tmax - drawn.tmin
            parts.append(f"will be retimed: {retimed:.3g} s instead of {made:.3g} s ({as_made} {speed_note})")
        else:
            parts.append(speed_note)
    if unreachable.any():
        parts.append(_ring_note(drawn, unreachable, arm, with_time=reference is drawn))
    note = "; ".join(parts)
    if violation is not None:
        note += f" — Run will stop at t = {shown(violation.t, 2)} s with {violation.code}"
        if violation.code == "MAX_SPEED_EXCEEDED_ERROR" and not retime:
            note += " (tick Retime to vmax to replay it slower)"
    return StrokeCheck(drawn, reference, unreachable, too_fast, retime, violation, note, tip)


def _refused_start(
    reference: Reference, arm: Arm, start: Start, violation: Violation | None
) -> tuple[Violation, str, tuple[float, float]] | None:
    """Where the run stops because ``start`` cannot be used, the note's words for it and the tip's start; ``None`` when
    it can be. As in a run, a first point outside the ring is found first, and a start pose before any later point."""
    pose = start.pose
    if pose is None or (violation is not None and violation.code == RunStatus.FIRST_POINT_NOT_REACHABLE_ERROR):
        return None
    x0, y0 = float(reference.x[0]), float(reference.y[0])
    error = start_error(arm, x0, y0, start.elbow, pose)
    if error is None:
        return None
    tip = start_tip(arm, x0, y0, pose)
    r = float(np.hypot(*tip))
    # Rounded before formatting so a coordinate a hair under zero does not read "-0.00".
    place = f"({shown(round(tip[0], 2) + 0.0, 2)}, {shown(round(tip[1], 2) + 0.0, 2)})"
    if error.code == RunStatus.FIRST_POINT_NOT_REACHABLE_ERROR:
        words = f"starts at {place}, outside the ring ({pose.describe()})"
    else:
        words = f"starts at a singular pose at {place} ({pose.describe()})"
    code = RunStatus(error.code)
    return Violation(code, 0, float(reference.t[0]), x0, y0, r, error.message), words, tip
