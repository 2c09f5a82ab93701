"""Where a run starts: on its path (the default, no :class:`StartPose`), off it by an offset, or at given joint angles.

A run on its path starts at the inverse kinematics of its first reference point, so the
tracking error δ = x(q) − x* starts at zero; a start off the path lets the feedback term
−Kδ be seen at work, δ dying out as e^(−Kt).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TypedDict

from core.checks import number_pair
from core.errors import ArgError
from core.vocabulary import FloatArray

#: What a caller may give for a start: two numbers as a tuple, a list or a vector.
Pair = Sequence[float] | FloatArray


class StartKeywords(TypedDict, total=False):
    """The keyword a start off the path is given to the simulators by: one of the two, or neither (on the path)."""

    start_offset: tuple[float, float]
    start_q: tuple[float, float]


_OFFSET_PARTS = ("dx0", "dy0")
_Q_PARTS = ("q1", "q2")


@dataclass(frozen=True)
class StartPose:
    """A start off the path: the first reference point moved by ``offset = (dx0, dy0)`` (m), or joint angles ``q`` (rad).

    Exactly one of the two is set. Build one from the keywords of :func:`core.simulate` with :meth:`of`.

    Example:
        >>> StartPose.of(start_offset=(0.05, 0))
        StartPose(offset=(0.05, 0.0), q=None)
    """

    offset: tuple[float, float] | None = None
    q: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if (self.offset is None) == (self.q is None):
            raise ArgError("A start pose is an offset (start_offset) or joint angles (start_q): give exactly one.")
        if self.offset is not None:
            object.__setattr__(self, "offset", number_pair("start_offset", self.offset, _OFFSET_PARTS, "m"))
        if self.q is not None:
            object.__setattr__(self, "q", number_pair("start_q", self.q, _Q_PARTS, "rad"))

    @classmethod
    def of(cls, start_offset: Pair | None = None, start_q: Pair | None = None) -> StartPose | None:
        """The start the keywords ask for; ``None`` (on the path, as the original) when neither is given."""
        if start_offset is not None and start_q is not None:
            raise ArgError(
                "Give start_offset or start_q, not both: a run starts either off its first point by an offset "
                "or at given joint angles."
            )
        if start_offset is not None:
            return cls(offset=number_pair("start_offset", start_offset, _OFFSET_PARTS, "m"))
        if start_q is not None:
            return cls(q=number_pair("start_q", start_q, _Q_PARTS, "rad"))
        return None

    def keywords(self) -> StartKeywords:
        """The keyword that makes this start: ``{"start_offset": ...}`` or ``{"start_q": ...}``."""
        if self.offset is not None:
            return {"start_offset": self.offset}
        assert self.q is not None
        return {"start_q": self.q}

    def describe(self) -> str:
        """This start as a phrase for messages, e.g. ``offset (0.05, 0) m from the first point``."""
        if self.offset is not None:
            return f"offset ({self.offset[0]:g}, {self.offset[1]:g}) m from the first point"
        assert self.q is not None
        return f"joint angles (q1, q2) = ({self.q[0]:g}, {self.q[1]:g}) rad"
