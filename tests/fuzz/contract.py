"""The contract every fuzzed call must keep: finite results, or a SimulationError with a documented code."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from core import COLUMNS, ERROR_CLASSES, Reference, RunResult, SimulationError
from core.vocabulary import RunStatus

#: The codes core documents: one exception class each.
DOCUMENTED_CODES: frozenset[str] = frozenset(ERROR_CLASSES)


class Refused:
    """What a call that raised a documented error returns instead of a value."""

    def __init__(self, error: SimulationError) -> None:
        self.error = error
        self.code = error.code

    def __repr__(self) -> str:
        return f"Refused({self.error})"


def assert_documented(error: SimulationError, extra_codes: Iterable[str] = ()) -> None:
    """``error`` has a documented code, the class of that code, a message, and a finite partial run if any."""
    codes = DOCUMENTED_CODES | frozenset(extra_codes)
    assert error.code in codes, f"undocumented code {error.code!r}: {error}"
    if error.code in ERROR_CLASSES:
        assert isinstance(error, ERROR_CLASSES[error.code]), f"{type(error).__name__} carries {error.code}"
    assert isinstance(error.message, str) and error.message, f"{type(error).__name__} without a message"
    assert str(error).startswith(f"{error.code}: ")
    if error.partial is not None:
        assert isinstance(error.partial, RunResult), f"partial is {type(error.partial).__name__}"
        assert_finite_run(error.partial)


def outcome(call: Callable[..., Any], *args: Any, extra_codes: Iterable[str] = (), **kwargs: Any) -> Any:
    """``call(*args, **kwargs)``: its value, or :class:`Refused` for a documented error; anything else propagates."""
    try:
        return call(*args, **kwargs)
    except SimulationError as error:
        assert_documented(error, extra_codes)
        return Refused(error)


def folder_state(folder: Path) -> dict[str, bytes]:
    """Every file of ``folder`` (not below it) and its bytes."""
    return {entry.name: Path(entry.path).read_bytes() for entry in os.scandir(folder) if entry.is_file()}


def assert_left_intact(before: dict[str, bytes], folder: Path) -> None:
    """A refused or failed write left ``folder`` as it was: the same files, same bytes, no temporary file."""
    after = folder_state(folder)
    assert sorted(after) == sorted(before), f"files changed: {sorted(set(after) ^ set(before))}"
    for name, data in before.items():
        assert after[name] == data, f"{name} was changed by a write that failed"


def refused(value: object) -> bool:
    """True when :func:`outcome` gave a documented error rather than a value."""
    return isinstance(value, Refused)


def assert_finite(*values: Any) -> None:
    """Every value is a finite float (or an array of them)."""
    for value in values:
        array = np.asarray(value)
        assert array.dtype.kind == "f", f"not floats: {array.dtype}"
        assert np.all(np.isfinite(array)), f"not finite: {value!r}"


def assert_finite_run(run: object, increasing: bool = False) -> None:
    """``run`` is a RunResult with seven float64 columns of one length, all finite, and a known status."""
    assert isinstance(run, RunResult), f"not a RunResult: {type(run).__name__}"
    sizes = set()
    for name in COLUMNS:
        column = getattr(run, name)
        assert isinstance(column, np.ndarray) and column.dtype == np.float64 and column.ndim == 1, name
        assert np.all(np.isfinite(column)), f"column {name} is not finite: {column[~np.isfinite(column)][:3]}"
        sizes.add(column.size)
    assert len(sizes) == 1, f"columns differ in length: {sizes}"
    assert isinstance(run.status, RunStatus)
    if increasing and run.t.size >= 2:
        assert np.all(run.t[1:] > run.t[:-1]), "times do not increase"
    with np.errstate(all="ignore"):  # the test's own arithmetic: a warning here is no finding
        assert np.isfinite(run.max_error) and np.isfinite(run.duration)


def assert_finite_reference(reference: object) -> None:
    """A reference made by a builder: t, x, y, vx, vy finite and of one length, t increasing, h finite and > 0."""
    assert isinstance(reference, Reference)
    n = len(reference)
    assert n >= 1
    for name in ("t", "x", "y", "vx", "vy"):
        column = getattr(reference, name)
        assert column.shape == (n,), name
        assert np.all(np.isfinite(column)), f"reference.{name} is not finite"
    assert np.isfinite(reference.h) and reference.h > 0
    if n >= 2:
        assert np.all(reference.t[1:] > reference.t[:-1]), "reference times do not increase"
