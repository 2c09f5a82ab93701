"""simulate_batch: each run of a batch equals simulate's run for the same inputs, failures and partial data included."""

from __future__ import annotations

import math
import weakref
from typing import Any

import numpy as np
import pytest

import core.batch as batch_module
from core import (
    COLUMNS,
    ArgError,
    Arm,
    Reference,
    RunResult,
    SimulationError,
    simulate,
    simulate_batch,
)
from core.batch import release_spare_memory
from core.errors import InvalidInputSizeError
from core.kernel_path import KERNEL_VARIABLE
from tests.common import ARM


@pytest.fixture(autouse=True)
def stepped_together(monkeypatch: pytest.MonkeyPatch) -> None:
    # These tests are of the vectorised loop: batches of any size step together here (simulate_batch otherwise
    # runs small ones one by one; see test_small_batches_go_run_by_run_and_large_ones_together), on the Python path
    # (the compiled one, each run by its compiled loop, is held to it in tests/core/test_compiled.py).
    monkeypatch.setattr(batch_module, "STEPPED_TOGETHER_FROM", dict.fromkeys(batch_module.STEPPED_TOGETHER_FROM, 1))
    monkeypatch.setenv(KERNEL_VARIABLE, "python")


# The report's benchmark path, shortened to 1 s.
CIRCLE = Reference.from_expression("0.7*cos(10*t)", "0.7*sin(10*t) + 0.01", 0.0, 1.0, 0.001)
METADATA = ("mode", "l1", "l2", "vmax", "h", "gain", "solver", "elbow", "status", "message")


def alone(arm: Arm, reference: Reference, vmax: float, gain: float, solver: str, elbow: str, offset: Any) -> RunResult:
    """What simulate gives for one run: its result, or the partial run of its error."""
    try:
        return simulate(arm, reference, vmax, gain, solver, elbow, start_offset=offset)
    except SimulationError as error:
        assert isinstance(error.partial, RunResult), error
        return error.partial


def assert_same(batch_run: RunResult, single: RunResult, solver: str) -> None:
    """Equal metadata and length; columns equal to the bit (Euler) or within 1e-12 (RK4)."""
    for name in METADATA:
        assert getattr(batch_run, name) == getattr(single, name), name
    assert len(batch_run) == len(single)
    for name in COLUMNS:
        mine, theirs = getattr(batch_run, name), getattr(single, name)
        if solver == "euler":
            assert np.array_equal(mine, theirs), name
        else:
            assert np.all(np.abs(mine - theirs) <= 1e-12), (name, float(np.max(np.abs(mine - theirs))))


def check_batch(solver: str, arms: list[Arm], refs: list[Reference], vmax: list[float], gains: list[float],
                elbows: list[str], offsets: list[Any]) -> list[RunResult]:  # fmt: skip
    runs = simulate_batch(arms, refs, vmax, gains, solver, elbows, offsets)
    assert len(runs) == len(refs)
    for k, run in enumerate(runs):
        assert_same(run, alone(arms[k], refs[k], vmax[k], gains[k], solver, elbows[k], offsets[k]), solver)
    return runs


def test_numpy_sin_and_cos_are_the_math_modules_here() -> None:
    # The premise of Euler's bit-for-bit equality: numpy's float64 sin and cos give libm's values on this machine,
    # from small angles to the large ones a long or diverging run reaches.
    rng = np.random.default_rng(1)
    angles = np.concatenate([rng.uniform(-scale, scale, 20_000) for scale in (1.0, 4.0, 100.0, 1e6, 1e15)])
    assert np.array_equal(np.sin(angles), [math.sin(a) for a in angles])
    assert np.array_equal(np.cos(angles), [math.cos(a) for a in angles])


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_every_parameter_varied_run_by_run(solver: str) -> None:
    # Same sample count (1001), different steps: h varies with the reference.
    slow = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 2.0, 0.002)
    line = Reference.from_samples(np.linspace(0.9, 1.2, 1001), np.linspace(-0.3, 0.4, 1001), h=0.0005)
    refs = [CIRCLE, CIRCLE, slow, line, CIRCLE, line, slow]
    arms = [ARM, Arm(1.2, 0.6), ARM, Arm(0.9, 0.9), Arm(1.0, 0.75), ARM, Arm(1.1, 0.7)]
    vmax = [100.0, 50.0, 2.0, 5.0, 100.0, 3.0, 1.0]
    gains = [10.0, 1.0, 100.0, 3.0, 400.0, 0.5, 25.0]
    elbows = ["up", "down", "up", "down", "up", "up", "down"]
    offsets: list[Any] = [None, (0.05, 0.0), (0.0, -0.1), None, (0.02, 0.03), (-0.05, 0.05), None]
    runs = check_batch(solver, arms, refs, vmax, gains, elbows, offsets)
    assert all(run.ok for run in runs)
    assert len({float(run.q1[-1]) for run in runs}) == len(runs)  # the runs really differ


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_runs_failing_at_different_steps_match_simulate(solver: str) -> None:
    """Each run's status, message and samples are simulate's, for every way a run can fail."""
    leaving = Reference.from_samples(np.linspace(1.0, 1.9, 500), np.zeros(500), h=0.001)  # leaves the ring
    speeding = Reference.from_samples(np.r_[np.full(300, 1.0), 1.0 + 0.01 * np.arange(1, 201)], np.zeros(500), h=0.001)
    # Into the origin of an equal-link arm, and held there: folded flat (singular) in the middle of the run.
    inward = np.linspace(0.5, 1e-12, 100)
    through = Reference.from_samples(np.r_[inward, np.full(50, 1e-12)], np.zeros(150), h=0.01)
    # 0.25 - 0.05 is 0.2, just inside the inner circle 0.19999999999999996 in floating point: q2 = -pi there.
    near_inside = Reference.from_samples([0.25, 0.3, 0.35], [0.0, 0.0, 0.0], h=0.1)
    outside = Reference.from_samples([2.0, 1.0], [0.0, 0.0], h=0.001)  # first point out of reach: no sample
    cases: list[tuple[Arm, Reference, float, float, Any, str]] = [
        (ARM, CIRCLE, 100.0, 10.0, None, "ok"),
        (ARM, leaving, 100.0, 10.0, None, "POINT_NOT_REACHABLE_ERROR"),
        (ARM, speeding, 5.0, 10.0, None, "MAX_SPEED_EXCEEDED_ERROR"),
        (ARM, CIRCLE, 100.0, 2500.0 if solver == "euler" else 3000.0, None, "UNSTABLE_INTEGRATION_ERROR"),
        (ARM, CIRCLE, 100.0, 1e308, None, "UNSTABLE_INTEGRATION_ERROR"),  # overflows at the first step
        (Arm(1.0, 1.0), through, 100.0, 150.0, None, "SINGULAR_CONFIGURATION_ERROR"),
        (ARM, outside, 100.0, 10.0, None, "FIRST_POINT_NOT_REACHABLE_ERROR"),
        (ARM, CIRCLE, 100.0, 10.0, (5.0, 0.0), "FIRST_POINT_NOT_REACHABLE_ERROR"),  # an offset start out of reach
        (ARM, near_inside, 100.0, 10.0, (-0.05, 0.0), "SINGULAR_CONFIGURATION_ERROR"),  # a singular start (r = 0.2)
    ]
    arms, refs, vmax, gains, offsets, expected = (list(column) for column in zip(*cases, strict=True))
    runs = check_batch(solver, arms, refs, vmax, gains, ["up"] * len(cases), offsets)
    assert [str(run.status) for run in runs] == expected
    lengths = [len(run) for run in runs]
    assert lengths[1] != lengths[2] != lengths[3] and 0 < lengths[3] < len(CIRCLE)
    assert 1 < lengths[5] < len(through)  # singular mid-run, not at its end


def test_a_batch_of_one_and_broadcasting() -> None:
    single = simulate(ARM, CIRCLE, 100.0, 10.0, "euler")
    (batched,) = simulate_batch(ARM, CIRCLE, 100.0, 10.0, "euler")
    assert batched.same_as(single)
    # One value for everything but the gain: broadcast to the gains' length; arrays count as sequences.
    runs = simulate_batch(ARM, [CIRCLE], 100.0, np.array([1.0, 10.0, 20.0]), "euler")
    assert [run.gain for run in runs] == [1.0, 10.0, 20.0]
    assert runs[1].same_as(single)
    # One start offset for all runs, or one per run (None: on the path).
    offset = simulate(ARM, CIRCLE, 100.0, 10.0, "euler", start_offset=(0.05, 0.0))
    shared = simulate_batch(ARM, CIRCLE, 100.0, [10.0, 10.0], "euler", start_offset=(0.05, 0.0))
    assert all(run.same_as(offset) for run in shared)
    mixed = simulate_batch([ARM, ARM], CIRCLE, 100.0, 10.0, "euler", start_offset=[None, np.array([0.05, 0.0])])
    assert mixed[0].same_as(single) and mixed[1].same_as(offset)


def test_a_run_is_the_same_whatever_runs_share_its_batch() -> None:
    runs = simulate_batch(ARM, CIRCLE, 100.0, [10.0, 2500.0, 10.0, 1e308], "euler", ["up", "up", "down", "up"])
    assert runs[0].same_as(simulate_batch(ARM, CIRCLE, 100.0, 10.0, "euler")[0])
    assert runs[2].same_as(simulate(ARM, CIRCLE, 100.0, 10.0, "euler", "down"))


def test_references_of_different_lengths() -> None:
    short = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.2, 0.001)
    runs = check_batch("euler", [ARM] * 3, [CIRCLE, short, CIRCLE], [100.0] * 3, [10.0] * 3, ["up"] * 3, [None] * 3)
    assert [len(run) for run in runs] == [1001, 201, 1001]


def test_results_are_read_only() -> None:
    (run,) = simulate_batch(ARM, CIRCLE, 100.0, 10.0, "rk4")
    with pytest.raises(ValueError, match="read-only"):
        run.q1[0] = 1.0


@pytest.mark.parametrize(
    ("arguments", "error", "words"),
    [
        (
            {"references": [CIRCLE, CIRCLE], "vmax": [1.0, 2.0, 3.0]},
            ArgError,
            "different lengths.*2 references.*3 vmax",
        ),
        ({"references": [CIRCLE, "path"]}, ArgError, "run 2 of 2: reference must be a Reference"),
        ({"arms": [ARM, (1.0, 0.8)], "references": CIRCLE}, ArgError, "run 2 of 2: arm must be an Arm"),
        ({"vmax": [1.0, -1.0]}, ArgError, "run 2 of 2: vmax"),
        ({"gain": "fast"}, ArgError, "gain"),
        ({"solver": "midpoint"}, ArgError, "solver"),
        ({"elbow": ["up", "left"]}, ArgError, "run 2 of 2: elbow"),
        ({"start_offset": [(0.1, 0.0), (math.nan, 0.0)]}, ArgError, "run 2 of 2: start_offset"),
        ({"gain": []}, ArgError, "gain is an empty sequence"),
    ],
)
def test_bad_arguments_raise_simulates_errors_naming_the_run(
    arguments: dict[str, Any], error: type[SimulationError], words: str
) -> None:
    settings: dict[str, Any] = {"arms": ARM, "references": CIRCLE, "vmax": 1.0, **arguments}
    with pytest.raises(error, match=words) as caught:
        simulate_batch(**settings)
    assert caught.value.partial is None


def test_a_bad_reference_is_refused_when_it_is_made() -> None:
    with pytest.raises(InvalidInputSizeError):
        simulate_batch(ARM, Reference.from_samples([], [], h=0.1), 1.0)


def test_the_next_batch_reuses_the_memory_of_dropped_runs_only() -> None:
    """Never that of runs still kept, failed ones included; once all runs are gone, nothing is kept."""
    gains = [10.0, 2500.0, 1e308, 20.0]  # failing runs among them: their errors must not hold the table either
    kept = simulate_batch(ARM, CIRCLE, 100.0, gains, "euler")
    table = weakref.ref(kept[0].q1.base)
    other = simulate_batch(ARM, CIRCLE, 100.0, [30.0, 40.0, 50.0, 60.0], "euler")
    assert other[0].q1.base is not table()  # the first batch's runs are alive: its table is theirs
    for run, gain in zip(kept, gains, strict=True):
        assert run.same_as(alone(ARM, CIRCLE, 100.0, gain, "euler", "up", None))
    del other
    memory = weakref.ref(simulate_batch(ARM, CIRCLE, 100.0, gains, "euler")[0].q1.base)
    reused = simulate_batch(ARM, CIRCLE, 100.0, [5.0, 6.0], "euler")
    assert reused[0].q1.base is memory()  # nothing referred to it any more: written over, not faulted in anew
    assert reused[1].same_as(alone(ARM, CIRCLE, 100.0, 6.0, "euler", "up", None))
    release_spare_memory()
    del reused
    assert memory() is None  # released: nothing is kept once the runs are gone


def test_the_euler_guards_angle_bound_holds_for_every_run() -> None:
    """Diverging runs too, while the stable runs keep the fast path."""
    # The Euler batch skips integrate()'s pose-by-pose |sin q2| check for a run only while a bound on its angles,
    # worked out from its smallest |det J|, stays moderate (core.batch._angle_bound): the bound must hold.
    from core.batch import _angle_bound, _Batch, _BatchRun, _euler, _made_runs
    from core.vocabulary import Solver

    gains = [0.5, 10.0, 400.0, 1500.0, 2500.0, 4000.0]  # beyond K h = 2, Euler diverges (the angles grow)
    offsets = [None, (0.05, -0.03), None, None, (0.0, 0.1), None]
    made = _made_runs(ARM, CIRCLE, 100.0, gains, Solver.EULER, ["up", "down"] * 3, offsets)
    runs = [run for run in made if isinstance(run, _BatchRun)]
    batch = _Batch(runs)
    with np.errstate(all="ignore"):
        smallest_det = _euler(batch)
        bound = _angle_bound(batch, batch.h / smallest_det)
    angles = np.abs(batch.table[:, :2, :])  # (samples, 2, runs)
    for k in range(len(runs)):
        reached = angles[: batch.stops[k], :, k]
        finite = reached[np.all(np.isfinite(reached), axis=1)]
        assert np.max(finite) <= bound[k] or not np.isfinite(bound[k]), (gains[k], np.max(finite), bound[k])
    assert np.isfinite(bound[:2]).all() and np.max(bound[:2]) < 1e6  # the stable runs keep the fast path


def test_a_short_stable_euler_run_skips_the_pose_by_pose_check() -> None:
    # Fewer steps than the loop folds at a time: the guard is the smallest |det J| of those steps alone.
    from core.batch import _Batch, _BatchRun, _euler, _made_runs, _suspects
    from core.vocabulary import Solver

    short = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.01, 0.001)  # 10 steps
    runs = [
        run
        for run in _made_runs(ARM, short, 100.0, [5.0, 10.0], Solver.EULER, "up", None)
        if isinstance(run, _BatchRun)
    ]
    batch = _Batch(runs)
    guard = _euler(batch)
    assert np.allclose(guard, ARM.l1 * ARM.l2 * np.abs(np.sin(batch.table[0, 1])), rtol=1e-2)
    assert not _suspects(batch, guard, Solver.EULER).any()
    assert simulate_batch(ARM, short, 100.0, [5.0, 10.0], "euler")[1].same_as(
        simulate(ARM, short, 100.0, 10.0, "euler")
    )


@pytest.mark.parametrize("solver", ["euler", "rk4"])
def test_small_batches_go_run_by_run_and_large_ones_together(solver: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.undo()  # the sizes as shipped
    monkeypatch.setenv(KERNEL_VARIABLE, "python")
    smallest = batch_module.STEPPED_TOGETHER_FROM[batch_module.Solver(solver)]
    gains = list(np.linspace(5.0, 50.0, smallest))
    alone_runs = simulate_batch(ARM, CIRCLE, 100.0, gains[:-1], solver)
    together = simulate_batch(ARM, CIRCLE, 100.0, gains, solver)
    # One by one: each its own block, simulate's to the bit (RK4 too). Together: views of one table.
    assert len({id(run.q1.base) for run in alone_runs}) == len(alone_runs)
    assert len({id(run.q1.base) for run in together}) == 1
    for gain, run in zip(gains[:-1], alone_runs, strict=True):
        assert run.same_as(simulate(ARM, CIRCLE, 100.0, gain, solver))
    for gain, run in zip(gains, together, strict=True):
        assert_same(run, simulate(ARM, CIRCLE, 100.0, gain, solver), solver)
