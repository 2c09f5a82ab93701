"""app.api: the original's prepare_simulation/start_simulation, headless path and every argument error."""

from __future__ import annotations

import math
import subprocess
import sys
import types

import numpy as np
import pytest

from app.api import (
    GuiUnavailableError,
    SimulationDescription,
    prepare_simulation,
    run_simulation,
    start_simulation,
)
from core import COLUMNS, Arm, Reference, RunResult, SimulationError, colon, simulate
from tests.common import ROOT

REPOSITORY = ROOT
TMIN, TMAX, H_STEP = -0.1, 1.0, 0.001
T = colon(TMIN, H_STEP, TMAX)  # MATLAB's tmin:h_step:tmax
XS, YS = 0.6 * np.cos(T), 0.6 * np.sin(T)


def example_1(**overrides) -> SimulationDescription:
    arguments = dict(
        mode="OFFLINE_GIVEN",
        plot_mode="NO_PLOT",
        vmax=1,
        l1=1,
        l2=0.8,
        h_step=H_STEP,
        tmin=TMIN,
        tmax=TMAX,
        xs=XS,
        ys=YS,
    )
    arguments.update(overrides)
    return prepare_simulation(**arguments)


# --------------------------------------------------------------------------- Example 1, headless
def test_example_1_headless_has_the_originals_shapes_and_figures() -> None:
    """Seven columns of one run each, equal to core.simulate with forward Euler, and the original's own max |δ|."""
    outputs = start_simulation(example_1())
    assert len(outputs) == 7
    # The original's ode1: forward Euler, step for step.
    reference = Reference.from_samples(XS, YS, H_STEP, tmin=TMIN, tmax=TMAX)
    expected = simulate(Arm(1.0, 0.8), reference, 1.0, solver="euler")
    for column, name in zip(outputs, COLUMNS, strict=True):
        assert isinstance(column, list) and len(column) == 1  # one run, as the original returned one cell
        assert isinstance(column[0], np.ndarray) and column[0].shape == (1101,) and column[0].dtype == np.float64
        assert np.array_equal(column[0], getattr(expected, name)), name
    sim_time, _q1, _q2, x, y, deltax, deltay = outputs
    assert sim_time[0][0] == TMIN and sim_time[0][-1] == TMAX  # MATLAB's colon ends exactly at tmax
    # The original's own figures for Example 1 (ORIGINAL.md, run under Octave).
    assert f"{np.max(np.abs(deltax[0])):.4g}" == "2.873e-05"
    assert f"{np.max(np.abs(deltay[0])):.4g}" == "2.34e-05"
    assert np.allclose(np.hypot(x[0], y[0]), 0.6, atol=1e-4)


def test_rk4_is_one_keyword_away_and_is_the_continuous_law() -> None:
    (run,) = run_simulation(example_1(solver="rk4"))
    assert run.solver == "rk4" and run.max_error < 1e-9


def test_outputs_belong_to_the_caller() -> None:
    sim_time, *_ = start_simulation(example_1())
    sim_time[0][0] = 42.0  # writable, as MATLAB outputs are; the next run is unaffected
    assert start_simulation(example_1())[0][0][0] == TMIN


def test_example_1_headless_imports_no_qt() -> None:
    script = (
        "import sys\n"
        "import numpy as np\n"
        "from app.api import prepare_simulation, start_simulation\n"
        "from core import colon\n"
        "t = colon(-0.1, 0.001, 1)\n"
        "sim = prepare_simulation('OFFLINE_GIVEN', 'NO_PLOT', 1, 1, 0.8, 0.001, -0.1, 1, 0.6*np.cos(t), 0.6*np.sin(t))\n"
        "out = start_simulation(sim)\n"
        "qt = sorted(m for m in sys.modules if m.split('.')[0] in ('PySide6', 'pyqtgraph', 'shiboken6'))\n"
        "print(len(out), len(out[0]), out[0][0].shape, qt)\n"
    )
    completed = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, cwd=REPOSITORY, timeout=120
    )
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.strip() == "7 1 (1101,) []"


def test_description_has_the_original_struct_fields() -> None:
    sim = example_1()
    assert (sim.h_step, sim.l1, sim.l2, sim.vmax, sim.sw, sim.plot_mode_num, sim.n) == (
        H_STEP,
        1.0,
        0.8,
        1.0,
        1,
        0,
        1,
    )
    assert sim.tmin == (TMIN,) and sim.tmax[0] == pytest.approx(TMAX)
    assert sim.xstar[0].shape == (1101, 3) and sim.xstardot[0].shape == (1101, 3)
    assert np.array_equal(sim.xstar[0][:, 1], XS)
    q1, q2 = sim.q1_initial[0], sim.q2_initial[0]
    assert q2 <= 0 and Arm(1.0, 0.8).forward(q1, q2) == pytest.approx((XS[0], YS[0]))
    assert (sim.mode, sim.plot_mode, sim.headless) == ("OFFLINE_GIVEN", "NO_PLOT", True)
    # The original's forward difference, backward at the last sample.
    assert sim.xstardot[0][0, 1] == (XS[1] - XS[0]) / H_STEP and sim.xstardot[0][-1, 1] == sim.xstardot[0][-2, 1]


def test_sw_is_the_original_switch() -> None:
    assert prepare_simulation("OFFLINE_MANUAL", "PLOT_WITH_LINKS", 1, 1, 0.8, 0.001).sw == 2
    online = prepare_simulation("ONLINE", "PLOT_NO_LINKS", 1, 1, 0.8, 0.00001)
    assert (online.sw, online.plot_mode_num, online.n, online.h_step) == (-1, 1, 0, 0.00001)


def test_a_dict_with_the_fields_is_accepted() -> None:
    from_dict = start_simulation(example_1().to_dict())
    assert np.array_equal(from_dict[3][0], start_simulation(example_1())[3][0])


def test_a_hand_made_dict_with_plain_lists_and_two_runs() -> None:
    reference = Reference.from_expression("1.0 + 0.1*t", "0.3 + 0*t", 0.0, 0.5, 0.01)
    table = np.column_stack((reference.t, reference.x, reference.y)).tolist()
    speed = np.column_stack((reference.t, reference.vx, reference.vy)).tolist()
    sim = {
        "h_step": 0.01,
        "l1": 1,
        "l2": 0.8,
        "vmax": 1,
        "sw": 1,
        "plot_mode_num": 0,
        "n": 2,
        "tmin": [0.0, 0.0],
        "tmax": [0.5, 0.5],
        "q1_initial": [0.0, 0.0],
        "q2_initial": [0.0, 0.0],
        "xstar": [table, table],
        "xstardot": [speed, speed],
        "solver": "euler",
    }
    sim_time, q1, *_ = start_simulation(sim)
    assert len(sim_time) == 2 and len(sim_time[0]) == 51
    expected = simulate(Arm(1.0, 0.8), reference, 1.0, solver="euler")
    assert np.array_equal(q1[1], expected.q1)


def test_h_step_above_a_hundredth_is_clamped_with_a_warning() -> None:
    """The warning points at the script's line, the signal is interpolated onto 0.01 s, and every mode clamps alike."""
    t = np.arange(0.0, 1.0 + 1e-9, 0.05)
    with pytest.warns(UserWarning, match=r"h_step = 0.05 s is more than 0.01 s: it is set to 0.01 s") as caught:
        sim = prepare_simulation("OFFLINE_GIVEN", "NO_PLOT", 1, 1, 0.8, 0.05, 0.0, 1.0, 1.0 + 0.1 * t, 0.2 + 0 * t)
    assert caught[0].filename == __file__  # the warning points at the script's line, as MATLAB's would
    # As the original's struct: the signal on its own grid (21 rows), read every 0.01 s by the runs.
    assert sim.h_step == 0.01 and sim.xstar[0].shape == sim.xstardot[0].shape == (21, 3)
    np.testing.assert_allclose(sim.xstar[0][:, 1], 1.0 + 0.1 * sim.xstar[0][:, 0], atol=1e-15)
    (run,) = run_simulation(sim)
    assert run.h == 0.01 and len(run) == 101 and run.ok
    np.testing.assert_allclose(run.x_ref, 1.0 + 0.1 * run.t, atol=1e-15)
    # The original's other modes keep the step too, clamped the same way.
    with pytest.warns(UserWarning):
        assert prepare_simulation("ONLINE", "PLOT_NO_LINKS", 1, 1, 0.8, 0.02).h_step == 0.01


def test_run_simulation_gives_run_results() -> None:
    (run,) = run_simulation(example_1(solver="euler", gain=5.0))
    assert isinstance(run, RunResult) and (run.solver, run.gain, run.mode, run.status) == (
        "euler",
        5.0,
        "OFFLINE_GIVEN",
        "ok",
    )


def test_a_too_fast_signal_stops_with_its_error_and_partial_run() -> None:
    sim = example_1(xs=0.6 * np.cos(10 * T), ys=0.6 * np.sin(10 * T))
    with pytest.raises(SimulationError) as caught:
        start_simulation(sim)
    assert caught.value.code == "MAX_SPEED_EXCEEDED_ERROR"
    assert caught.value.partial is not None and 0 < len(caught.value.partial) < 1101


# --------------------------------------------------------------------------- argument errors
@pytest.mark.parametrize(
    "overrides, code, phrase",
    [
        (dict(vmax=-1), "ARG_ERROR", "vmax"),
        (dict(vmax=0), "ARG_ERROR", "vmax"),
        (dict(vmax="fast"), "ARG_ERROR", "vmax"),
        (dict(vmax=float("inf")), "ARG_ERROR", "vmax"),
        (dict(l1=-1), "ARG_ERROR", "l1"),
        (dict(l2=0), "ARG_ERROR", "l2"),
        (dict(h_step=-0.001), "ARG_ERROR", "h_step"),
        (dict(h_step=True), "ARG_ERROR", "h_step"),
        (dict(gain=0), "ARG_ERROR", "gain"),
        (dict(solver="rk5"), "ARG_ERROR", "solver"),
        (dict(tmin=2.0), "ARG_ERROR", "tmin cannot be greater than tmax"),
        (dict(tmin=float("nan")), "ARG_ERROR", "tmin"),
        (dict(xs=None), "ARG_ERROR", "missing xs"),
        (dict(xs=["a"] * 1101), "ARG_ERROR", "xs"),
        (dict(mode="OFFLINE"), "MODE_ERROR", "Given mode is not valid"),
        (dict(mode=None), "MODE_ERROR", "Given mode is not valid"),
        (dict(mode="ONLINE", plot_mode="NO_PLOT"), "MODE_ERROR", "not compatible"),
        (dict(plot_mode="PLOT_3D"), "PLOT_MODE_ERROR", "Given plot mode is not valid"),
        (dict(plot_mode="PLOT_3D", mode="WRONG"), "PLOT_MODE_ERROR", "plot mode"),  # before the mode, as the original
        (dict(vmax=-1, plot_mode="PLOT_3D", mode="WRONG"), "ARG_ERROR", "vmax"),  # the numbers come first
        (dict(xs=XS[:-1]), "INVALID_INPUT_SIZE_ERROR", "1101"),
        (dict(xs=XS[:10], ys=YS[:10]), "INVALID_INPUT_SIZE_ERROR", "invalid dimension"),
        (dict(xs=np.vstack([XS, XS])), "INVALID_INPUT_SIZE_ERROR", "row vector"),
        (
            dict(xs=np.where(np.arange(1101) == 7, np.nan, XS)),
            "INFINITE_SIGNAL_ERROR",
            "Reference signal 1 is not finite",
        ),
        (dict(xs=XS + 2.0), "FIRST_POINT_NOT_REACHABLE_ERROR", "First point of reference signal 1 is not reachable"),
    ],
)
def test_prepare_simulation_errors_have_the_original_codes(overrides: dict, code: str, phrase: str) -> None:
    with pytest.raises(SimulationError) as caught:
        example_1(**overrides)
    assert caught.value.code == code
    assert phrase in caught.value.message


def full_dict() -> dict:
    return example_1().to_dict()


def without(name: str) -> dict:
    sim = full_dict()
    del sim[name]
    return sim


def with_value(name: str, value: object) -> dict:
    sim = full_dict()
    sim[name] = value
    return sim


@pytest.mark.parametrize(
    "sim, code",
    [
        ({}, "INVALID_STRUCT_ERROR"),
        ({"vmax": 1.0, "l1": 1.0}, "INVALID_STRUCT_ERROR"),
        (without("vmax"), "INVALID_STRUCT_ERROR"),
        (without("xstar"), "INVALID_STRUCT_ERROR"),
        (without("sw"), "INVALID_STRUCT_ERROR"),
        (None, "INVALID_STRUCT_ERROR"),
        ([1, 2, 3], "INVALID_STRUCT_ERROR"),
        (with_value("vmax", "1"), "INVALID_STRUCT_ERROR"),
        (with_value("sw", 1.0), "INVALID_STRUCT_ERROR"),
        (with_value("n", "one"), "INVALID_STRUCT_ERROR"),
        (with_value("xstar", "signal"), "INVALID_STRUCT_ERROR"),
        (with_value("xstar", [np.zeros((5, 2))]), "INVALID_STRUCT_ERROR"),
        (with_value("xstar", [[[1, 2, 3], [4, 5]]]), "INVALID_STRUCT_ERROR"),
        (with_value("xstardot", [np.zeros((5, 3))]), "INVALID_STRUCT_ERROR"),
        (with_value("tmin", [0.0, 1.0]), "INVALID_STRUCT_ERROR"),
        (with_value("solver", 4), "INVALID_STRUCT_ERROR"),
        (with_value("vmax", -1.0), "ARG_ERROR"),
        (with_value("h_step", 0.0), "ARG_ERROR"),
        (with_value("n", 0), "ARG_ERROR"),
        (with_value("solver", "rk5"), "ARG_ERROR"),
        (with_value("sw", 3), "ARG_ERROR"),  # the original's code for sw (test_api_fidelity.py)
        (with_value("plot_mode_num", 5), "PLOT_MODE_ERROR"),
        ({**full_dict(), "sw": -1, "plot_mode_num": 0}, "MODE_ERROR"),
        (with_value("xstar", [np.full((5, 3), np.inf)]), "INFINITE_SIGNAL_ERROR"),
    ],
)
def test_start_simulation_rejects_bad_structs(sim: object, code: str) -> None:
    with pytest.raises(SimulationError) as caught:
        start_simulation(sim)  # type: ignore[arg-type]
    assert caught.value.code == code
    if code == "INVALID_STRUCT_ERROR" and isinstance(sim, dict) and len(sim) < len(full_dict()):
        assert "lacks at least one requested field" in caught.value.message


def test_online_dict_needs_only_the_first_fields(monkeypatch: pytest.MonkeyPatch) -> None:
    seen = []
    fake_gui = types.ModuleType("app.window.gui")
    fake_gui.run_scripted = lambda description: seen.append(description) or []  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "app.window.gui", fake_gui)
    sim = {"h_step": 1e-5, "l1": 1, "l2": 0.8, "vmax": 1, "sw": -1, "plot_mode_number": 2}
    assert start_simulation(sim) == ([], [], [], [], [], [], [])
    assert seen[0].mode == "ONLINE" and seen[0].plot_mode == "PLOT_WITH_LINKS" and seen[0].h_step == 1e-5


# --------------------------------------------------------------------------- the window path
def test_window_modes_without_a_gui_raise_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    """GUI_UNAVAILABLE_ERROR, a SimulationError naming the mode that needs the window."""
    # A module without run_scripted stands in for a GUI package that cannot offer it (a broken install).
    monkeypatch.setitem(sys.modules, "app.window.gui", types.ModuleType("app.window.gui"))
    sim = prepare_simulation("OFFLINE_MANUAL", "PLOT_WITH_LINKS", 1, 1, 0.8, 0.001)
    with pytest.raises(GuiUnavailableError) as caught:
        start_simulation(sim)
    assert isinstance(caught.value, SimulationError) and caught.value.code == "GUI_UNAVAILABLE_ERROR"
    assert "OFFLINE_MANUAL with PLOT_WITH_LINKS needs the twolink window" in caught.value.message


def test_window_runs_come_back_as_the_seven_lists(monkeypatch: pytest.MonkeyPatch) -> None:
    drawn = simulate(
        Arm(1.0, 0.8), Reference.from_stroke([0, 0.5], [1.0, 1.2], [0.1, 0.3], 0.001), 1.0, mode="OFFLINE_MANUAL"
    )
    failed = drawn.with_status("POINT_NOT_REACHABLE_ERROR", "left the ring")
    fake_gui = types.ModuleType("app.window.gui")
    fake_gui.run_scripted = lambda description: [drawn, failed]  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "app.window.gui", fake_gui)
    sim = prepare_simulation("OFFLINE_MANUAL", "PLOT_WITH_LINKS", 1, 1, 0.8, 0.001)
    sim_time, q1, q2, x, y, deltax, deltay = start_simulation(sim)
    assert len(x) == 2 and np.array_equal(x[1], drawn.x)  # a failed run keeps its data
    assert [run.status for run in run_simulation(sim)] == ["ok", "POINT_NOT_REACHABLE_ERROR"]


def test_given_signal_with_a_plot_goes_to_the_window(monkeypatch: pytest.MonkeyPatch) -> None:
    received = []
    fake_gui = types.ModuleType("app.window.gui")
    fake_gui.run_scripted = lambda description: received.append(description) or []  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "app.window.gui", fake_gui)
    start_simulation(example_1(plot_mode="PLOT_NO_LINKS"))
    (reference,) = received[0].references()
    assert np.array_equal(reference.x, XS) and reference.h == H_STEP and len(reference) == 1101


def test_the_start_angle_left_of_the_base_is_the_originals_atan2() -> None:
    """q1 in (-pi, pi]: twolink 0.1 gave 3.822 here, the whole q1 column 2π off the original's."""
    t = colon(0.0, 0.001, 0.5)
    sim = prepare_simulation("OFFLINE_GIVEN", "NO_PLOT", 1, 1, 0.8, 0.001, 0.0, 0.5, -1.2 + 0 * t, 0.05 + 0 * t)
    assert sim.q1_initial[0] == pytest.approx(-2.461091666693819, abs=1e-12)
    _, q1, *_ = start_simulation(sim)
    assert q1[0][0] == sim.q1_initial[0] and np.all(q1[0] > -math.pi)


# Regressions found by the fuzz tests (tests/fuzz): each was a traceback, not a documented error.
def test_an_integer_beyond_the_floats_in_the_signal_is_arg_error() -> None:
    with pytest.raises(SimulationError) as caught:  # OverflowError in row_vector
        prepare_simulation("OFFLINE_GIVEN", "NO_PLOT", 5, 1, 0.8, 0.01, 0.0, 0.01, [1.0, 10**400], [0.0, 0.0])
    assert caught.value.code == "ARG_ERROR"


@pytest.mark.parametrize(
    "field, value", [("sw", np.array([1, 1])), ("tmax", 10**400), ("xstar", (np.zeros((3, 3), dtype=complex),))]
)
def test_an_unreadable_struct_field_is_invalid_struct_error(field: str, value: object) -> None:
    t = colon(0.0, 0.01, 0.02)
    fields = prepare_simulation("OFFLINE_GIVEN", "NO_PLOT", 5, 1, 0.8, 0.01, 0.0, 0.02, 1.0 + t, 0 * t).to_dict()
    fields[field] = value  # an ambiguous truth value, an OverflowError, a ComplexWarning
    with pytest.raises(SimulationError) as caught:
        start_simulation(fields)
    assert caught.value.code == "INVALID_STRUCT_ERROR"
