"""Checks of the fields of a record read from a file or built by the window: each bad value named by its dotted path."""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from enum import StrEnum
from typing import TypeVar

import numpy as np

from core.checks import length_problem, number_problem, shown
from core.errors import ArgError
from core.law import DampedLeastSquares, JacobianTranspose, Law, ResolvedRate, is_law, parse_law
from core.vocabulary import FloatArray

# A guard against corrupted files asking for absurd runs (tmax = 1e300): the arrays of a run
# this long would need several gigabytes, so a session never describes one.
MAX_RUN_SAMPLES = 100_000_000
Choice = TypeVar("Choice", bound=StrEnum)


class InvalidField(ArgError):
    """A bad value, with the dotted path of the field that holds it.

    It is an ARG_ERROR when the GUI builds a record from bad values; reading a session
    prefixes the path inside the file and turns it into FILE_FORMAT_ERROR.
    """

    def __init__(self, field_path: str, reason: str) -> None:
        self.field_path = field_path
        self.reason = reason
        super().__init__(f"{field_path} {reason}" if field_path else reason)


@contextmanager
def within(prefix: str) -> Iterator[None]:
    """Prefix the field path of any invalid value found inside the block (``runs[2]`` + ``.l1``)."""
    try:
        yield
    except InvalidField as error:
        path = error.field_path
        joined = prefix if not path else (f"{prefix}{path}" if path.startswith("[") else f"{prefix}.{path}")
        raise InvalidField(joined, error.reason) from None


def number(value: object, name: str, *, positive: bool = False) -> float:
    """A finite number (greater than 0 when ``positive``), by :func:`core.checks.number_problem`."""
    problem = number_problem(value, positive=positive)
    if problem is not None:
        raise InvalidField(name, problem)
    return float(value)  # type: ignore[arg-type]  # number_problem made sure it is a real number


def length(value: object, name: str) -> float:
    """A link length, as :func:`core.checks.length_problem` allows it."""
    problem = length_problem(value)
    if problem is not None:
        raise InvalidField(name, problem)
    return float(value)  # type: ignore[arg-type]  # length_problem made sure it is a real number


def optional_number(value: object, name: str, *, positive: bool = False) -> float | None:
    """:func:`number`, or ``None`` for ``None``."""
    return None if value is None else number(value, name, positive=positive)


def count(value: object, name: str) -> int:
    """A whole number, not negative."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidField(name, f"must be a whole number, found {shown(value)}.")
    if int(value) < 0:
        raise InvalidField(name, f"must not be negative, found {shown(value)}.")
    return int(value)


def text(value: object, name: str) -> str:
    """A string."""
    if not isinstance(value, str):
        raise InvalidField(name, f"must be text, found {shown(value)}.")
    return value


def choice(value: object, name: str, choices: type[Choice]) -> Choice:
    """A member of the enum ``choices``, given by its value."""
    word = text(value, name)
    try:
        return choices(word)
    except ValueError:
        allowed = ", ".join(member.value for member in choices)
        raise InvalidField(name, f"must be one of {allowed}; found {word!r}.") from None


def law(value: object, name: str) -> Law:
    """A built-in control law, given as its text form (``"dls:0.05"``) or as a law: what a session file can keep."""
    try:
        chosen = parse_law(value if is_law(value) else text(value, name))
    except InvalidField:
        raise
    except ArgError as error:
        raise InvalidField(name, f"is not a law: {error.message}") from None
    if not isinstance(chosen, (ResolvedRate, DampedLeastSquares, JacobianTranspose)):
        raise InvalidField(name, f"is a law of the caller's own ({shown(chosen)}), which a record cannot keep.")
    return chosen


def flag(value: object, name: str) -> bool:
    """``True`` or ``False``."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidField(name, f"must be true or false, found {shown(value)}.")
    return bool(value)


def samples(value: object, name: str) -> FloatArray:
    """A read-only float64 vector of finite numbers, from a list (a file) or an array (the GUI)."""
    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise InvalidField(name, f"must be a list of numbers, found an array of shape {value.shape}.")
        if value.dtype.kind not in "fiu":
            raise InvalidField(name, f"must hold numbers, found an array of {value.dtype}.")
        # Already frozen (a reference's own samples): shared, so a record holds no second copy of them.
        frozen = value.dtype == np.float64 and not value.flags.writeable
        array = value if frozen else np.array(value, dtype=np.float64)
    elif isinstance(value, (list, tuple)):
        for index, item in enumerate(value):
            problem = number_problem(item)
            if problem is not None:
                raise InvalidField(f"{name}[{index}]", problem)
        array = np.array(value, dtype=np.float64)
    elif isinstance(value, (str, bytes, dict)) or not isinstance(value, Sequence):
        raise InvalidField(name, f"must be a list of numbers, found {shown(value)}.")
    else:
        return samples(list(value), name)
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        index = int(bad[0])
        raise InvalidField(f"{name}[{index}]", f"must be a finite number, found {float(array[index])!r}.")
    array.setflags(write=False)
    return array


def same_length(name: str, **arrays: FloatArray) -> int:
    """The common length of ``arrays`` (at least 1)."""
    lengths = {key: array.size for key, array in arrays.items()}
    if len(set(lengths.values())) > 1:
        described = ", ".join(f"{key} has {length}" for key, length in lengths.items())
        raise InvalidField(name, f"must hold lists of the same length: {described}.")
    length = next(iter(lengths.values()))
    if length == 0:
        raise InvalidField(name, "must hold at least one sample.")
    return length


def increasing(values: FloatArray, name: str, *, strictly: bool) -> None:
    """Each value after (or, not strictly, not before) the previous one."""
    with np.errstate(over="ignore"):  # neighbours at both ends of the float range: an infinite step, in order
        steps = np.diff(values)
    bad = np.flatnonzero(steps <= 0.0 if strictly else steps < 0.0)
    if bad.size:
        index = int(bad[0]) + 1
        order = "increase" if strictly else "not decrease"
        raise InvalidField(
            f"{name}[{index}]",
            f"must {order} from one sample to the next: {float(values[index])!r} follows {float(values[index - 1])!r}.",
        )


def run_length(samples_needed: float, name: str) -> None:
    """At most :data:`MAX_RUN_SAMPLES` samples."""
    if samples_needed > MAX_RUN_SAMPLES:
        try:
            about = f"about {float(samples_needed):.3g}"
        except OverflowError:  # a count beyond the floats (a corrupted file)
            about = "more than 1e308"
        raise InvalidField(
            name, f"describes a run of {about} samples, more than the {MAX_RUN_SAMPLES:,} a session may hold."
        )


def equal_fields(left: object, right: object) -> bool:
    """Field-by-field equality of two dataclasses where numpy arrays compare by value (exactly)."""
    if type(left) is not type(right) or not dataclasses.is_dataclass(left):
        return False
    for item in dataclasses.fields(left):
        a, b = getattr(left, item.name), getattr(right, item.name)
        if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
            if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and np.array_equal(a, b)):
                return False
        elif a != b:
            return False
    return True
