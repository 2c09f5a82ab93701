"""The window's studies without Qt: the dialog's text as values, the panel's run as the base, and the shelf."""

from __future__ import annotations

from dataclasses import replace

import pytest

from app.model import WindowModel
from app.model.parameters import Parameters
from app.model.studies import (
    StepSizer,
    StudyShelf,
    make_study,
    runs_per_step,
    spans_decades,
    study_base,
    study_choices,
    study_tolerance,
    study_values,
)
from app.model.study_form import StudyForm
from core import ArgError, DampedLeastSquares, JacobianTranspose, Mode, Reference, ResolvedRate
from core.inputs import ExpressionInput, SamplesInput
from core.study import Study, StudyRun, linear_values


def test_the_range_and_the_list_become_values() -> None:
    assert study_values("1", "3", "3") == (1.0, 2.0, 3.0)
    assert study_values(" −2 ", "2", "2") == (-2.0, 2.0)  # a typographic minus is a minus
    assert study_values("x", "y", "z", "0.5; 1, 2e-3,") == (0.5, 1.0, 0.002)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        (("a", "2", "3"), "From: 'a' is not a number"),
        (("1", "inf", "3"), "To: 'inf' is not a finite number"),
        (("1", "2", "0"), "Count: '0' must be a whole number of runs from 1 to 10,000"),
        (("1", "2", "2.5"), "Count: '2.5' must be a whole number"),
        (("1", "2", "3", "1, two"), "Values (number 2): 'two' is not a number"),
        (("1", "2", "3", ",".join(["1"] * 10_001)), "10,001 values are more than a study's 10,000"),
    ],
)
def test_bad_text_names_the_field(fields: tuple[str, ...], message: str) -> None:
    with pytest.raises(ArgError) as caught:
        study_values(*fields)
    assert message in caught.value.message


def test_the_base_is_the_run_that_run_would_make() -> None:
    model = WindowModel(Parameters(gain=12.0, retime=True))
    base = study_base(model)
    assert base.mode is Mode.GIVEN and isinstance(base.input, ExpressionInput)
    assert base.parameters.gain == 12.0 and base.parameters.retime_vmax == model.parameters.vmax
    study = make_study(model, "vmax", (0.5, 2.0))
    assert study.record(1).parameters.retime_vmax == 2.0


def test_other_modes_and_bad_fields_are_refused_with_what_to_do() -> None:
    model = WindowModel(Parameters(mode=Mode.DRAWN))
    with pytest.raises(ArgError, match="switch the mode to Given signal"):
        study_base(model)
    model.set_parameters(replace(model.parameters, mode=Mode.GIVEN, x_expr="0.6*cos("))
    with pytest.raises(ArgError, match="Fix the panel first: "):
        study_base(model)


def test_a_loaded_file_keeps_its_h() -> None:
    model = WindowModel()
    reference = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.5, 0.01)
    model.use_reference(reference, "circle.csv")
    assert isinstance(study_base(model).input, SamplesInput)
    with pytest.raises(ArgError, match=r"Cannot study time step h \(s\): .*the file's own time step"):
        make_study(model, "h", (0.001,))
    assert len(make_study(model, "gain", (1.0, 2.0))) == 2


def test_the_shelf_keeps_every_study_and_says_when_they_change() -> None:
    shelf = StudyShelf()
    changes: list[int] = []
    shelf.changed.connect(lambda: changes.append(len(shelf.studies)))
    assert shelf.latest is None
    run = StudyRun(Study(study_base(WindowModel()), "gain", (1.0,)))
    run.step(1)
    first, second = run.record(), run.record()
    shelf.add(first)
    shelf.add(second)
    assert shelf.latest is second and changes == [1, 2]
    shelf.replace_all(())
    assert shelf.latest is None and changes == [1, 2, 0]


def test_steps_hold_about_the_same_samples() -> None:
    assert runs_per_step(1_101) == 181 and runs_per_step(10_000_000) == 1 and runs_per_step(0) >= 1


def test_the_tolerance_field_and_the_parameters_each_law_offers() -> None:
    assert study_tolerance(" 1e-3 ") == 0.001 and study_tolerance("  ") is None
    with pytest.raises(ArgError, match="Tolerance: 'small' is not a number"):
        study_tolerance("small")
    with pytest.raises(ArgError, match="Tolerance: the settling tolerance must be greater than 0"):
        study_tolerance("0")
    names = [name for name, _ in study_choices(ResolvedRate())]
    assert "damping" not in names and "alpha" not in names and names[0] == "gain"
    assert "damping" in dict(study_choices(DampedLeastSquares(0.1))) and "alpha" in dict(
        study_choices(JacobianTranspose(1))
    )


def test_log_axes_for_positive_values_over_a_decade() -> None:
    assert spans_decades([1.0, 10.5]) and not spans_decades([1.0, 10.0]) and not spans_decades([-1.0, 100.0])
    assert not spans_decades([]) and not spans_decades([0.0, 5.0])


def test_a_studys_fields_and_settings_are_checked() -> None:
    base = study_base(WindowModel())
    ranged = StudyForm.of_study(Study(base, "gain", linear_values(1, 100, 50), 0.001), "rms_error")
    assert (ranged.start, ranged.stop, ranged.count, ranged.listed) == ("1", "100", "50", "")
    assert ranged.tolerance == "0.001" and ranged.metric == "rms_error"
    listed = StudyForm.of_study(Study(base, "l2", (0.5, 0.6, 0.9)), "max_error")
    assert listed.listed == "0.5, 0.6, 0.9" and listed.tolerance == ""
    assert study_values(listed.start, listed.stop, listed.count, listed.listed) == (0.5, 0.6, 0.9)
    assert StudyForm.from_settings(ranged.settings()) == ranged
    odd = StudyForm.from_settings({"parameter": "solver", "metric": 3, "second_parameter": "gain", "count": "7"})
    assert odd == StudyForm(count="7")


def test_the_shelf_shows_the_study_chosen() -> None:
    shelf = StudyShelf()
    opened: list[int] = []
    shelf.opened.connect(lambda: opened.append(len(shelf.studies)))
    run = StudyRun(Study(study_base(WindowModel()), "gain", (1.0, 2.0)), 1)
    run.step(1)
    shelf.replace_all([run.record(), run.record()])
    assert shelf.shown == 1 and opened == [2] and shelf.names()[0] == "1: 2 runs of gain from 1 to 2 (cancelled)"
    shelf.choose(0)
    assert shelf.current is shelf.studies[0]
    with pytest.raises(ArgError, match="There is no study 3"):
        shelf.choose(2)


def test_steps_fit_their_time_at_the_pace_measured() -> None:
    sizer = StepSizer(1_101)
    assert sizer.runs == 4 and sizer.most == 181
    sizer.took(0.01, 4)  # fast: grows, at most twofold
    assert sizer.runs == 8
    sizer.took(0.02, 8)  # 2.5 ms a run: 20 fit in 50 ms
    assert sizer.runs == 16
    sizer.took(0.0, 100)
    assert sizer.runs == 181  # never beyond SAMPLES_PER_STEP's worth
    sizer.took(10.0, 144)  # slow: down to one run
    assert sizer.runs == 1
