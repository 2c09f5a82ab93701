"""The compiled kernels against the Python loops: every built-in law, solver and kind of run or stop, to the bit."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core import Arm, LiveSimulator, Reference, RunResult, SimulationError, Simulator, simulate, simulate_batch
from core.kernel_path import KERNEL_VARIABLE, compiled_run
from core.law import DampedLeastSquares, JacobianTranspose, ResolvedRate
from core.live import DAMPING_MAX, DAMPING_THRESHOLD, integrate_damped
from core.simulator import law_integrator
from core.vocabulary import RunStatus, Solver
from tests.common import ARM
from tests.core.helpers import assert_identical, live_cursor

pytest.importorskip("numba")

LAWS = [ResolvedRate(), DampedLeastSquares(0.05), DampedLeastSquares(0.0), JacobianTranspose(20.0)]
SOLVERS = ["euler", "rk4"]
EQUAL_LINKS = Arm(1.0, 1.0)


def circle(tmax: float = 0.6, h: float = 1e-3) -> Reference:
    return Reference.from_expression("0.7*cos(10*t)", "0.7*sin(10*t)+0.01", 0.0, tmax, h)


def folded() -> Reference:
    """Into the origin of an equal-link arm, and held there: folded flat, a singular pose, mid-run."""
    inward = np.linspace(0.5, 1e-12, 100)
    return Reference.from_samples(np.r_[inward, np.full(50, 1e-12)], np.zeros(150), h=0.01)


def outward() -> Reference:
    """Out of the ring at 1.8 m, slowly."""
    return Reference.from_samples(np.linspace(1.0, 2.0, 400), np.full(400, 0.1), h=1e-3)


# name -> the arm, the reference and simulate's other arguments (gain, vmax, a start off the path).
RUNS: dict[str, tuple[Arm, Callable[[], Reference], dict[str, object]]] = {
    "on the path": (ARM, circle, {}),
    "off the path": (ARM, circle, {"start_offset": (0.05, -0.03)}),
    "from joint angles": (ARM, circle, {"start_q": (0.3, 1.2)}),
    "longer than a chunk": (ARM, lambda: circle(tmax=9.0), {"start_offset": (0.01, 0.0)}),
    "singular pose": (EQUAL_LINKS, folded, {"gain": 150.0}),
    "singular start": (ARM, circle, {"start_q": (0.3, 0.0)}),
    "unreachable point": (ARM, outward, {}),
    "speed over vmax": (ARM, circle, {"vmax": 6.0}),
    "divergence": (ARM, circle, {"gain": 3000.0, "start_offset": (0.01, 0.0)}),
    "overflow": (ARM, circle, {"gain": 1e300, "start_offset": (0.1, 0.0)}),
}


def outcome(run: Callable[[], RunResult]) -> RunResult:
    """The run, or the partial run of the error that ended it."""
    try:
        return run()
    except SimulationError as error:
        assert isinstance(error.partial, RunResult)
        return error.partial


@pytest.fixture
def both_paths(monkeypatch: pytest.MonkeyPatch) -> Callable[[Callable[[], object]], tuple[object, object]]:
    """Calls a function with the Python loops, then with the compiled kernels: both results."""

    def run_both(function: Callable[[], object]) -> tuple[object, object]:
        monkeypatch.setenv(KERNEL_VARIABLE, "python")
        python = function()
        monkeypatch.setenv(KERNEL_VARIABLE, "compiled")
        return python, function()

    return run_both


def simulated(name: str, law, solver: str) -> RunResult:
    """The run of :data:`RUNS` named ``name`` (or its partial run), of ``law`` with ``solver``."""
    arm, reference, options = RUNS[name]
    keywords = {"vmax": 100.0, **options}
    return outcome(lambda: simulate(arm, reference(), solver=solver, law=law, **keywords))


@pytest.mark.parametrize("law", LAWS, ids=lambda law: law.spec)
@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("name", RUNS)
def test_a_run_is_the_same_to_the_bit_on_both_paths(both_paths, law, solver: str, name: str) -> None:
    python, compiled = both_paths(lambda: simulated(name, law, solver))
    assert_identical(compiled, python)
    assert python.law == law and len(python) >= 1


@pytest.mark.parametrize("law", LAWS, ids=lambda law: law.spec)
@pytest.mark.parametrize("solver", SOLVERS)
def test_every_kind_of_stop_is_met_by_these_runs(law, solver: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """The runs above stop as their names say, so the comparisons cover each kind of stop."""
    monkeypatch.setenv(KERNEL_VARIABLE, "compiled")
    statuses = {name: simulated(name, law, solver).status for name in RUNS}
    assert statuses["unreachable point"] is RunStatus.POINT_NOT_REACHABLE_ERROR
    assert statuses["speed over vmax"] is RunStatus.MAX_SPEED_EXCEEDED_ERROR
    assert statuses["divergence"] is RunStatus.UNSTABLE_INTEGRATION_ERROR
    singular = RunStatus.SINGULAR_CONFIGURATION_ERROR
    if law in (ResolvedRate(), DampedLeastSquares(0.0)):
        assert statuses["singular pose"] is singular and statuses["singular start"] is singular
    for name in ("on the path", "off the path", "from joint angles", "longer than a chunk"):
        assert statuses[name] is RunStatus.OK, name


@pytest.mark.parametrize("law", LAWS, ids=lambda law: law.spec)
@pytest.mark.parametrize("solver", SOLVERS)
def test_a_run_advanced_in_pieces_is_the_same_on_both_paths(both_paths, law, solver: str) -> None:
    def in_pieces() -> RunResult:
        simulator = Simulator(ARM, circle(tmax=2.0), 100.0, solver=solver, start_offset=(0.02, 0.01), law=law)
        while not simulator.finished:
            simulator.advance(977)
        return simulator.result()

    python, compiled = both_paths(in_pieces)
    assert_identical(compiled, python)


def batch_inputs() -> dict[str, object]:
    """30 runs of different arms, references, gains and starts: each kind of stop among them."""
    arms, references, gains, offsets = [], [], [], []
    for k, (arm, reference, options) in enumerate(list(RUNS.values()) * 3):
        if "start_q" in options or reference is RUNS["longer than a chunk"][1]:
            arm, reference, options = ARM, circle, {}
        arms.append(arm)
        references.append(reference())
        gains.append(float(options.get("gain", 5.0 + k)))  # type: ignore[arg-type]
        offsets.append(options.get("start_offset"))
    return {"arms": arms, "references": references, "gain": gains, "start_offset": offsets}


@pytest.mark.parametrize("law", LAWS, ids=lambda law: law.spec)
@pytest.mark.parametrize("solver", SOLVERS)
def test_a_batch_is_the_same_to_the_bit_on_both_paths(both_paths, law, solver: str) -> None:
    """30 runs (resolved rate's vectorised on the Python path), each the same as on the compiled one."""
    inputs = batch_inputs()
    python, compiled = both_paths(lambda: simulate_batch(vmax=100.0, solver=solver, law=law, **inputs))
    assert len(python) == len(compiled) == 30
    for ours, theirs in zip(compiled, python, strict=True):
        assert_identical(ours, theirs)
    assert {run.status for run in python} >= {RunStatus.OK, RunStatus.UNSTABLE_INTEGRATION_ERROR}


def live_run(arm: Arm, cursor: np.ndarray, solver: str, law, edge: str, release: bool, **options) -> RunResult:
    """A live run pushed ``cursor`` sample by sample, advanced as a frame loop would, then released or finished."""
    live = LiveSimulator(arm, vmax=2.0, h=1e-3, solver=solver, edge=edge, law=law, **options)

    def drive() -> RunResult:
        live.start(*cursor[0])
        for number, (t, x, y) in enumerate(cursor[1:]):
            live.push(t, x, y)
            if number % 3 == 0:
                live.advance_to(t)
        if release:
            live.release()
        return live.finish()

    return outcome(drive)


def round_the_outside(seconds: float) -> np.ndarray:
    """Cursor samples at 60 Hz from inside the ring out beyond it, then round it outside: the edge's damping at work."""
    t = np.arange(0.0, seconds, 1.0 / 60.0)
    radius = np.minimum(1.5 + t, 2.2)
    return np.column_stack((t, radius * np.cos(t), radius * np.sin(t)))


LIVE_RUNS: dict[str, tuple[Arm, Callable[[], np.ndarray], dict[str, object]]] = {
    "follows": (ARM, lambda: live_cursor(1.5), {}),
    "off the path": (ARM, lambda: live_cursor(1.5), {"start_offset": (0.05, 0.02)}),
    "leaves the ring": (ARM, lambda: live_cursor(1.5, leave_ring=True), {}),
    "singular pose": (
        EQUAL_LINKS,
        lambda: np.column_stack((folded().t, folded().x, folded().y)),
        {"gain": 150.0},
    ),
    "divergence": (ARM, lambda: live_cursor(0.5), {"gain": 3000.0, "start_offset": (0.01, 0.0)}),
    "round the outside": (ARM, lambda: round_the_outside(4.0), {}),
}


@pytest.mark.parametrize("law", LAWS, ids=lambda law: law.spec)
@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("edge", ["stop", "follow"])
@pytest.mark.parametrize("name", LIVE_RUNS)
def test_a_live_run_is_the_same_to_the_bit_on_both_paths(both_paths, law, solver: str, edge: str, name: str) -> None:
    arm, cursor, options = LIVE_RUNS[name]
    samples = cursor()
    python, compiled = both_paths(lambda: live_run(arm, samples, solver, law, edge, name == "follows", **options))
    assert_identical(compiled, python)
    assert python.edge == edge and len(python) > 1


def test_the_live_runs_meet_the_stops_they_are_named_for(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(KERNEL_VARIABLE, "compiled")
    status = {
        name: live_run(arm, cursor(), "rk4", ResolvedRate(), "stop", False, **options).status
        for name, (arm, cursor, options) in LIVE_RUNS.items()
    }
    assert status["leaves the ring"] is RunStatus.POINT_NOT_REACHABLE_ERROR
    assert status["singular pose"] is RunStatus.SINGULAR_CONFIGURATION_ERROR
    assert status["divergence"] is RunStatus.UNSTABLE_INTEGRATION_ERROR
    assert status["follows"] is status["off the path"] is RunStatus.OK
    along = live_run(ARM, round_the_outside(4.0), "rk4", ResolvedRate(), "follow", False)
    assert along.ok and np.abs(np.sin(along.q2[-1000:])).max() < DAMPING_THRESHOLD  # damped all along the edge


def test_the_compiled_path_is_the_one_taken_when_asked(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(KERNEL_VARIABLE, "compiled")
    assert Simulator(ARM, circle(), 100.0).compiled is not None
    monkeypatch.setenv(KERNEL_VARIABLE, "python")
    assert Simulator(ARM, circle(), 100.0).compiled is None


# ----------------------------------------------------------------------------- the loops themselves, fuzzed
finite_angles = st.one_of(
    st.floats(-10.0, 10.0),
    st.floats(-0.2, 0.2),  # near a singular pose: the edge policy's damping at work
    st.sampled_from([0.0, -0.0, 1e-9, 2e-9, -3e-9, math.pi, 1e6, 1e300]),
)


@st.composite
def loop_inputs(draw: st.DrawFn) -> tuple[Arm, float, float, tuple[float, float], tuple[np.ndarray, ...]]:
    l1 = draw(st.sampled_from([1.0, 0.3, 2.0]))
    arm = Arm(l1, draw(st.sampled_from([l1, 0.8, 1.7])))
    gain = draw(st.one_of(st.floats(0.0, 1e4), st.sampled_from([1e8, 1e150, 1e300])))
    h = draw(st.sampled_from([1e-3, 0.05, 1e-6, 0.7]))
    steps = draw(st.integers(1, 30))
    values = st.floats(-2.5, 2.5)
    references = tuple(
        np.array(draw(st.lists(values, min_size=size, max_size=size)), dtype=float)
        for size in (steps + 1, steps + 1, steps, steps)
    )
    return arm, gain, h, (draw(finite_angles), draw(finite_angles)), references


def python_angles(law, solver: str, edge: bool, inputs) -> tuple[np.ndarray, np.ndarray, bool]:
    """The Python loop's angles as Simulator keeps them (the finite ones), and whether it stopped singular."""
    arm, gain, h, (q1, q2), references = inputs
    step = integrate_damped if edge else law_integrator(law)
    first, second, singular = step(solver, arm, gain, h, q1, q2, *(values.tolist() for values in references))
    finite = np.isfinite(first) & np.isfinite(second)
    kept = len(finite) if finite.all() else int(np.argmin(finite))
    return first[:kept], second[:kept], singular


@settings(max_examples=150, deadline=None)
@given(inputs=loop_inputs(), law=st.sampled_from(LAWS), solver=st.sampled_from(SOLVERS), edge=st.booleans())
def test_each_compiled_loop_is_its_python_loop_to_the_bit(inputs, law, solver: str, edge: bool) -> None:
    """Any pose, gain, step and reference (overflows, NaN, singular poses included): the same angles and stop."""
    edge = edge and isinstance(law, ResolvedRate)
    arm, gain, h, q, references = inputs
    damping = ((DAMPING_MAX * arm.outer_radius) ** 2, DAMPING_THRESHOLD) if edge else None
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(KERNEL_VARIABLE, "compiled")
        compiled = compiled_run(law, Solver(solver), arm, damping)
    assert compiled is not None
    q1, q2, singular = compiled.angles(arm, gain, h, q, references)
    expected_q1, expected_q2, expected_singular = python_angles(law, solver, edge, inputs)
    assert q1.tobytes() == expected_q1.tobytes() and q2.tobytes() == expected_q2.tobytes()
    assert singular == bool(expected_singular)


@pytest.mark.parametrize("steps_after", [0, 3])
def test_a_run_through_a_singular_pose_is_cut_on_both_paths(steps_after: int) -> None:
    """One Euler step from |sin q2| = 1e-3 onto q2 ~ 0, then on (or not): cut after that pose on both paths."""
    l1, l2, h, (q1, q2) = ARM.l1, ARM.l2, 1e-3, (0.3, 1e-3)
    j10 = l1 * math.cos(q1) + l2 * math.cos(q1 + q2)
    det = l1 * l2 * math.sin(q2)
    # With no gain the step moves q2 by -j10 vx h / det: this vx takes it to 0, to rounding; then on at 1 m/s.
    speeds = np.r_[q2 * det / (j10 * h), np.ones(steps_after)]
    references = (np.zeros(steps_after + 2), np.zeros(steps_after + 2), speeds, np.zeros(steps_after + 1))
    inputs = (ARM, 0.0, h, (q1, q2), references)
    expected_q1, expected_q2, expected_singular = python_angles(ResolvedRate(), "euler", False, inputs)
    assert expected_singular and len(expected_q2) == 1 and abs(math.sin(expected_q2[0])) < 1e-9
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(KERNEL_VARIABLE, "compiled")
        compiled = compiled_run(ResolvedRate(), Solver.EULER, ARM)
    assert compiled is not None
    got_q1, got_q2, singular = compiled.angles(ARM, 0.0, h, (q1, q2), references)
    assert singular and got_q1.tobytes() == expected_q1.tobytes() and got_q2.tobytes() == expected_q2.tobytes()
