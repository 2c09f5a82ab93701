"""The panel's law as the model holds it: its number checked, its stability judged, kept in settings and sessions."""

from __future__ import annotations

from dataclasses import replace

import pytest

from app.model import session_mapping
from app.model.law_choice import LawChoice, LawKind, law_line
from app.model.parameters import Parameters, validate
from core import ArgError, FileFormatError
from core.law import DampedLeastSquares, JacobianTranspose, ResolvedRate
from core.session import Session, session_from_json, session_to_json

DLS = LawChoice(LawKind.DAMPED, damping="0.05")
TRANSPOSE = LawChoice(LawKind.TRANSPOSE, alpha="20")


@pytest.mark.parametrize(
    ("choice", "law"),
    [(LawChoice(), ResolvedRate()), (DLS, DampedLeastSquares(0.05)), (TRANSPOSE, JacobianTranspose(20.0))],
)
def test_each_choice_is_its_law_and_reads_back_from_it(choice: LawChoice, law) -> None:
    assert choice.law() == law
    assert LawChoice.of(law).law() == law
    assert LawChoice.of(None) == LawChoice()


@pytest.mark.parametrize(
    ("choice", "field", "said"),
    [
        (replace(DLS, damping="abc"), "dampingEdit", "The damping λ must be a finite number, found the text 'abc'."),
        (replace(DLS, damping="-0.1"), "dampingEdit", "The damping λ must be at least 0 m, found -0.1."),
        (replace(TRANSPOSE, alpha="0"), "alphaEdit", "The transpose gain α must be greater than 0, found 0."),
    ],
)
def test_a_number_that_is_not_one_marks_its_field_and_stops_run(choice: LawChoice, field: str, said: str) -> None:
    validation = validate(Parameters(law=choice))
    assert validation.problems == {field: said} and not validation.ok
    assert choice.law() is None


def test_an_unchosen_laws_number_is_checked_only_by_compare() -> None:
    choice = LawChoice(LawKind.RESOLVED_RATE, damping="x", alpha="20")
    assert validate(Parameters(law=choice)).ok
    with pytest.raises(ArgError) as raised:
        choice.every_law()
    assert "Compare the three laws runs damped least squares with the panel's number" in raised.value.message
    assert (
        "found the text 'x'" in raised.value.message and "Choose Damped least squares under Law" in raised.value.message
    )
    assert LawChoice().every_law() == (ResolvedRate(), DampedLeastSquares(0.05), JacobianTranspose(20.0))


def test_the_stability_warning_is_the_chosen_laws_judgement() -> None:
    # K h = 3 is beyond RK4's 2.785 for resolved rate and damped least squares, marked at the gain.
    for choice in (LawChoice(), DLS):
        warnings = validate(Parameters(gain=3000.0, h=0.001, law=choice)).warnings
        assert (
            list(warnings) == ["gainSpin"] and "Gain K × h = 3 is beyond RK4's stability limit" in warnings["gainSpin"]
        )
    # The transpose law at K = 10 is judged by α K |J|² h = 100 · 10 · ((1.8)² + 0.8²) · 0.001 = 3.88: marked at α.
    warnings = validate(Parameters(gain=10.0, h=0.001, law=replace(TRANSPOSE, alpha="100"))).warnings
    assert list(warnings) == ["alphaEdit"]
    assert "The transpose law's α K |J|² × h = 3.88 is beyond RK4's stability limit" in warnings["alphaEdit"]
    assert validate(Parameters(gain=10.0, h=0.001, law=TRANSPOSE)).warnings == {}


def test_settings_keep_each_laws_number() -> None:
    choice = LawChoice(LawKind.TRANSPOSE, damping="0.2", alpha="7.5")
    stored = choice.settings()
    assert LawChoice.from_settings(lambda key, default: stored.get(key, default)) == choice
    assert LawChoice.from_settings(lambda key, default: "newton" if key == "law_kind" else default) == LawChoice()


def test_a_session_writes_the_panels_law_only_if_not_default() -> None:
    parameters = Parameters(law=DLS)
    values = session_mapping.session_parameters(parameters)
    assert values["law"] == DampedLeastSquares(0.05)
    text = session_to_json(Session(parameters=values))
    assert '"law": "dls:0.05"' in text
    opened = session_from_json(text)
    assert session_mapping.panel_parameters(opened.parameters).law == LawChoice(LawKind.DAMPED, damping="0.05")
    plain = session_to_json(Session(parameters=session_mapping.session_parameters(Parameters())))
    assert '"law"' not in plain  # as files were before the law was a choice, so they read as before
    assert session_mapping.panel_parameters(session_from_json(plain).parameters).law == LawChoice()


def test_a_session_with_an_unreadable_law_is_refused() -> None:
    text = session_to_json(Session(parameters=session_mapping.session_parameters(Parameters(law=DLS))))
    with pytest.raises(FileFormatError) as raised:
        session_from_json(text.replace('"dls:0.05"', '"dls:-1"'), "lesson.json")
    assert "parameters.law" in raised.value.message and "the damping λ must be at least 0" in raised.value.message


def test_every_run_record_carries_the_panels_law() -> None:
    record = session_mapping.run_parameters(Parameters(law=TRANSPOSE))
    assert record.law == JacobianTranspose(20.0)
    with pytest.raises(ArgError, match="the transpose gain α must be a finite number"):
        session_mapping.run_parameters(Parameters(law=replace(TRANSPOSE, alpha="")))


def test_the_overlay_names_the_law_and_its_command() -> None:
    assert law_line(ResolvedRate()) == "Resolved rate: dq/dt = J⁻¹u, u = ẋ* − Kδ (every law's command)"
    assert law_line(JacobianTranspose(20.0)) == "Transpose α = 20: dq/dt = αJᵀu, u = ẋ* − Kδ (every law's command)"
    assert law_line(None).startswith("The run does not record its law")
