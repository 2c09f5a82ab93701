"""Fuzz the simulators: simulate, Simulator's constructor and methods, and LiveSimulator's start/push/advance_to/finish."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from core import COLUMNS, Arm, LiveSimulator, Simulator, simulate
from core.live import CATCH_UP_TIME_CONSTANTS
from core.vocabulary import RunStatus
from tests.fuzz.contract import assert_finite, assert_finite_run, outcome, refused
from tests.fuzz.strategies import (
    arguments,
    arms,
    bad_values,
    edges,
    elbows,
    fuzz_settings,
    gains,
    is_real,
    modes,
    references,
    ring_point,
    solvers,
    speeds,
    steps,
    tame,
    times,
)

FUZZ = fuzz_settings(40)


@st.composite
def simulation_arguments(draw: st.DrawFn) -> dict[str, Any]:
    arm = draw(arms)
    valid = {
        "arm": st.just(arm),
        "reference": references(arm),
        "vmax": speeds,
        "gain": gains,
        "solver": solvers,
        "elbow": elbows,
        "mode": modes,
    }
    return draw(arguments(valid))


@FUZZ
@given(simulation_arguments())
def test_simulate(args: dict[str, Any]) -> None:
    run = outcome(simulate, **args)
    if not refused(run):
        assert_finite_run(run, increasing=True)
        assert run.status is RunStatus.OK and len(run) == len(args["reference"])
    elif run.error.partial is not None:
        assert len(run.error.partial) <= len(args["reference"])


#: A method of Simulator and its arguments: mostly plausible counts and times, sometimes anything.
simulator_calls = st.one_of(
    st.tuples(st.just("advance"), st.one_of(st.none(), st.integers(-3, 50), bad_values).map(lambda v: (v,))),
    st.tuples(st.just("advance_to"), st.one_of(st.floats(-3, 3), bad_values).map(lambda v: (v,))),
    st.tuples(
        st.just("rows"),
        st.tuples(st.one_of(st.integers(-3, 50), bad_values), st.one_of(st.none(), st.integers(-3, 50), bad_values)),
    ),
    st.tuples(st.just("result"), st.just(())),
    st.tuples(st.just("run"), st.just(())),
)


@FUZZ
@given(simulation_arguments(), st.lists(simulator_calls, max_size=6))
def test_simulator_methods(args: dict[str, Any], calls: list[tuple[str, tuple[Any, ...]]]) -> None:
    simulator = outcome(Simulator, **args)
    if refused(simulator):
        return
    n = len(args["reference"])
    for name, call_args in calls:
        value = outcome(getattr(simulator, name), *call_args)
        if refused(value):
            assert simulator.error is not None or name in ("advance", "advance_to", "rows")
            continue
        if name in ("advance", "advance_to"):
            assert isinstance(value, int) and 1 <= value <= n
        elif name == "rows":
            assert value.ndim == 2 and value.shape[1] == len(COLUMNS) and value.shape[0] <= len(simulator)
            assert_finite(value)
        else:
            assert_finite_run(value, increasing=True)
        assert 0 <= len(simulator) <= n
    assert_finite_run(simulator.result(), increasing=True)


@st.composite
def live_arguments(draw: st.DrawFn) -> dict[str, Any]:
    valid = {
        "arm": arms,
        "vmax": speeds,
        "h": steps,
        "gain": gains,
        "solver": solvers,
        "elbow": elbows,
        "edge": edges,
    }
    args = draw(arguments(valid))
    args["h"] = tame(args["h"])
    return args


@st.composite
def cursor_moves(draw: st.DrawFn, arm: Arm) -> list[tuple[str, tuple[Any, ...]]]:
    """A live run's driving: start, pushes moving about the ring, advance_to, finish; some arguments hostile."""
    u = draw(st.floats(0.05, 0.95))
    angle = draw(st.floats(-math.pi, math.pi))
    t = draw(times)
    x, y = ring_point(arm, u, angle)
    moves: list[tuple[str, tuple[Any, ...]]] = [
        ("start", tuple(draw(arguments({"t": st.just(t), "x": st.just(x), "y": st.just(y)}, max_bad=1)).values()))
    ]
    for _ in range(draw(st.integers(0, 12))):
        kind = draw(st.sampled_from(["push", "push", "push", "advance_to", "other"]))
        if kind == "push":
            t += draw(st.sampled_from([0.0, 0.001, 0.01, 0.03, 0.1, -0.01]))
            u += draw(st.floats(-0.3, 0.3))
            angle += draw(st.floats(-0.5, 0.5))
            x, y = ring_point(arm, u, angle)
            sample = draw(arguments({"t": st.just(t), "x": st.just(x), "y": st.just(y)}, max_bad=1))
            moves.append(("push", tuple(sample.values())))
        elif kind == "advance_to":
            moves.append(("advance_to", (draw(st.one_of(st.just(t), st.floats(t - 1, t + 1), bad_values)),)))
        else:
            name = draw(st.sampled_from(["start", "rows", "latest", "result", "finish", "release", "stop"]))
            call_args: tuple[Any, ...] = (t, x, y) if name == "start" else ()
            if name == "rows":
                call_args = (draw(st.one_of(st.integers(-2, 5), bad_values)),)
            moves.append((name, call_args))
    moves.append(("finish", ()))
    return moves


@FUZZ
@given(live_arguments(), st.data())
def test_live_simulator(args: dict[str, Any], data: st.DataObject) -> None:
    live = outcome(LiveSimulator, **args)
    if refused(live):
        return
    for name, call_args in data.draw(cursor_moves(live.arm)):
        if name == "release" and CATCH_UP_TIME_CONSTANTS / (live.gain * live.h) > 20_000:
            # Valid, but a low gain's catch-up lasts 5 / K seconds: up to the core's cap of 10,000,000 samples.
            continue
        value = outcome(getattr(live, name), *call_args)
        if refused(value):
            continue
        if name == "advance_to":
            assert isinstance(value, int) and value == len(live)
        elif name in ("rows", "latest"):
            assert_finite(value)
        elif name in ("result", "finish", "stop"):
            assert_finite_run(value, increasing=True)
        if live.started:
            assert_finite(live.time)
            assert_finite(live.cursor_samples)
    final = live.finish()
    assert_finite_run(final, increasing=True)
    assert final is live.finish()
    if live.started:
        after = outcome(live.push, live.time + 1.0, 1.0, 0.0)
        assert refused(after) and after.code == "ARG_ERROR"
        assert live.nbytes > 0 and np.asarray(live.cursor_samples).shape[1] == 3
        assert is_real(live.time)
