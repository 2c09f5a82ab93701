"""Any parameter of the base run can be studied with real events, the law's λ and α when the run's law has them."""

from __future__ import annotations

from dataclasses import replace

from app.model import session_mapping
from app.model.studies import STUDY_CHOICES
from core import DampedLeastSquares, JacobianTranspose
from core.summary import summarize
from tests.app.study.helpers import open_study_dialog, run_typed_study, simulated_alone


def with_law(monkeypatch, law) -> None:
    """The panel's runs made with ``law`` (as the panel's law choice makes them)."""
    made = session_mapping.given_record

    def given_record(*arguments):
        record = made(*arguments)
        return replace(record, parameters=replace(record.parameters, law=law))

    monkeypatch.setattr(session_mapping, "given_record", given_record)


def offered(dialog) -> list[str]:
    combo = dialog.parameter_combo
    return [combo.itemData(index) for index in range(combo.count())]


def test_a_damping_study_runs_each_lambda_of_its_law(make_window, qtbot, monkeypatch):
    window = make_window()
    dialog = open_study_dialog(window, qtbot)
    everything = [name for name, _ in STUDY_CHOICES]
    assert offered(dialog) == [name for name in everything if name not in ("damping", "alpha")]
    with_law(monkeypatch, DampedLeastSquares(0.05))
    window.controls.gain_spin.setValue(8.0)  # any change of the panel: the dialog offers anew
    assert offered(dialog) == [name for name in everything if name != "alpha"]
    run_typed_study(window, qtbot, "damping", "0", "0.2", "3")
    record = window.files.shelf.latest
    assert record is not None and record.complete and record.study.parameter == "damping"
    for index, value in enumerate((0.0, 0.1, 0.2)):
        run_record = record.study.record(index)
        assert run_record.parameters.law == DampedLeastSquares(value) and run_record.parameters.gain == 8.0
        expected = summarize(simulated_alone(run_record), record.study.tolerance)
        assert record.summaries[index] == expected
    assert len({line.max_joint_rate for line in record.summaries}) == 3  # λ changes the runs
    with_law(monkeypatch, JacobianTranspose(2.0))
    window.controls.gain_spin.setValue(9.0)
    assert offered(dialog) == [name for name in everything if name != "damping"]
    assert dialog.parameter == "gain"  # damping is not offered any more: back to the first choice
