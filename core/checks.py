"""The one gate for what comes from outside (a user, a script, a file): numbers, lengths, choices and paths.

Every number a caller gives goes through :func:`number_problem`: a real number (never a
bool, a string, ``None`` or an array), finite, within the range asked for. What fails
becomes ARG_ERROR with a sentence naming the value, numbers shown with ``%g``.
"""

from __future__ import annotations

import math
import numbers
import os
from enum import StrEnum
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from core.errors import ArgError, FileError, SimulationError

Choice = TypeVar("Choice", bound=StrEnum)
# Longer integers are described, not printed: a message must stay a sentence.
_LONGEST_SHOWN_INTEGER = 15
# Numbers shown with a fixed count of decimals up to this size (a dozen characters); larger ones with %g.
_LARGEST_FIXED = 1e6
#: Link lengths the kinematics handle without overflow or loss of every digit (metres).
MIN_LENGTH, MAX_LENGTH = 1e-6, 1e6
#: The most samples one run may hold, wherever it is made (window, API, CLI, session, live):
#: about 560 MB for its seven columns.
MAX_RUN_SAMPLES = 10_000_000


def shown(value: object, places: int | None = None) -> str:
    """``value`` as a message or a label shows it: short, whatever its size; numbers with ``%g``.

    With ``places``, a real number gets that many decimals (a coordinate, ``2.10``) while it
    is below a million in size, and ``%g`` beyond: every value a user can give stays short.

    Example:
        >>> shown(-1.0), shown(1e200), shown(10**400), shown("one"), shown(2.1, places=2), shown(1e300, places=2)
        ('-1', '1e+200', 'an integer of 401 digits', "the text 'one'", '2.10', '1e+300')
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        digits = str(abs(int(value)))
        return str(int(value)) if len(digits) <= _LONGEST_SHOWN_INTEGER else f"an integer of {len(digits)} digits"
    if isinstance(value, numbers.Real):
        try:
            number = float(value)
        except OverflowError:  # a fraction or decimal beyond the floats
            return "a number too large for a float"
        if places is not None and abs(number) < _LARGEST_FIXED:
            return f"{number:.{places}f}"
        return f"{number:g}"
    if isinstance(value, str):
        return f"the text {value[:40]!r}"
    if value is None:
        return "null"
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, dict):
        return "an object"
    return f"{type(value).__name__} {value!r}"[:60]


def number_problem(
    value: object,
    *,
    positive: bool = False,
    unit: str = "",
    at_least: float | None = None,
    at_most: float | None = None,
) -> str | None:
    """Why ``value`` is not a usable number, as the rest of a sentence after its name; ``None`` when it is.

    Example:
        >>> number_problem(-2, positive=True, unit="m")
        'must be greater than 0 m, found -2.'
    """
    if type(value) is float:  # the common case, without the abstract-class check below
        number = value
    elif isinstance(value, bool) or not isinstance(value, numbers.Real):
        return f"must be a number, found {shown(value)}."
    else:
        try:
            number = float(value)
        except OverflowError:
            return "is too large to be a number."
    units = f" {unit}" if unit else ""
    if not math.isfinite(number):
        return f"must be a finite number, found {shown(number)}."
    if positive and not number > 0.0:
        return f"must be greater than 0{units}, found {shown(value)}."
    if at_least is not None and number < at_least:
        return f"must be at least {at_least:g}{units}, found {shown(number)}."
    if at_most is not None and number > at_most:
        return f"must be at most {at_most:g}{units}, found {shown(number)}."
    return None


def checked_number(
    name: str,
    value: object,
    *,
    positive: bool = False,
    unit: str = "",
    at_least: float | None = None,
    at_most: float | None = None,
) -> float:
    """``value`` as a float; ARG_ERROR naming ``name`` when :func:`number_problem` finds one."""
    problem = number_problem(value, positive=positive, unit=unit, at_least=at_least, at_most=at_most)
    if problem is not None:
        raise ArgError(f"{name} {problem}")
    return float(value)  # type: ignore[arg-type]  # number_problem made sure it is a real number


def real_number(name: str, value: object) -> float:
    """Any real number as a float, infinities and NaN included (a point that is then simply unreachable)."""
    if type(value) is float:
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ArgError(f"{name} must be a number, found {shown(value)}.")
    try:
        return float(value)
    except OverflowError:
        raise ArgError(f"{name} is too large to be a number.") from None


def number_array(name: str, values: object) -> np.ndarray[Any, np.dtype[np.float64]]:
    """Numbers of any shape (a scalar, a list, an array) as a float64 array, NaN and inf kept; ARG_ERROR for anything
    else: text, ``None``, booleans, complex numbers, ragged lists, integers too large for a float.

    Example:
        >>> number_array("q", [1, 2.5]).tolist()
        [1.0, 2.5]
    """
    if isinstance(values, np.ndarray) and values.dtype == np.float64:  # the common case, as it is
        return values
    try:
        array = np.asarray(values)
    except (TypeError, ValueError, OverflowError):  # ragged nesting, or a value numpy cannot hold
        raise ArgError(f"{name} must be numbers, found {shown(values)}.") from None
    if array.dtype.kind not in "fiu":
        found = f"an array of {array.dtype}" if isinstance(values, np.ndarray) else shown(values)
        raise ArgError(f"{name} must be numbers, found {found}.")
    with np.errstate(over="ignore"):  # a float128 beyond the float range becomes inf, as a float would
        return array.astype(np.float64)


def whole_number(name: str, value: object, *, at_least: int | None = None) -> int:
    """An integer (a count, an index: an int or a numpy integer, not a bool), else ARG_ERROR naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ArgError(f"{name} must be a whole number, found {shown(value)}.")
    number = int(value)
    if at_least is not None and number < at_least:
        raise ArgError(f"{name} must be at least {at_least}, found {shown(number)}.")
    return number


def positive_number(name: str, value: object, unit: str = "") -> float:
    """A finite number greater than 0 (a step, a speed, a gain), else ARG_ERROR naming ``name``."""
    return checked_number(name, value, positive=True, unit=unit)


def finite_number(name: str, value: object) -> float:
    """A finite number (a time), else ARG_ERROR naming ``name``."""
    return checked_number(name, value)


def number_pair(name: str, value: object, parts: tuple[str, str], unit: str = "") -> tuple[float, float]:
    """Two finite numbers (a tuple, a list or a vector of two), else ARG_ERROR naming ``name`` and the bad part.

    Example:
        >>> number_pair("start_offset", [0.05, 0], ("dx0", "dy0"), "m")
        (0.05, 0.0)
    """
    items: list[object] = []
    if isinstance(value, np.ndarray) and value.ndim == 1:
        items = value.tolist()
    elif isinstance(value, (tuple, list)):
        items = list(value)
    if len(items) != 2:
        raise ArgError(f"{name} must be a pair of numbers ({parts[0]}, {parts[1]}), found {shown(value)}.")
    first, second = items
    return (
        checked_number(f"{name} {parts[0]}", first, unit=unit),
        checked_number(f"{name} {parts[1]}", second, unit=unit),
    )


def length_problem(value: object) -> str | None:
    """Why ``value`` is not a link length: :func:`number_problem` within :data:`MIN_LENGTH` to :data:`MAX_LENGTH`."""
    problem = number_problem(value, positive=True, unit="m")
    if problem is None:
        problem = number_problem(value, unit="m", at_least=MIN_LENGTH, at_most=MAX_LENGTH)
    return problem


def link_length(name: str, value: object) -> float:
    """A link length in metres, from :data:`MIN_LENGTH` to :data:`MAX_LENGTH`, else ARG_ERROR naming ``name``."""
    problem = length_problem(value)
    if problem is not None:
        raise ArgError(f"{name} {problem}")
    return float(value)  # type: ignore[arg-type]  # length_problem made sure it is a real number


def run_size_problem(samples: float) -> str | None:
    """Why a run of ``samples`` samples cannot be made (more than :data:`MAX_RUN_SAMPLES`), or ``None``."""
    if not samples <= MAX_RUN_SAMPLES:  # NaN included
        return (
            f"a run of {shown(samples)} samples, more than the {MAX_RUN_SAMPLES:,} one run may hold: "
            "raise h or shorten the run"
        )
    return None


def checked_choice(name: str, value: object, choices: type[Choice], error: type[SimulationError] = ArgError) -> Choice:
    """``value`` as a member of the enum ``choices`` (by its value); ``error`` (ARG_ERROR) listing them otherwise."""
    if isinstance(value, choices):
        return value
    if isinstance(value, str):
        try:
            return choices(value)
        except ValueError:
            pass
    allowed = ", ".join(member.value for member in choices)
    raise error(f"{name} must be one of {allowed}; got {shown(value)}.")


def file_path(value: object, what: str = "file") -> Path:
    """A path to read or write: text or a path object, not empty, without a NUL byte; FILE_ERROR otherwise."""
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    if isinstance(value, bytes):
        raise FileError(f"The {what} path must be text, not bytes.")
    if not isinstance(value, str):
        raise FileError(f"The {what} path must be text, found {shown(value)}.")
    if not value or "\0" in value:
        problem = "is empty" if not value else "holds a NUL character"
        raise FileError(f"The {what} path {value[:60]!r} {problem}: choose another path.")
    return Path(value)
