"""One vocabulary (string enums whose values are the file and API strings) and one checker of numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from core import ERROR_CLASSES, ArgError, Arm, Elbow, LiveSimulator, Mode, PlotMode, Reference, RunStatus, Solver
from core.checks import checked_choice, length_problem, number_problem, positive_number, shown
from core.session import DEFAULT_PARAMETERS


def test_the_run_statuses_are_ok_stopped_and_every_error_code():
    assert set(RunStatus) == {RunStatus.OK, RunStatus.STOPPED, *ERROR_CLASSES}
    assert all(ERROR_CLASSES[code].code == code for code in ERROR_CLASSES)
    assert [status for status in RunStatus if not status.failed] == [RunStatus.OK, RunStatus.STOPPED]


def test_the_values_are_the_files_and_the_originals_api_strings():
    assert [mode.value for mode in Mode] == ["OFFLINE_GIVEN", "OFFLINE_MANUAL", "ONLINE"]
    assert [mode.value for mode in PlotMode] == ["NO_PLOT", "PLOT_NO_LINKS", "PLOT_WITH_LINKS"]
    assert (Solver.RK4 == "rk4", Elbow.UP == "up", f"{Mode.LIVE}", str(RunStatus.OK)) == (True, True, "ONLINE", "ok")
    assert DEFAULT_PARAMETERS["mode"] == "OFFLINE_GIVEN" and DEFAULT_PARAMETERS["edge"] == "stop"


@pytest.mark.parametrize(
    ("value", "problem"),
    [
        (1.0, None),
        (3, None),
        (np.float32(0.5), None),
        (0.0, "must be greater than 0 m, found 0."),
        (1e-7, "must be at least 1e-06 m, found 1e-07."),
        (1e200, "must be at most 1e+06 m, found 1e+200."),
        (-2, "must be greater than 0 m, found -2."),
        (math.nan, "must be a finite number, found nan."),
        (math.inf, "must be a finite number, found inf."),
        (10**400, "is too large to be a number."),
        (True, "must be a number, found true."),
        ("1.5", "must be a number, found the text '1.5'."),
        (None, "must be a number, found null."),
        ([1.0], "must be a number, found a list."),
    ],
)
def test_number_problem_names_what_is_wrong_in_words(value, problem):
    assert length_problem(value) == problem
    if problem is None or "at least" in problem or "at most" in problem:
        assert number_problem(value, positive=True, unit="m") is None


def test_every_layer_uses_the_same_checker_and_the_same_words():
    for call in (lambda: Arm(0.0, 1.0), lambda: positive_number("l1", 0.0, "m")):
        with pytest.raises(ArgError) as caught:
            call()
        assert caught.value.message == "l1 must be greater than 0 m, found 0."
    with pytest.raises(ArgError, match="vmax must be a finite number"):
        LiveSimulator(Arm(1.0, 0.8), vmax=math.nan, h=0.01)
    with pytest.raises(ArgError, match="h must be greater than 0 s"):
        Reference.from_samples([1.0], [0.0], h=-1.0)
    with pytest.raises(ArgError, match="is too large to be a number"):
        Arm(1.0, 10**400)


def test_a_bad_choice_is_an_arg_error_listing_the_choices():
    """A good one is its enum member; the error says what it got, the text or the type."""
    assert checked_choice("solver", "euler", Solver) is Solver.EULER
    with pytest.raises(ArgError, match="solver must be one of rk4, euler; got the text 'rk5'"):
        checked_choice("solver", "rk5", Solver)
    with pytest.raises(ArgError, match="got ndarray"):
        checked_choice("solver", np.array(["rk4", "euler"]), Solver)


def test_shown_keeps_messages_short_whatever_the_value():
    assert shown(10**400) == "an integer of 401 digits"
    assert len(shown("x" * 1000)) < 60
