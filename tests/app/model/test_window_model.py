"""The window model without any Qt: commands in, events out, runs with their own arm and number."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from app.model import Activity, WindowModel, Work, WorkKind, ui_state
from app.model.jobs import LiveJob, PlaybackJob
from app.model.parameters import PRESETS, Parameters, validate, with_preset
from app.model.session_mapping import RestoredRun
from core import Mode, PlotMode, Reference, RunStatus, Stroke, simulate
from core.inputs import ExpressionInput
from core.session import replay_run
from tests.app.model.helpers import finish_running, stroke

FAST = replace(Parameters(), plot_mode=PlotMode.NONE)


class Recorder:
    """Every event of a model, in order, with what it carried."""

    def __init__(self, model: WindowModel) -> None:
        self.seen: list[tuple[str, object]] = []
        for name in ("parameters_changed", "pending_changed", "selection_changed", "run_started", "info", "error"):
            getattr(model, name).connect(lambda *args, name=name: self.seen.append((name, args[0] if args else None)))

    def names(self) -> list[str]:
        return [name for name, _ in self.seen]

    def infos(self) -> list[str]:
        return [str(value) for name, value in self.seen if name == "info"]

    def errors(self) -> list[str]:
        return [getattr(value, "code", "") for name, value in self.seen if name == "error"]


ARC = [(1.2 * math.cos(a), 1.2 * math.sin(a)) for a in np.linspace(0.0, 0.6, 16)]


def drawn_model() -> WindowModel:
    model = WindowModel(replace(FAST, mode=Mode.DRAWN))
    assert model.press(0.0, *ARC[0])
    model.released(stroke(ARC))
    return model


def test_a_given_run_is_numbered_recorded_and_selected():
    """With its own arm, and the same numbers as core.simulate of the same reference."""
    model = WindowModel(FAST)
    events = Recorder(model)
    model.run()
    assert isinstance(model.running.job, PlaybackJob) and model.running.number == 1
    finish_running(model)
    run = model.runs[0]
    assert run.number == 1 and run.record.number == 1 and run.result.ok and len(run.result) == 1101
    assert run.arm == model.validation.arm
    assert model.selection.numbers == (1,) and model.selection.focus == 1
    assert "Run 1 finished: 1,101 samples, max |δ|" in events.infos()[-1]
    # The same numbers as core.simulate of the same reference.
    expected = simulate(run.arm, model.given_reference, 1.0)
    assert run.result.same_as(expected)


def test_a_run_keeps_the_arm_it_ran_with_when_the_panel_changes():
    model = WindowModel(FAST)
    model.run()
    finish_running(model)
    model.set_parameters(replace(model.parameters, l1=1.5))
    assert model.validation.arm.l1 == 1.5
    assert model.runs[0].arm.l1 == 1.0 and model.runs[0].parameters.l1 == 1.0


def test_numbers_are_never_reused_and_follow_the_table():
    model = WindowModel(FAST)
    for _ in range(3):
        model.run()
        finish_running(model)
    model.select([1, 2])
    model.delete_selected()
    assert model.runs.numbers == [3]
    model.run()
    finish_running(model)
    assert model.runs.numbers == [3, 4]
    model.select([4])
    assert [run.number for run in model.runs_to_export()] == [4]
    model.select([])
    assert [run.number for run in model.runs_to_export()] == [3, 4]


def test_selection_keeps_known_numbers_in_table_order():
    """It tells only when it changed, and a focus outside the selection falls back to its last run."""
    model = WindowModel(FAST)
    for _ in range(2):
        model.run()
        finish_running(model)
    events = Recorder(model)
    model.select([2, 1, 99], focus=1)
    assert model.selection.numbers == (1, 2) and model.selection.focus == 1
    model.select([1, 2], focus=1)  # the same: nothing to tell
    assert events.names().count("selection_changed") == 1
    model.select([1, 2], focus=7)
    assert model.selection.focus == 2  # a focus outside the selection falls back to its last run
    model.clear()
    assert model.selection.numbers == () and model.selection.focus is None


def test_a_drawn_stroke_runs_the_reference_it_was_checked_with():
    """Checked again only when a setting of the check changes; the run replays from its Stroke record."""
    model = drawn_model()
    check = model.pending.checks[0]
    assert check is not None and check.ok
    model.set_parameters(replace(model.parameters, gain=20.0))  # not a setting of the check
    assert model.pending.checks[0] is check
    model.set_parameters(replace(model.parameters, vmax=2.0))
    assert model.pending.checks[0] is not check
    check = model.pending.checks[0]
    model.run()
    assert model.running.job.simulator.reference is check.reference
    assert len(model.pending) == 0
    finish_running(model)
    assert isinstance(model.runs[0].record.input, Stroke)
    assert replay_run(model.runs[0].record).same_as(model.runs[0].result)


def test_a_click_is_not_a_stroke_and_outside_the_ring_is_refused():
    """A press outside the ring is FIRST_POINT_NOT_REACHABLE_ERROR; a click makes no stroke and says so."""
    model = WindowModel(replace(FAST, mode=Mode.DRAWN))
    events = Recorder(model)
    assert not model.press(0.0, 5.0, 0.0)
    assert events.errors() == ["FIRST_POINT_NOT_REACHABLE_ERROR"]
    assert model.press(0.0, 1.0, 0.5)
    model.released(Stroke([0.0], [1.0], [0.5]))
    assert len(model.pending) == 0 and "A click is not a stroke" in events.infos()[-1]


def test_fields_in_error_refuse_run_and_drawing_with_a_message():
    model = WindowModel(replace(FAST, mode=Mode.DRAWN, x_expr="sin("))
    assert model.validation.ok  # the formula is only checked in Given signal mode
    model.set_parameters(replace(model.parameters, mode=Mode.GIVEN))
    assert "xExprEdit" in model.validation.problems
    events = Recorder(model)
    model.run()
    assert model.running is None and events.infos() == ["Fix the fields marked in red, then Run."]
    assert not ui_state(model.state()).run_enabled


def test_a_live_run_follows_the_cursor_and_records_its_path():
    model = WindowModel(replace(Parameters(), mode=Mode.LIVE, h=0.001))
    assert model.press(0.0, 1.0, 0.3)
    job = model.running.job
    assert isinstance(job, LiveJob) and model.state().activity is Activity.LIVE
    for k in range(1, 21):
        model.cursor_moved(0.01 * k, 1.0 + 0.002 * k, 0.3)
    assert model.released(Stroke([0.0, 0.2], [1.0, 1.04], [0.3, 0.3]))
    finish_running(model)
    run = model.runs[0]
    assert run.result.mode is Mode.LIVE and run.result.ok
    assert run.record.number == 1 and run.record.summary.matches(run.result)
    path_x, _ = run.reference_path
    assert path_x[0] == 1.0 and path_x[-1] == pytest.approx(1.04)
    assert replay_run(run.record).same_as(run.result)


def test_stop_ends_the_batch_and_the_stopped_run_is_kept():
    model = WindowModel(replace(FAST, mode=Mode.DRAWN))
    for offset in (0.0, 0.1):
        model.press(0.0, ARC[0][0], ARC[0][1] + offset)
        model.released(stroke([(x, y + offset) for x, y in ARC]))
    model.run()
    job = model.running.job
    assert model.stop()
    model.run_ended(job.stop(0.0), None)
    assert len(model.runs) == 1 and model.runs[0].result.status is RunStatus.STOPPED
    assert model.running is None and model.selection.numbers == (1,)
    assert not model.stop()


def test_long_work_refuses_another_and_replaying_disables_run():
    model = WindowModel(FAST)
    model.set_work(Work(WorkKind.REPLAY, "Opening a session"))
    events = Recorder(model)
    assert model.refuse_while_busy("export again")
    assert events.infos() == ["Opening a session is going on: wait for it to end (or Cancel it), then export again."]
    model.run()
    assert model.running is None and not ui_state(model.state()).run_enabled
    model.set_work(None)
    assert not model.refuse_while_busy("export again") and ui_state(model.state()).run_enabled


def test_the_windows_session_keeps_run_numbers_when_restored():
    """A deleted run's number stays used: the restored window numbers on from 4 and selects its last run."""
    model = WindowModel(FAST)
    for _ in range(3):
        model.run()
        finish_running(model)
    model.select([1])
    model.delete_selected()
    session = model.session()
    assert [record.number for record in session.runs] == [2, 3]
    restored = [RestoredRun(replay_run(record), record, (np.zeros(1), np.zeros(1)), True) for record in session.runs]
    fresh = WindowModel()
    fresh.apply_session(Parameters(), (None, ""), (), restored)
    assert fresh.runs.numbers == [2, 3] and fresh.runs.next_number == 4
    assert fresh.selection.numbers == (3,)
    assert fresh.runs.unexported_count() == 0


def test_a_given_record_rebuilds_each_presets_reference_exactly():
    """The expression input of every preset rebuilds the panel's reference bit for bit."""
    for preset in PRESETS:
        parameters = with_preset(Parameters(), preset)
        reference = validate(parameters).reference
        assert reference is not None
        rebuilt = ExpressionInput(parameters.x_expr, parameters.y_expr, parameters.tmin, parameters.tmax).reference(
            parameters.h
        )
        assert rebuilt.t.tobytes() == reference.t.tobytes()
        assert rebuilt.x.tobytes() == reference.x.tobytes() and rebuilt.y.tobytes() == reference.y.tobytes()


def test_a_loaded_reference_becomes_the_given_signal_with_its_h():
    """The panel takes the file's step h, and the run's record names the file."""
    model = drawn_model()
    reference = Reference.from_samples([1.0, 1.05, 1.1], [0.2, 0.2, 0.2], h=0.05)
    events = Recorder(model)
    model.use_reference(reference, "three.csv")
    assert model.parameters.mode is Mode.GIVEN and model.parameters.h == 0.05
    assert model.given_reference is reference and model.loaded.label == "File: three.csv"
    assert "Given signal: Run (F5) simulates x*(t), y*(t)" in events.infos()
    model.run()
    finish_running(model)
    assert model.runs[0].record.input.name == "three.csv"
