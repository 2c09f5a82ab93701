"""The given signal built and checked last, kept by its inputs: a panel edit that changes none of them costs nothing.

Building a given signal from its formulas and checking it against the arm are O(samples)
(72 ms at 1e6 samples, issue 11); every edit in the panel revalidates, and most edits (the
gain, the solver, the plot mode, the speed) change neither the signal nor its check.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

Value = TypeVar("Value")


def exact_key(*values: object) -> tuple[Hashable, ...]:
    """A key telling apart values a run tells apart: -0.0 from 0.0 (their samples differ in sign), and 1 from 1.0."""
    return tuple((type(value).__name__, repr(value)) for value in values)


class LastResult(Generic[Value]):
    """Remembers the value made for the last key; the same key again returns it without calling ``make``.

    One entry is enough: an edit changes the inputs from the last ones, and the last ones
    are what the panel shows. ``made`` counts the calls of ``make`` (what the tests watch).
    """

    def __init__(self) -> None:
        self._key: tuple[Hashable, ...] | None = None
        self._value: Value | None = None
        # Inputs compared by identity (a loaded reference) are held here, so their ids stay theirs.
        self._held: tuple[object, ...] = ()
        self.made = 0

    def get(self, key: tuple[Hashable, ...], make: Callable[[], Value], held: tuple[object, ...] = ()) -> Value:
        """The value for ``key``: the remembered one, or ``make()`` (remembered unless it raises)."""
        if self._key is not None and key == self._key:
            return self._value  # type: ignore[return-value]  # set together with the key
        value = make()
        self.made += 1
        self._key, self._value, self._held = key, value, held
        return value

    def forget(self) -> None:
        """Drop the remembered value (and what it holds)."""
        self._key, self._value, self._held = None, None, ()
