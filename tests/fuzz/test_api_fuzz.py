"""Fuzz app.api: prepare_simulation's arguments, and start_simulation / run_simulation with mangled descriptions."""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any
from unittest import mock

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from app.api import SimulationDescription, prepare_simulation, run_simulation, start_simulation
from app.headless import api
from core import Arm
from tests.fuzz.contract import assert_finite, assert_finite_run, outcome, refused
from tests.fuzz.strategies import (
    arguments,
    bad_values,
    edges,
    elbows,
    fuzz_settings,
    gains,
    paths,
    solvers,
    speeds,
    times,
)

FUZZ = fuzz_settings(40)
#: app.api's own code, besides core's: the window could not be opened.
API_CODES = ("GUI_UNAVAILABLE_ERROR",)
#: prepare_simulation warns (as the original) when it clamps h_step to 0.01 s: expected, not a finding.
pytestmark = pytest.mark.filterwarnings("ignore:h_step = .* is more than:UserWarning")
MODES = st.sampled_from(["OFFLINE_GIVEN", "OFFLINE_GIVEN", "OFFLINE_MANUAL", "ONLINE"])
PLOT_MODES = st.sampled_from(["NO_PLOT", "NO_PLOT", "PLOT_NO_LINKS", "PLOT_WITH_LINKS"])


@contextmanager
def no_window() -> Iterator[list[SimulationDescription]]:
    """Runs that need the window get none: the description reaches the window's entry point, which returns no runs."""
    opened: list[SimulationDescription] = []

    def fake_window(description: SimulationDescription) -> list[Any]:
        opened.append(description)
        return []

    with mock.patch.object(api, "_run_in_window", fake_window):
        yield opened


@st.composite
def prepare_arguments(draw: st.DrawFn) -> dict[str, Any]:
    xs, ys = draw(paths(Arm(1.0, 0.8), max_size=30))
    h = draw(st.floats(0.005, 0.02))
    tmin = draw(times)
    shape = draw(st.sampled_from(["list", "array", "row", "column"]))

    def shaped(values: list[float]) -> Any:
        if shape == "list":
            return values
        array = np.array(values)
        return {"array": array, "row": array.reshape(1, -1), "column": array.reshape(-1, 1)}[shape]

    valid = {
        "mode": MODES,
        "plot_mode": PLOT_MODES,
        "vmax": speeds,
        "l1": st.just(1.0),
        "l2": st.just(0.8),
        "h_step": st.just(h),
        "tmin": st.just(tmin),
        "tmax": st.just(tmin + (len(xs) - 1) * h),
        "xs": st.just(shaped(xs)),
        "ys": st.just(shaped(ys)),
        "gain": gains,
        "solver": solvers,
        "elbow": elbows,
        "edge": edges,
    }
    return draw(arguments(valid, max_bad=2))


def check_outputs(outputs: Any, runs: int) -> None:
    """start_simulation's seven lists, one finite array per run each, of one length per run."""
    assert isinstance(outputs, tuple) and len(outputs) == 7
    for column in outputs:
        assert isinstance(column, list) and len(column) == runs
        for array in column:
            assert_finite(array)
    for index in range(runs):
        assert len({outputs[k][index].size for k in range(7)}) == 1


@FUZZ
@given(prepare_arguments())
def test_prepare_and_start(args: dict[str, Any]) -> None:
    positional = [
        args.pop(name) for name in ("mode", "plot_mode", "vmax", "l1", "l2", "h_step", "tmin", "tmax", "xs", "ys")
    ]
    description = outcome(prepare_simulation, *positional, extra_codes=API_CODES, **args)
    if refused(description):
        return
    assert isinstance(description, SimulationDescription)
    with no_window():
        outputs = outcome(start_simulation, description, extra_codes=API_CODES)
    if not refused(outputs):
        check_outputs(outputs, description.n if description.headless else 0)


#: Values that are nearly right for a field: other modes, numpy integers, tables of odd numbers.
_tables = st.lists(
    st.lists(
        st.one_of(st.floats(-2, 2), st.floats(), st.sampled_from([1e308, -1e308, 5e-324])), min_size=3, max_size=3
    ),
    min_size=1,
    max_size=4,
).map(np.array)
CLOSE_VALUES: dict[str, st.SearchStrategy[Any]] = {
    "sw": st.sampled_from([1, 2, -1, 0, 3, np.int64(1), np.int8(-1), 1.0, np.array([1, 1]), np.array(1)]),
    "plot_mode_num": st.sampled_from([0, 1, 2, 3, -1, np.int64(0), 0.0, np.array([0, 0])]),
    "n": st.sampled_from([0, 1, 2, -1, np.int64(1), 10**400]),
    "xstar": st.one_of(st.tuples(_tables), st.tuples(_tables, _tables), st.lists(_tables, max_size=2)),
    "xstardot": st.one_of(st.tuples(_tables), st.lists(_tables, max_size=2)),
    "tmin": st.sampled_from([(0.0,), 0.0, [0.0, 1.0], np.array([0.0]), (math.nan,), ("0",)]),
    "h_step": st.sampled_from([1e-300, 5e-324, 1e300, 0.02, np.float64(0.001), np.float32(0.001)]),
    "solver": st.sampled_from(["rk4", "euler", "RK4", b"rk4"]),
}


@st.composite
def struct_arguments(draw: st.DrawFn) -> dict[str, Any]:
    """A valid description's fields as a dict, with some replaced by hostile values or removed."""
    xs, ys = draw(paths(Arm(1.0, 0.8), min_size=2, max_size=20))
    h = draw(st.sampled_from([0.001, 0.01]))
    description = prepare_simulation("OFFLINE_GIVEN", "NO_PLOT", 5.0, 1.0, 0.8, h, 0.0, (len(xs) - 1) * h, xs, ys)
    fields = description.to_dict()
    for name in draw(st.sets(st.sampled_from(sorted(fields)), max_size=3)):
        choice = draw(st.sampled_from(["bad", "bad", "delete", "close"]))
        if choice == "bad":
            fields[name] = draw(bad_values)
        elif choice == "delete":
            del fields[name]
        else:
            fields[name] = draw(CLOSE_VALUES.get(name, bad_values))
    if draw(st.booleans()):
        fields[draw(st.sampled_from(["plot_mode_number", "extra", "n"]))] = draw(bad_values)
    return fields


@FUZZ
@given(struct_arguments(), st.sampled_from([start_simulation, run_simulation]))
def test_start_with_a_mangled_struct(fields: dict[str, Any], start: Any) -> None:
    with no_window():
        outputs = outcome(start, fields, extra_codes=API_CODES)
    if refused(outputs):
        return
    if start is run_simulation:
        for run in outputs:
            assert_finite_run(run)
    else:
        check_outputs(outputs, len(outputs[0]))


@FUZZ
@given(bad_values)
def test_start_with_anything(sim: Any) -> None:
    with no_window():
        for start in (start_simulation, run_simulation):
            outputs = outcome(start, sim, extra_codes=API_CODES)
            assert refused(outputs), outputs


def test_the_report_example_runs() -> None:
    t = -0.1 + np.arange(1101) * 0.001
    sim = prepare_simulation("OFFLINE_GIVEN", "NO_PLOT", 1, 1, 0.8, 0.001, -0.1, 1.0, 0.6 * np.cos(t), 0.6 * np.sin(t))
    outputs = start_simulation(sim)
    check_outputs(outputs, 1)
    assert outputs[0][0].size == 1101 and math.isclose(outputs[0][0][-1], 1.0)
