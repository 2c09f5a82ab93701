"""The panel's start pose without Qt: parsing as typed, the checks before Run, the pose core gets, settings and sessions."""

from __future__ import annotations

import math

import pytest

from app.model import WindowModel, session_mapping
from app.model.parameters import Parameters, validate
from app.model.start_choice import StartChoice, StartKind, parse_number, start_problems
from core import StartPose
from core.session import Session, session_from_json, session_to_json
from tests.common import ARM


@pytest.mark.parametrize(
    ("text", "value"),
    [("0.05", 0.05), (" -3e-2 ", -0.03), ("pi/4", math.pi / 4), ("-pi", -math.pi), ("nan", None), ("inf", None),
     ("", None), ("abc", None), ("t", None), ("1/0", None), ("0.1.2", None)],
)  # fmt: skip
def test_a_field_is_a_finite_number_or_a_formula_of_numbers(text: str, value: float | None) -> None:
    assert parse_number(text) == value


def test_the_pose_core_gets_and_texts_rebuilding_it_bit_for_bit() -> None:
    assert StartChoice().pose() is None and StartChoice().keywords() == {}
    offset = StartChoice(StartKind.OFFSET, offset=("0.05", "-0.03"))
    assert offset.pose() == StartPose(offset=(0.05, -0.03)) and offset.keywords() == {"start_offset": (0.05, -0.03)}
    assert StartChoice(StartKind.ANGLES, offset=("nan", "x")).pose() == StartPose(q=(0.3, -1.2))
    assert StartChoice(StartKind.ANGLES, q=("1", "")).pose() is None
    awkward = StartPose(q=(0.1 + 0.2, math.pi / 7))
    assert StartChoice.of(awkward).pose() == awkward and StartChoice.of(None) == StartChoice()


def test_settings_read_back_and_unreadable_ones_fall_back() -> None:
    choice = StartChoice(StartKind.ANGLES, ("0.01", "0"), ("pi/4", "-1"))
    stored = choice.settings()
    assert StartChoice.from_settings(lambda key, default: stored.get(key, default)) == choice
    assert StartChoice.from_settings(lambda key, default: "bogus" if key == "start_kind" else default) == StartChoice()


def test_checks_before_run_name_the_field_and_the_code() -> None:
    singular = start_problems(StartChoice(StartKind.ANGLES, q=("0.2", "pi")), ARM, "up")
    assert list(singular) == ["startQ2Edit"] and singular["startQ2Edit"].startswith("SINGULAR_CONFIGURATION_ERROR")
    assert "Choose q2 away from 0 and ±π" in singular["startQ2Edit"]
    # An offset is judged against the first point only when it is known (a given signal).
    far = StartChoice(StartKind.OFFSET, offset=("1.3", "0"))
    assert start_problems(far, ARM, "up") == {}
    given = validate(Parameters(start=far))
    assert set(given.problems) == {"startDxEdit", "startDyEdit"}
    assert given.problems["startDxEdit"].startswith("FIRST_POINT_NOT_REACHABLE_ERROR: The start point")
    assert validate(Parameters(mode="OFFLINE_MANUAL", start=far)).problems == {}


def test_the_model_records_the_start_and_a_session_keeps_it() -> None:
    """A session keeps the panel's start; a start on the path is not written, so such files read as before."""
    start = StartChoice(StartKind.OFFSET, offset=("0.02", "0.01"))
    model = WindowModel(Parameters(start=start, speed=math.inf, plot_mode="NO_PLOT"))
    record = session_mapping.given_record(model.parameters, model.given_reference, None)
    assert record.parameters.start == StartPose(offset=(0.02, 0.01))
    session = session_from_json(session_to_json(model.session()))
    assert session.parameters["start"] == StartPose(offset=(0.02, 0.01))
    assert session_mapping.panel_parameters(session.parameters).start.pose() == StartPose(offset=(0.02, 0.01))
    # A start on the path is written as before a start could be chosen, so such files read as before.
    assert "start" not in session_to_json(WindowModel().session()) and "start" not in Session().parameters
