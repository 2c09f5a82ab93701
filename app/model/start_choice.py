"""The panel's start pose: on the path, off it by an offset, or at given joint angles, as typed (no Qt).

The two numbers of each choice are kept as the user typed them, so a field being edited
("0.", "-") or refused ("nan") stays on screen with its reason; :meth:`StartChoice.pose` is
what core gets. Checked against the arm and, in Given signal mode, the first reference point
before Run, with core's own codes and messages.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from core import Arm, Elbow, Reference, SimulationError
from core.expression import evaluate_expression
from core.simulator import singular_start, start_angles
from core.start import StartKeywords, StartPose


class StartKind(StrEnum):
    """Where a run starts."""

    PATH = "path"
    OFFSET = "offset"
    ANGLES = "angles"


START_LABELS: dict[StartKind, str] = {
    StartKind.PATH: "On the path",
    StartKind.OFFSET: "Offset by (δx0, δy0)",
    StartKind.ANGLES: "Joint angles (q1, q2)",
}
#: The objectNames of the two number fields of each choice, their labels and unit.
FIELD_NAMES: dict[StartKind, tuple[str, str]] = {
    StartKind.OFFSET: ("startDxEdit", "startDyEdit"),
    StartKind.ANGLES: ("startQ1Edit", "startQ2Edit"),
}
FIELD_LABELS: dict[str, str] = {"startDxEdit": "δx0", "startDyEdit": "δy0", "startQ1Edit": "q1", "startQ2Edit": "q2"}
UNITS: dict[StartKind, str] = {StartKind.OFFSET: "m", StartKind.ANGLES: "rad"}
# Under parameters/ in QSettings.
SETTINGS_KEYS = ("start_kind", "start_dx0", "start_dy0", "start_q1", "start_q2")


@dataclass(frozen=True)
class StartChoice:
    """The start-pose choice and the text of its four number fields (each choice keeps its own two)."""

    kind: StartKind = StartKind.PATH
    offset: tuple[str, str] = ("0.05", "-0.03")
    q: tuple[str, str] = ("0.3", "-1.2")

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", StartKind(self.kind))
        object.__setattr__(self, "offset", (str(self.offset[0]), str(self.offset[1])))
        object.__setattr__(self, "q", (str(self.q[0]), str(self.q[1])))

    @classmethod
    def of(cls, pose: StartPose | None) -> StartChoice:
        """The choice that makes ``pose`` (``None``: on the path); numbers written so they read back bit for bit."""
        if pose is None:
            return cls()
        if pose.offset is not None:
            return cls(StartKind.OFFSET, offset=(repr(pose.offset[0]), repr(pose.offset[1])))
        assert pose.q is not None
        return cls(StartKind.ANGLES, q=(repr(pose.q[0]), repr(pose.q[1])))

    def texts(self) -> dict[str, str]:
        """The text of each number field, by objectName."""
        return dict(
            zip(FIELD_NAMES[StartKind.OFFSET] + FIELD_NAMES[StartKind.ANGLES], self.offset + self.q, strict=True)
        )

    def pose(self) -> StartPose | None:
        """What core is given: ``None`` on the path (or while a field is invalid: Run is refused then)."""
        if self.kind is StartKind.PATH:
            return None
        values = [parse_number(text) for text in (self.offset if self.kind is StartKind.OFFSET else self.q)]
        if any(value is None for value in values):
            return None
        pair = (float(values[0]), float(values[1]))  # type: ignore[arg-type]  # None excluded above
        return StartPose(offset=pair) if self.kind is StartKind.OFFSET else StartPose(q=pair)

    def keywords(self) -> StartKeywords:
        """``start_offset`` or ``start_q`` for core's simulators; none on the path."""
        pose = self.pose()
        return {} if pose is None else pose.keywords()

    def settings(self) -> dict[str, str]:
        """The values QSettings keeps, under :data:`SETTINGS_KEYS`."""
        return dict(zip(SETTINGS_KEYS, (str(self.kind), *self.offset, *self.q), strict=True))

    @classmethod
    def from_settings(cls, value: Callable[[str, str], object]) -> StartChoice:
        """Read back :meth:`settings` through ``value(key, default)``; an unknown choice is a start on the path."""
        default = cls().settings()
        texts = [str(value(key, default[key])) for key in SETTINGS_KEYS]
        kind = StartKind(texts[0]) if texts[0] in set(StartKind) else StartKind.PATH
        return cls(kind, (texts[1], texts[2]), (texts[3], texts[4]))


def parse_number(text: str) -> float | None:
    """A finite number typed as ``0.05``, ``-3e-2`` or a formula of numbers such as ``pi/4``; ``None`` if not one."""
    text = text.strip()
    value: float | None
    try:
        value = float(text)
    except ValueError:
        value = _formula_value(text)
    return value if value is not None and math.isfinite(value) else None


def _formula_value(text: str) -> float | None:
    try:
        # t is NaN here, so a formula of t comes out not finite and is refused.
        return float(evaluate_expression(text, np.array([math.nan]), "start")[0])
    except SimulationError:
        return None


def start_problems(
    choice: StartChoice, arm: Arm | None, elbow: Elbow, reference: Reference | None = None
) -> dict[str, str]:
    """Why the start pose cannot be used, by field objectName: a field that is not a number, a singular pose,
    or (when the first reference point is known) a start point outside the ring. Empty when it can be."""
    if choice.kind is StartKind.PATH:
        return {}
    names = FIELD_NAMES[choice.kind]
    unit = UNITS[choice.kind]
    problems = {
        name: f"{FIELD_LABELS[name]} = {text.strip()!r} is not a finite number: type one in {unit}, e.g. "
        f"{'0.05' if choice.kind is StartKind.OFFSET else '-1.2 or -pi/3'}."
        for name, text in zip(names, choice.offset if choice.kind is StartKind.OFFSET else choice.q, strict=True)
        if parse_number(text) is None
    }
    pose = choice.pose()
    if problems or pose is None or arm is None:
        return problems
    if pose.q is not None:
        singular = singular_start(pose, pose.q[1])
        if singular is None:
            return {}
        return {names[1]: f"{singular.code}: {singular.message} Choose q2 away from 0 and ±π, e.g. -1.2."}
    return _offset_problems(pose, arm, elbow, reference, names)


def _offset_problems(
    pose: StartPose, arm: Arm, elbow: Elbow, reference: Reference | None, names: tuple[str, str]
) -> dict[str, str]:
    """An offset can be judged only from a known first point (a given signal's; a stroke's is known at Run)."""
    if reference is None or not len(reference):
        return {}
    x0, y0 = float(reference.x[0]), float(reference.y[0])
    if not arm.reachable(x0, y0):
        return {}  # the reference's own first point is the problem, which its run reports
    error = start_error(arm, x0, y0, elbow, pose)
    return {} if error is None else dict.fromkeys(names, f"{error.code}: {error.message}")


def start_error(arm: Arm, x0: float, y0: float, elbow: Elbow, pose: StartPose | None) -> SimulationError | None:
    """Why a run whose first reference point is ``(x0, y0)`` cannot start at ``pose``, as its run would say it:
    FIRST_POINT_NOT_REACHABLE_ERROR for an offset start point outside the ring, SINGULAR_CONFIGURATION_ERROR for a
    singular pose; ``None`` when it can (or starts on its path)."""
    if pose is None:
        return None
    try:
        q = start_angles(arm, x0, y0, elbow, pose)
    except SimulationError as error:
        return error
    return singular_start(pose, q[1])


def start_tip(arm: Arm, x0: float, y0: float, pose: StartPose) -> tuple[float, float]:
    """Where the tip is asked to start for a first reference point ``(x0, y0)``: the point moved by the offset,
    or the tip at the joint angles."""
    if pose.offset is not None:
        return x0 + pose.offset[0], y0 + pose.offset[1]
    assert pose.q is not None
    x, y = arm.forward(*pose.q)
    return float(x), float(y)
