"""Studies: each run's summary is that of simulate() on its record, in slices of any size; bad studies are refused."""

from __future__ import annotations

import math
import warnings

import pytest

from core import StartPose
from core.errors import ArgError
from core.inputs import SamplesInput
from core.session import RunRecord
from core.study import MAX_STUDY_RUNS, Study, StudyRun, linear_values, same_summary
from core.summary import RunSummary, summarize
from core.vocabulary import RunStatus
from tests.common import simulated_alone


def given(solver: str = "euler", **changes: object) -> RunRecord:
    settings: dict[str, object] = dict(l1=1.0, l2=0.8, vmax=1.0, h=0.002, gain=10.0, solver=solver)
    settings.update(changes)
    return RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 0.6, **settings)  # type: ignore[arg-type]


def alone(record: RunRecord, tolerance: float | None = None) -> RunSummary:
    """summarize(simulate(...)) of one record, run by itself (a failed run: its partial)."""
    return summarize(simulated_alone(record), tolerance)


def run_all(study: Study, slice_size: int) -> list[RunSummary]:
    runner = StudyRun(study)
    steps = 0
    while not runner.step(slice_size):
        steps += 1
        assert runner.fraction == len(runner.summaries) / len(study) < 1
    assert runner.done and runner.fraction == 1.0
    assert steps == math.ceil(len(study) / slice_size) - 1
    return runner.summaries


@pytest.mark.parametrize(
    ("parameter", "values", "base"),
    [
        ("gain", linear_values(1, 400, 9), given()),
        ("vmax", (0.3, 0.7, 1.0, 5.0), given()),
        ("vmax", (0.5, 0.8, 2.0), given(retime_vmax=1.0)),
        ("h", (0.001, 0.002, 0.005, 0.0125), given()),
        ("l1", (0.2, 0.9, 1.0, 1.3), given()),
        ("l2", (0.05, 0.8, 1.5), given()),
        ("dx0", (-0.1, 0.0, 0.05, 0.2), given()),
        ("dy0", (0.02, 0.3), given(start=StartPose(offset=(0.01, 0.0)))),
        ("gain", (1.0, 50.0, 3000.0), given(start=StartPose(q=(0.3, 1.2)))),
        ("damping", (0.0, 0.05, 0.3), given(law="dls:0.01", start=StartPose(offset=(0.05, 0.0)))),
        ("alpha", (0.5, 2.0, 8.0), given(law="transpose:1", start=StartPose(offset=(0.05, 0.0)))),
        ("gain", (1.0, 30.0), given(law="dls:0.05")),
    ],
)
def test_each_run_summarises_as_simulate_of_its_record(
    parameter: str, values: tuple[float, ...], base: RunRecord
) -> None:
    study = Study(base, parameter, values)
    summaries = run_all(study, 3)
    assert len(summaries) == len(values)
    for index, summary in enumerate(summaries):
        record = study.record(index)
        assert same_summary(summary, alone(record)), (index, summary, alone(record))
    # Not all the same: the parameter really changes the run.
    assert len({summary.rms_error for summary in summaries}) > 1


def test_record_changes_only_the_parameter() -> None:
    base = given(retime_vmax=1.0, start=StartPose(offset=(0.01, 0.02)))
    assert Study(base, "vmax", (2.0,)).record(0).parameters.retime_vmax == 2.0
    assert Study(given(), "vmax", (2.0,)).record(0).parameters.retime_vmax is None
    assert Study(base, "dy0", (0.5,)).record(0).parameters.start == StartPose(offset=(0.01, 0.5))
    assert Study(given(), "dx0", (0.5,)).record(0).parameters.start == StartPose(offset=(0.5, 0.0))
    record = Study(base, "gain", (7.0,)).record(0)
    assert record.parameters.gain == 7.0 and record.input == base.input
    assert record.parameters.l1 == base.parameters.l1 and record.parameters.start == base.parameters.start


def test_rk4_runs_match_simulate_closely() -> None:
    study = Study(given("rk4"), "gain", (2.0, 20.0, 200.0))
    for index, summary in enumerate(run_all(study, 10)):
        expected = alone(study.record(index))
        assert summary.status == expected.status and summary.samples == expected.samples
        assert summary.max_error == pytest.approx(expected.max_error, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("slice_size", [1, 2, 5, 7, 100])
def test_slices_of_any_size_give_the_same(slice_size: int) -> None:
    study = Study(given(), "gain", linear_values(0.5, 2000, 11))
    whole = run_all(study, len(study))
    assert all(same_summary(a, b) for a, b in zip(run_all(study, slice_size), whole, strict=True))
    # The last gains are unstable for Euler at this step: failures are summaries, not errors.
    assert whole[-1].status is RunStatus.UNSTABLE_INTEGRATION_ERROR


def test_a_reference_that_cannot_be_built_is_a_failed_summary() -> None:
    # 1/(t - 0.5) is infinite at t = 0.5, a sample of 0:0.1:1 but not of 0:0.003:1.
    base = RunRecord.given("0.5+0.001/(t-0.5)", "0.3", 0, 1.0, l1=1, l2=0.8, vmax=5, h=0.003, gain=10, solver="euler")
    study = Study(base, "h", (0.1, 0.003))
    failed, ran = run_all(study, 2)
    assert failed.status is RunStatus.INFINITE_SIGNAL_ERROR and failed.samples == 0 and math.isnan(failed.max_error)
    assert same_summary(ran, alone(study.record(1))) and ran.samples > 0


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Study(given(), "solver", (1.0,)), "parameter must be one of gain, vmax, h, l1, l2, dx0, dy0, damping"),
        (
            lambda: Study(given(), "damping", (0.1,)),
            "damping is λ of damped least squares, but this run's law is resolved-rate: choose that law",
        ),
        (lambda: Study(given(law="dls:0.1"), "alpha", (0.1,)), "alpha is α of the Jacobian transpose law, but"),
        (lambda: Study(given(law="dls:0.1"), "damping", (0.1, -1.0)), "values[1] (-1.0) is not a valid damping"),
        (lambda: Study(given(), "gain", (1.0,), tolerance=0.0), "tolerance is not a settling tolerance"),
        (lambda: Study(given(), "gain", (1.0,), second_values=(1.0,)), "second_values are given without"),
        (lambda: Study(given(), "gain", (1.0,), second_parameter="gain", second_values=(1.0,)), "is gain again"),
        (
            lambda: Study(given(), "gain", (1.0,) * 101, second_parameter="h", second_values=(0.001,) * 100),
            "make a grid of 101 × 100 = 10,100 runs, more than a study's 10,000",
        ),
        (
            lambda: Study(given(), "gain", (1.0,), second_parameter="h", second_values=(0.001, -1.0)),
            "second_values[1] (-1.0) is not a valid h",
        ),
        (lambda: Study(given(start=StartPose(q=(0.1, 1.0))), "dx0", (0.1,)), "starts from joint angles"),
        (lambda: Study(given(), "gain", ()), "values must hold 1 to 10,000 numbers, found 0"),
        (lambda: Study(given(), "gain", (1.0,) * (MAX_STUDY_RUNS + 1)), "found 10,001"),
        (lambda: Study(given(), "gain", (1.0, math.nan)), "values[1] must be finite, found nan"),
        (lambda: Study(given(), "gain", (1.0, "2")), "values[1] must be a number"),
        (
            lambda: Study(given(), "gain", (1.0, 2.0, -3.0)),
            "values[2] (-3.0) is not a valid gain: gain must be greater than 0",
        ),
        (lambda: Study(given(), "l2", (0.5, 0.0)), "values[1] (0.0) is not a valid l2"),
        (lambda: Study(given(), "h", (1e-9,)), "values[0] (1e-09) is not a valid h"),
        (lambda: Study(given(), "gain", 5.0), "values must be a list of numbers"),
        (lambda: linear_values(1, 2, 0), "count must be a whole number from 1 to 10,000"),
        (lambda: linear_values(1, math.inf, 3), "stop must be a finite number"),
        (lambda: Study(given(), "gain", (10**400,)), "values[0] is too large to be a number"),  # was OverflowError
        (lambda: linear_values(10**400, 2, 3), "start is too large to be a number"),  # was OverflowError
    ],
)
def test_bad_studies_are_refused_with_a_clear_message(make: object, message: str) -> None:
    with pytest.raises(ArgError) as caught:
        make()  # type: ignore[operator]
    assert message in caught.value.message


def test_h_of_a_loaded_file_and_other_modes_are_refused() -> None:
    reference = given().reference()
    loaded = RunRecord.given_samples(
        reference.t, reference.x, reference.y, l1=1.0, l2=0.8, vmax=1.0, h=reference.h, solver="euler"
    )
    assert isinstance(loaded.input, SamplesInput)
    with pytest.raises(ArgError, match="h of a loaded reference CSV is the file's own time step"):
        Study(loaded, "h", (0.001,))
    assert len(run_all(Study(loaded, "gain", (1.0, 5.0)), 1)) == 2
    stroke = RunRecord.stroke([0.0, 0.1, 0.2], [0.5, 0.55, 0.6], [0.1, 0.1, 0.1], l1=1.0, l2=0.8, vmax=1.0, h=0.01)
    with pytest.raises(
        ArgError, match="must be a Given-signal run record, found a OFFLINE_MANUAL \\(Draw, then simulate\\) run"
    ):
        Study(stroke, "gain", (1.0,))


def test_step_needs_a_positive_count() -> None:
    with pytest.raises(ArgError, match="at least 1"):
        StudyRun(Study(given(), "gain", (1.0,))).step(0)


def test_a_finished_study_keeps_no_batch_table() -> None:
    """The slices of a study share one table; once it is done nothing of it is kept (issue 11: nothing kept after)."""
    from core import batch

    base = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 1.0, l1=1.0, l2=0.8, vmax=1.0, h=0.001, solver="euler")
    size = batch.STEPPED_TOGETHER_FROM[batch.Solver.EULER]  # slices that step together (smaller go one by one)
    run = StudyRun(Study(base, "gain", tuple(float(k) for k in range(1, 2 * size + 1))))
    run.step(size)
    assert batch._SPARE._spare is not None  # kept for the next slice
    run.step(size)
    assert run.done and batch._SPARE._spare is None


def test_linear_values_between_the_ends_of_the_floats_are_finite() -> None:
    # The difference of the ends overflows: numpy's linspace gave (nan, -inf, -1e308) with warnings.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert linear_values(1e308, -1e308, 3) == (1e308, 0.0, -1e308)
        assert linear_values(-1.7e308, 1.7e308, 2) == (-1.7e308, 1.7e308)


def test_a_study_of_the_damping_sets_the_law_of_each_run() -> None:
    study = Study(given(law="dls:0.01"), "damping", (0.02, 0.3))
    assert [study.record(k).parameters.law.spec for k in range(2)] == ["dls:0.02", "dls:0.3"]
    study = Study(given(law="transpose:1"), "alpha", (4.0,))
    assert study.record(0).parameters.law.spec == "transpose:4"


def test_a_tolerance_is_the_settling_band_of_every_run() -> None:
    base = given(start=StartPose(offset=(0.05, 0.0)))
    study = Study(base, "gain", (5.0, 20.0), tolerance=1e-4)
    summaries = run_all(study, 2)
    for index, summary in enumerate(summaries):
        assert same_summary(summary, alone(study.record(index), 1e-4))
        assert summary.settling_time != alone(study.record(index)).settling_time  # not the 2 % band
    assert "tolerance" not in Study(base, "gain", (5.0,)).describe() and study != Study(base, "gain", (5.0, 20.0))


def test_a_grid_runs_every_pair_of_values() -> None:
    study = Study(given(), "gain", (10.0, 500.0, 1100.0), second_parameter="h", second_values=(0.001, 0.002))
    assert len(study) == 6 and study.shape == (3, 2) and study.is_grid
    assert [study.cell(k) for k in range(6)] == [(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1)]
    assert study.settings(3) == (("gain", 500.0), ("h", 0.002))
    assert study.describe() == "6 runs: gain from 10 to 1100 × h from 0.001 to 0.002"
    summaries = run_all(study, 4)
    for index, summary in enumerate(summaries):
        record = study.record(index)
        gain, h = study.settings(index)[0][1], study.settings(index)[1][1]
        assert record.parameters.gain == gain and record.parameters.h == h
        assert same_summary(summary, alone(record))
        # Euler's stability limit: K h > 2 diverges, K h < 2 does not.
        assert (summary.status is RunStatus.UNSTABLE_INTEGRATION_ERROR) == (gain * h > 2)
    with pytest.raises(IndexError):
        study.cell(6)
    both = Study(given(), "dx0", (0.01,), second_parameter="dy0", second_values=(0.02,))
    assert both.record(0).parameters.start == StartPose(offset=(0.01, 0.02))
