"""Offline runs: the report's examples, the accuracy target, the discrete Euler law, and runs that stop early."""

from __future__ import annotations

import math

import numpy as np
import pytest

from core import (
    COLUMNS,
    ArgError,
    Arm,
    FirstPointNotReachableError,
    LiveSimulator,
    MaxSpeedExceededError,
    ModeError,
    PointNotReachableError,
    Reference,
    RunResult,
    Simulator,
    SingularConfigurationError,
    UnstableIntegrationError,
    simulate,
)
from tests.common import ARM


@pytest.fixture(scope="module")
def example_1() -> Reference:
    return Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1, 0.001)


@pytest.fixture(scope="module")
def benchmark() -> Reference:
    return Reference.from_expression("0.7*cos(10*t)", "0.7*sin(10*t) + 0.01", 0, 6, 0.001)


def assert_finite(run: RunResult) -> None:
    assert np.all(np.isfinite(run.columns()))


def test_report_example_1_runs_to_the_end(example_1: Reference) -> None:
    run = simulate(ARM, example_1, vmax=1.0)
    assert run.ok and run.status == "ok" and run.message == ""
    assert len(run) == 1101
    np.testing.assert_array_equal(run.t, example_1.t)
    assert run.max_error < 1e-9
    assert (run.mode, run.l1, run.l2, run.vmax, run.h, run.gain, run.solver, run.elbow) == (
        "OFFLINE_GIVEN",
        1.0,
        0.8,
        1.0,
        0.001,
        10.0,
        "rk4",
        "up",
    )
    np.testing.assert_allclose(run.dx, run.x - example_1.x, atol=0)
    x, y = ARM.forward(run.q1, run.q2)
    np.testing.assert_array_equal(run.x, x)
    np.testing.assert_array_equal(run.y, y)


def test_benchmark_meets_the_accuracy_target_with_rk4(benchmark: Reference) -> None:
    run = simulate(ARM, benchmark, vmax=100.0, solver="rk4")
    assert run.ok and len(run) == 6001
    assert run.max_abs_dx <= 1e-8
    assert float(np.max(np.abs(run.dy))) <= 1e-8


def test_euler_is_far_less_accurate_on_the_benchmark(benchmark: Reference) -> None:
    run = simulate(ARM, benchmark, vmax=100.0, solver="euler")
    assert run.ok
    assert 1e-4 < run.max_abs_dx < 1e-2


def plain_euler(arm: Arm, reference: Reference, gain: float, elbow: str) -> tuple[list[float], list[float]]:
    """The discrete law written out with a 2x2 inverse, independently of the core's kernel."""
    q1, q2 = arm.inverse(reference.x[0], reference.y[0], elbow)
    q1s, q2s = [q1], [q2]
    h = reference.h
    for k in range(len(reference) - 1):
        x, y = arm.forward(q1, q2)
        ux = reference.vx[k] - gain * (x - reference.x[k])
        uy = reference.vy[k] - gain * (y - reference.y[k])
        (a, b), (c, d) = arm.jacobian(q1, q2)
        det = a * d - b * c
        q1 = q1 + h * (d * ux - b * uy) / det
        q2 = q2 + h * (a * uy - c * ux) / det
        q1s.append(q1)
        q2s.append(q2)
    return q1s, q2s


@pytest.mark.parametrize("elbow, gain", [("up", 10.0), ("down", 3.5)])
def test_euler_reproduces_the_discrete_law_step_by_step(example_1: Reference, elbow: str, gain: float) -> None:
    run = simulate(ARM, example_1, vmax=1.0, gain=gain, solver="euler", elbow=elbow)
    q1s, q2s = plain_euler(ARM, example_1, gain, elbow)
    assert len(run) == len(q1s) == 1101
    np.testing.assert_allclose(run.q1, q1s, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.q2, q2s, rtol=0, atol=1e-12)


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_run_starts_at_the_inverse_kinematics_of_its_first_point(example_1: Reference, elbow: str) -> None:
    run = simulate(ARM, example_1, vmax=1.0, elbow=elbow)
    assert (run.q1[0], run.q2[0]) == ARM.inverse(example_1.x[0], example_1.y[0], elbow)
    assert abs(run.dx[0]) < 1e-15 and abs(run.dy[0]) < 1e-15
    assert np.all(run.q2 < 0) if elbow == "up" else np.all(run.q2 > 0)


def test_a_one_sample_reference_is_a_one_sample_run() -> None:
    run = simulate(ARM, Reference.from_samples([1.0], [0.5], h=0.01), vmax=1.0)
    assert run.ok and len(run) == 1


def test_advancing_in_pieces_gives_the_same_run(benchmark: Reference) -> None:
    whole = simulate(ARM, benchmark, vmax=100.0)
    simulator = Simulator(ARM, benchmark, vmax=100.0)
    assert len(simulator) == 1 and not simulator.finished
    assert simulator.advance(10) == 11
    assert simulator.advance_to(0.5) == 501
    for _ in range(7):
        simulator.advance(777)
    assert simulator.advance() == 6001 and simulator.finished
    pieces = simulator.result()
    for name in COLUMNS:
        np.testing.assert_array_equal(getattr(pieces, name), getattr(whole, name), err_msg=name)
    rows = simulator.rows(100, 110)
    np.testing.assert_array_equal(rows[:, 1], whole.q1[100:110])


# ------------------------------------------------------------------ runs that stop
def test_unreachable_first_point_fails_before_any_step() -> None:
    reference = Reference.from_samples([2.1, 1.5], [0.0, 0.0], h=0.1)
    with pytest.raises(FirstPointNotReachableError) as caught:
        simulate(ARM, reference, vmax=100.0)
    assert caught.value.message.startswith("First point (2.10, 0.00) is outside the reachable ring 0.20 < r < 1.80")
    assert caught.value.partial is not None and len(caught.value.partial) == 0


def test_leaving_the_ring_keeps_the_run_so_far() -> None:
    # x = 1.205 + t leaves the ring at t = 0.6 (sample 61 of 101).
    reference = Reference.from_expression("1.205 + t", "0*t", 0.0, 1.0, 0.01)
    with pytest.raises(PointNotReachableError) as caught:
        simulate(ARM, reference, vmax=10.0)
    error = caught.value
    assert "t = 0.6 s" in error.message and "(1.805, 0.000)" in error.message
    partial = error.partial
    assert partial is not None and partial.status == "POINT_NOT_REACHABLE_ERROR"
    assert partial.message == error.message
    assert len(partial) == 60 and partial.t[-1] == pytest.approx(0.59)
    assert_finite(partial)
    # Nothing is lost or changed: the partial run is the start of the run that stops in time.
    before = Reference.from_samples(reference.x[:60], reference.y[:60], h=0.01)
    complete = simulate(ARM, before, vmax=10.0)
    for name in ("q1", "q2", "x", "y"):
        np.testing.assert_array_equal(getattr(partial, name), getattr(complete, name), err_msg=name)


def test_too_fast_reference_stops_where_it_speeds_past_vmax() -> None:
    # vx = t: over vmax = 0.5 from t = 0.5 on.
    reference = Reference.from_expression("1.0 + 0.5*t**2", "0.2 + 0*t", 0.0, 1.0, 0.01)
    violation = reference.check(ARM, vmax=0.5)
    assert violation is not None
    with pytest.raises(MaxSpeedExceededError) as caught:
        simulate(ARM, reference, vmax=0.5)
    error = caught.value
    assert error.message == violation.message
    assert violation.index == 50 and f"at {violation.value:.4g} m/s along x" in error.message
    assert f"t = {violation.t:.4g} s" in error.message
    assert error.partial is not None and len(error.partial) == violation.index + 1
    assert error.partial.status == "MAX_SPEED_EXCEEDED_ERROR"
    assert_finite(error.partial)


def test_a_stopped_simulator_raises_the_same_error_again() -> None:
    reference = Reference.from_expression("1.2 + t", "0*t", 0.0, 1.0, 0.01)
    simulator = Simulator(ARM, reference, vmax=10.0)
    simulator.advance(20)
    with pytest.raises(PointNotReachableError) as first:
        simulator.advance()
    with pytest.raises(PointNotReachableError) as second:
        simulator.advance(1)
    assert first.value is second.value
    assert simulator.finished and simulator.result().status == "POINT_NOT_REACHABLE_ERROR"


def test_singular_start_on_the_inner_circle() -> None:
    # abs(1 - 0.8) is 0.19999999999999996 in floating point, so (0.2, 0) passes the strict
    # ring test, but the arm is folded flat there (q2 = -pi) and cannot be inverted.
    reference = Reference.from_samples([0.2, 0.25, 0.3], [0.0, 0.0, 0.0], h=0.1)
    with pytest.raises(SingularConfigurationError, match="singular configuration at t = 0 s") as caught:
        simulate(ARM, reference, vmax=1.0)
    partial = caught.value.partial
    assert partial is not None and len(partial) == 1 and partial.status == "SINGULAR_CONFIGURATION_ERROR"
    assert_finite(partial)


def test_singular_near_the_origin_of_an_equal_link_arm() -> None:
    arm = Arm(1.0, 1.0)
    reference = Reference.from_samples([1e-10, 0.5], [0.0, 0.0], h=0.1)
    with pytest.raises(SingularConfigurationError):
        simulate(arm, reference, vmax=10.0)


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_overflowing_steps_stop_as_diverged_without_nan(example_1: Reference, solver: str) -> None:
    with pytest.raises(UnstableIntegrationError) as caught:
        simulate(ARM, example_1, vmax=1.0, gain=1e308, solver=solver)
    assert caught.value.partial is not None
    assert_finite(caught.value.partial)


@pytest.mark.parametrize(
    "options",
    [
        {"vmax": 0.0},
        {"vmax": math.nan},
        {"vmax": "fast"},
        {"gain": -1.0},
        {"gain": math.inf},
        {"solver": "midpoint"},
        {"elbow": "left"},
    ],
)
def test_bad_parameters_are_arg_error(example_1: Reference, options: dict[str, object]) -> None:
    settings: dict[str, object] = {"vmax": 1.0, **options}
    with pytest.raises(ArgError):
        simulate(ARM, example_1, **settings)  # type: ignore[arg-type]


def test_unknown_mode_is_mode_error() -> None:
    reference = Reference.from_samples([0.5, 0.6], [0.0, 0.0], h=0.1)
    with pytest.raises(ModeError):
        Simulator(Arm(1.0, 0.8), reference, vmax=10.0, mode="SIDEWAYS")


def test_the_simulators_rows_are_exactly_its_results_columns(example_1: Reference) -> None:
    """Handed out in pieces, they are the result's columns, and those of the same run computed in one go."""
    simulator = Simulator(ARM, example_1, vmax=1.0)
    pieces = [simulator.rows(0, 1)]
    while not simulator.finished:
        start = len(simulator)
        simulator.advance(137)
        pieces.append(simulator.rows(start, len(simulator)))
    rows = np.concatenate(pieces)
    assert rows.shape == (len(example_1), 7)
    assert np.array_equal(rows, simulator.result().columns())
    # And the same run computed in one go: the tip and the error do not depend on the pieces.
    assert simulate(ARM, example_1, 1.0).same_as(simulator.result())


# Regressions found by the fuzz tests (tests/fuzz): each was a traceback, not a documented error.
def test_simulator_methods_refuse_bad_counts_and_times() -> None:
    reference = Reference.from_samples([1.0, 1.01, 1.02], [0.0, 0.0, 0.0], 0.01)
    simulator = Simulator(ARM, reference, vmax=5.0)
    for call in (
        lambda: simulator.rows(b"x"),  # type: ignore[arg-type]  # TypeError
        lambda: simulator.rows(-1),  # a slice of the wrong length: ValueError
        lambda: simulator.advance("3"),  # type: ignore[arg-type]  # int("3") was taken
        lambda: simulator.advance_to(math.nan),  # "cannot convert float NaN to integer"
    ):
        with pytest.raises(ArgError):
            call()
    assert simulator.advance_to(math.inf) == 3  # OverflowError before: every sample instead
    assert simulator.advance_to(-math.inf) == 3


def test_live_simulator_methods_refuse_bad_arguments() -> None:
    live = LiveSimulator(ARM, vmax=5.0, h=0.01)
    with pytest.raises(ArgError):
        live.latest()  # IndexError before start
    live.start(0.0, 1.0, 0.0)
    assert live.advance_to(-math.inf) == 1  # OverflowError
    with pytest.raises(ArgError):
        live.rows(b"x")  # type: ignore[arg-type]  # TypeError


def test_live_runs_far_from_t_0_or_the_ring_end_without_warnings() -> None:
    live = LiveSimulator(ARM, vmax=5.0, h=0.01)
    with pytest.raises(ArgError, match="lost to rounding"):  # every sample was recorded at t = 1e17
        live.start(1e17, 1.0, 0.0)
    for edge, code in (("stop", "POINT_NOT_REACHABLE_ERROR"), ("follow", "SINGULAR_CONFIGURATION_ERROR")):
        live = LiveSimulator(ARM, vmax=1.0, h=0.01, edge=edge)
        live.start(0.0, 1.0, 0.0)
        live.push(0.05, -1.7976931348623157e308, 0.0)  # interpolating towards it overflowed, with a RuntimeWarning
        live.push(0.1, 1.0, 0.0)
        assert live.finish().status == code
