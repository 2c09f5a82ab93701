"""app.api's start_offset and start_q keywords: the run core makes, the struct's start pose, and what is refused."""

from __future__ import annotations

import math
import sys
import types

import numpy as np
import pytest

from app.api import prepare_simulation, run_simulation, start_simulation
from core import COLUMNS, Reference, SimulationError, colon, simulate
from tests.common import ARM

TMIN, TMAX, H_STEP = -0.1, 1.0, 0.001
T = colon(TMIN, H_STEP, TMAX)
XS, YS = 0.6 * np.cos(T), 0.6 * np.sin(T)
GIVEN = ("OFFLINE_GIVEN", "NO_PLOT", 1, 1, 0.8, H_STEP, TMIN, TMAX, XS, YS)


@pytest.mark.parametrize("start", [{"start_offset": (0.05, -0.02)}, {"start_q": (0.3, -1.2)}])
@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_the_keywords_give_the_run_core_makes(start: dict[str, tuple[float, float]], solver: str) -> None:
    sim = prepare_simulation(*GIVEN, solver=solver, **start)
    outputs = start_simulation(sim)
    reference = Reference.from_samples(XS, YS, H_STEP, tmin=TMIN, tmax=TMAX)
    wanted = simulate(ARM, reference, 1.0, solver=solver, **start)
    for column, name in zip(outputs, COLUMNS, strict=True):
        assert np.array_equal(column[0], getattr(wanted, name)), name
    # The struct's start pose is the one the run starts from.
    assert (sim.q1_initial[0], sim.q2_initial[0]) == (wanted.q1[0], wanted.q2[0])
    assert math.hypot(wanted.dx[0], wanted.dy[0]) > 0.01


def test_the_offset_is_the_first_error_and_dies_out() -> None:
    run = run_simulation(prepare_simulation(*GIVEN, solver="rk4", start_offset=(0.05, 0.0)))[0]
    assert run.ok and run.dx[0] == pytest.approx(0.05, abs=1e-12) and run.dy[0] == pytest.approx(0.0, abs=1e-12)
    assert run.error_norm[-1] < 0.05 * math.exp(-10.0 * 1.1) * 1.01


def test_without_the_keywords_the_description_is_as_before() -> None:
    sim = prepare_simulation(*GIVEN)
    assert (sim.start_offset, sim.start_q, sim.start) == (None, None, None)
    assert (sim.q1_initial[0], sim.q2_initial[0]) == ARM.inverse(float(XS[0]), float(YS[0]), "up")


def test_a_dict_carries_the_start() -> None:
    sim = prepare_simulation(*GIVEN, start_q=(0.3, -1.2))
    struct = sim.to_dict()
    assert struct["start_q"] == (0.3, -1.2) and struct["start_offset"] is None
    assert np.array_equal(start_simulation(struct)[1][0], start_simulation(sim)[1][0])
    struct["start_q"] = [0.3, -1.2]  # a plain list, as from a file
    assert start_simulation(struct)[1][0][0] == 0.3


@pytest.mark.parametrize(
    ("keywords", "code", "message"),
    [
        ({"start_offset": (0.01, 0.0), "start_q": (0.1, -1.0)}, "ARG_ERROR", "not both"),
        ({"start_offset": (math.nan, 0.0)}, "ARG_ERROR", "start_offset dx0 must be a finite number"),
        ({"start_q": (0.1, "a")}, "ARG_ERROR", "start_q q2 must be a number"),
        ({"start_offset": (2.0, 0.0)}, "FIRST_POINT_NOT_REACHABLE_ERROR", "start point"),
        ({"start_q": (0.1, math.pi)}, "SINGULAR_CONFIGURATION_ERROR", "start pose"),
    ],
)
def test_prepare_refuses_a_bad_start(keywords: dict[str, object], code: str, message: str) -> None:
    with pytest.raises(SimulationError, match=message) as caught:
        prepare_simulation(*GIVEN, **keywords)  # type: ignore[arg-type]
    assert caught.value.code == code


@pytest.mark.parametrize(
    ("value", "code"),
    [("0.1 0.2", "INVALID_STRUCT_ERROR"), ([0.1], "INVALID_STRUCT_ERROR"), ([0.1, math.inf], "ARG_ERROR")],
)
def test_a_dict_with_a_bad_start_is_refused(value: object, code: str) -> None:
    struct = prepare_simulation(*GIVEN).to_dict()
    struct["start_offset"] = value
    with pytest.raises(SimulationError) as caught:
        start_simulation(struct)
    assert caught.value.code == code


def test_the_window_modes_take_the_start_and_hand_it_on(monkeypatch: pytest.MonkeyPatch) -> None:
    """Given, drawn and live descriptions reach the window with their start_q or start_offset."""
    seen = []
    fake_gui = types.ModuleType("app.window.gui")
    fake_gui.run_scripted = lambda description: seen.append(description) or []  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "app.window.gui", fake_gui)
    given = prepare_simulation(
        "OFFLINE_GIVEN", "PLOT_NO_LINKS", 1, 1, 0.8, H_STEP, TMIN, TMAX, XS, YS, start_q=(0.3, -1.2)
    )
    assert (given.q1_initial[0], given.q2_initial[0]) == (0.3, -1.2)
    drawn = prepare_simulation("OFFLINE_MANUAL", "PLOT_WITH_LINKS", 1, 1, 0.8, H_STEP, start_offset=(0.01, 0.0))
    online = {"h_step": 1e-3, "l1": 1, "l2": 0.8, "vmax": 1, "sw": -1, "plot_mode_num": 2, "start_offset": (0.01, 0)}
    for sim in (given, drawn, online):
        assert start_simulation(sim) == ([], [], [], [], [], [], [])
    assert [description.start.keywords() for description in seen] == [
        {"start_q": (0.3, -1.2)},
        {"start_offset": (0.01, 0.0)},
        {"start_offset": (0.01, 0.0)},
    ]
