"""What the window keeps of each run: its samples once, its summaries computed once; a repaint never goes over samples."""

from __future__ import annotations

from PySide6.QtWidgets import QFileDialog

import numpy as np

import app.panel.runs_table
import core.results
from app.model.runs import Run
from tests.app.helpers import choose


class NoNumpy:
    """Stands for numpy in a module: any use of it is a pass over a run's samples, which must not happen."""

    def __getattr__(self, name: str) -> object:
        raise AssertionError(f"numpy.{name} used while repainting the runs table")


def run_no_plot(window, qtbot) -> Run:
    choose(window.controls.plot_mode_combo, "NO_PLOT")
    with qtbot.waitSignal(window.runner.run_ended, timeout=20_000):
        window.commands.run.trigger()
    return window.runs_table.table_model.run(len(window.model.runs) - 1)


def buffers(*arrays: np.ndarray) -> int:
    """Bytes of the distinct memory blocks behind ``arrays`` (views count as their whole base)."""
    blocks: dict[int, int] = {}
    for array in arrays:
        while isinstance(array.base, np.ndarray):
            array = array.base
        blocks[id(array)] = array.nbytes
    return sum(blocks.values())


def test_repainting_the_runs_table_goes_over_no_samples(window, qtbot, monkeypatch):
    choose(window.controls.preset_combo, "benchmark")
    run_no_plot(window, qtbot)
    run_no_plot(window, qtbot)
    table = window.runs_table
    cells: list[int] = []
    real_cell = app.panel.runs_table._cell
    monkeypatch.setattr(
        app.panel.runs_table, "_cell", lambda run, column: cells.append(column) or real_cell(run, column)
    )
    # Whatever a first look computes (a summary), computed once; after that no numpy at all for the table.
    table.viewport().repaint()
    monkeypatch.setattr(core.results, "np", NoNumpy())
    monkeypatch.setattr(app.panel.runs_table, "np", NoNumpy(), raising=False)
    cells.clear()
    for _ in range(3):
        table.viewport().repaint()
    # The repaints did draw every row's max |δ| cell.
    assert cells.count(4) >= 6
    assert table.table_model.data(table.table_model.index(1, 4)) == f"{table.table_model.run(1).result.max_error:.3g}"


def test_a_given_run_holds_its_samples_once(window, qtbot):
    choose(window.controls.preset_combo, "benchmark")
    run = run_no_plot(window, qtbot)
    result, samples = run.result, len(run.result)
    assert samples == 6001 and result.ok
    held = buffers(*(getattr(result, name) for name in core.results.COLUMNS), *run.path)
    # Its 7 columns and the x*, y* it was asked to follow, 8 bytes a value each.
    assert held == 9 * 8 * samples


def test_a_run_of_a_loaded_csv_holds_its_samples_once(window, qtbot, tmp_path, monkeypatch):
    path = tmp_path / "reference.csv"
    t = np.arange(0, 20_001) * 0.001
    path.write_text("t,x,y\n" + "".join(f"{a!r},{1.0 + 0.02 * a!r},{0.3 + 0.02 * a!r}\n" for a in t.tolist()))
    monkeypatch.setattr(QFileDialog, "getOpenFileName", staticmethod(lambda *args, **kwargs: (str(path), "")))
    window.commands.open_reference.trigger()
    assert window.controls.preset_key == "file"
    run = run_no_plot(window, qtbot)
    assert len(run.result) == 20_001 and run.result.ok and run.record is not None
    given = run.record.input
    # The record's t, x, y are the reference's own arrays, shared with the result's t and the path, not copies.
    held = buffers(*(getattr(run.result, name) for name in core.results.COLUMNS), *run.path, given.t, given.x, given.y)
    assert held == 9 * 8 * 20_001


def test_a_run_ended_early_keeps_only_its_own_samples(window, qtbot):
    choose(window.controls.preset_combo, "benchmark")
    window.controls.tmax_spin.setValue(60.0)  # 60,001 samples
    window.controls.vmax_spin.setValue(5.0)  # the circle moves at 7 m/s: the run stops at its first step
    run = run_no_plot(window, qtbot)
    assert run.result.status == "MAX_SPEED_EXCEEDED_ERROR" and 1 <= len(run.result) < 10
    # Not views of the 60,001-sample arrays the run was computed in (480 kB for the time column alone).
    assert buffers(*(getattr(run.result, name) for name in core.results.COLUMNS)) <= 7 * 8 * 10
