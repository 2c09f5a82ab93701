"""Every error code the core raises, each provoked by a real bad input, with a message a user can act on."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import pytest

from core import (
    ERROR_CLASSES,
    LiveSimulator,
    Reference,
    SimulationError,
    read_csv,
    simulate,
    write_csv,
)
from tests.common import ARM


def live_leaving_the_ring() -> None:
    live = LiveSimulator(ARM, vmax=10.0, h=0.001)
    live.start(0.0, 1.0, 0.0)
    live.push(0.5, 2.5, 0.0)
    live.advance_to(0.5)


def bad_csv(tmp_path: Path) -> None:
    path = tmp_path / "ref.csv"
    path.write_text("t,x,y\n0,1,0\n0.1,1\n", encoding="utf-8")
    Reference.from_csv(path)


CASES: dict[str, Callable[[Path], object]] = {
    "ARG_ERROR": lambda tmp: Reference.from_expression("t", "t", 0.0, 1.0, -0.1),
    "FIRST_POINT_NOT_REACHABLE_ERROR": lambda tmp: simulate(
        ARM, Reference.from_samples([2.1, 1.0], [0.0, 0.0], h=0.1), vmax=100.0
    ),
    "INFINITE_SIGNAL_ERROR": lambda tmp: Reference.from_samples([1.0, math.inf], [0.0, 0.0], h=0.1),
    "INVALID_INPUT_SIZE_ERROR": lambda tmp: Reference.from_samples([1.0] * 3, [0.0] * 3, h=0.1, tmax=0.3),
    "POINT_NOT_REACHABLE_ERROR": lambda tmp: live_leaving_the_ring(),
    "MAX_SPEED_EXCEEDED_ERROR": lambda tmp: simulate(
        ARM, Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1, 0.001), vmax=0.5
    ),
    "SINGULAR_CONFIGURATION_ERROR": lambda tmp: simulate(
        ARM, Reference.from_samples([0.2, 0.25], [0.0, 0.0], h=0.1), vmax=1.0
    ),
    "EXPRESSION_ERROR": lambda tmp: Reference.from_expression("().__class__", "t", 0.0, 1.0, 0.1),
    "FILE_FORMAT_ERROR": bad_csv,
    "FILE_ERROR": lambda tmp: write_csv(tmp / "missing" / "out.csv", []),
}


@pytest.mark.parametrize("code", sorted(CASES))
def test_each_code_from_a_real_bad_input(code: str, tmp_path: Path) -> None:
    with pytest.raises(SimulationError) as caught:
        CASES[code](tmp_path)
    error = caught.value
    assert error.code == code
    assert type(error) is ERROR_CLASSES[code]
    assert str(error) == f"{code}: {error.message}"
    assert error.message.rstrip().endswith(".")
    assert len(error.message) > 30  # a sentence, not a bare code


def test_read_csv_missing_is_file_error(tmp_path: Path) -> None:
    with pytest.raises(SimulationError) as caught:
        read_csv(tmp_path / "none.csv")
    assert caught.value.code == "FILE_ERROR"


def test_every_code_has_its_class() -> None:
    expected = {
        "ARG_ERROR",
        "MODE_ERROR",
        "PLOT_MODE_ERROR",
        "FIRST_POINT_NOT_REACHABLE_ERROR",
        "INFINITE_SIGNAL_ERROR",
        "INVALID_INPUT_SIZE_ERROR",
        "POINT_NOT_REACHABLE_ERROR",
        "MAX_SPEED_EXCEEDED_ERROR",
        "SINGULAR_CONFIGURATION_ERROR",
        "EXPRESSION_ERROR",
        "FILE_FORMAT_ERROR",
        "FILE_ERROR",
    }
    assert expected <= set(ERROR_CLASSES)
    for code, cls in ERROR_CLASSES.items():
        assert cls.code == code and issubclass(cls, SimulationError)


def test_session_from_json_of_anything_but_text_is_arg_error() -> None:
    # A regression found by the fuzz tests: AttributeError ('int' object has no attribute 'strip').
    from core.session import session_from_json

    with pytest.raises(SimulationError) as caught:
        session_from_json(10**400)  # type: ignore[arg-type]
    assert caught.value.code == "ARG_ERROR"


def test_session_records_of_absurd_size_are_arg_error() -> None:
    # Regressions found by the fuzz tests: OverflowError formatting the count, RuntimeWarning in np.subtract.
    from core.session import RecordedOutcome, RunRecord

    with pytest.raises(SimulationError, match="more than 1e308 samples") as caught:
        RecordedOutcome(10**400, 0.0, 0.0, "ok")  # type: ignore[arg-type]
    assert caught.value.code == "ARG_ERROR"
    huge = 1.7976931348623157e308
    with pytest.raises(SimulationError, match="inf samples"):
        # Three samples: the last alone may lie beyond the cap (the sample that ended a live run there).
        RunRecord.live([[-huge, 1.0, 0.0], [0.0, 1.0, 0.0], [huge, 1.0, 0.0]], l1=1.0, l2=0.8, vmax=1.0, h=0.01)
