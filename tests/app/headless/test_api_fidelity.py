"""app.api against the original's own formulas (tests/app/headless/original_oracle.py), case by case of issue 21."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.api import SimulationDescription, prepare_simulation, run_simulation, start_simulation
from core import COLUMNS, Reference, SimulationError, colon, simulate
from tests.app.headless.original_oracle import OriginalRun, original_run
from tests.common import ARM

#: Two implementations of the same arithmetic, in another order: a few ulp apart.
CLOSE = 1e-15
CLAMPED = pytest.mark.filterwarnings("ignore:h_step = .* is more than:UserWarning")


def circle(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Example 1's signal."""
    return 0.6 * np.cos(t), 0.6 * np.sin(t)


def given(tmin: float, tmax: float, h_step: float, xs: object, ys: object) -> SimulationDescription:
    """Example 1's call (vmax = 1, l1 = 1, l2 = 0.8) with this signal."""
    return prepare_simulation("OFFLINE_GIVEN", "NO_PLOT", 1, 1, 0.8, h_step, tmin, tmax, xs, ys)


def assert_as_the_original(sim: SimulationDescription, original: OriginalRun) -> None:
    """The seven outputs of ``start_simulation(sim)`` are the original's, column by column, to a few ulp."""
    outputs = start_simulation(sim)
    for column, name in zip(outputs, COLUMNS, strict=True):
        assert column[0].shape == getattr(original, name).shape, name
        np.testing.assert_allclose(column[0], getattr(original, name), rtol=0, atol=CLOSE, err_msg=name)


def test_example_1_is_the_original_to_the_last_digits() -> None:
    t = colon(-0.1, 0.001, 1.0)
    original = original_run(t, *circle(t), 0.001)
    assert f"{np.max(np.abs(original.dx)):.6e} {np.max(np.abs(original.dy)):.6e}" == "2.872993e-05 2.339561e-05"
    assert_as_the_original(given(-0.1, 1.0, 0.001, *circle(t)), original)


@CLAMPED
def test_a_clamped_step_keeps_the_signal_on_its_own_grid() -> None:
    """h_step 0.02 on 0:0.02:1: twolink differentiated the signal resampled at 0.01 (max |δx| 2.82e-4 m, the
    original 5.77e-4 m, 3.9e-4 rad apart in q2); the original's model reads x* and ẋ* between the samples."""
    t = colon(0.0, 0.02, 1.0)
    with pytest.warns(UserWarning, match="set to 0.01 s; the signal keeps its own samples"):
        sim = given(0.0, 1.0, 0.02, *circle(t))
    original = original_run(t, *circle(t), 0.02)
    assert sim.h_step == original.h_step == 0.01 and sim.tmax == (1.0,)
    assert np.array_equal(sim.xstar[0], original.xstar) and sim.xstar[0].shape == (51, 3)
    assert np.array_equal(sim.xstardot[0], original.xstardot)  # forward differences over 0.02 s
    (reference,) = sim.references()
    midpoint = (original.xstardot[0, 1] + original.xstardot[1, 1]) / 2.0
    assert len(reference) == 101 and reference.vx[1] == pytest.approx(midpoint, rel=CLOSE)
    assert f"{np.max(np.abs(original.dx)):.3g}" == "0.000577"
    assert_as_the_original(sim, original)
    assert_as_the_original(SimulationDescription.from_struct(sim.to_dict()), original)


@CLAMPED
@pytest.mark.parametrize(
    ("tmax", "h_step", "samples", "last"), [(1.01, 0.02, 101, 1.0), (1.0, 0.003, 334, 0.999), (1.0, 0.05, 101, 1.0)]
)
def test_tmax_is_kept_as_given_and_the_samples_end_on_the_grid(
    tmax: float, h_step: float, samples: int, last: float
) -> None:
    t = colon(0.0, h_step, tmax)
    sim = given(0.0, tmax, h_step, *circle(t))
    original = original_run(t, *circle(t), h_step)
    assert sim.tmax == (tmax,) and len(original.t) == samples
    assert run_simulation(sim)[0].t[-1] == pytest.approx(last, abs=1e-12)
    assert_as_the_original(sim, original)


@pytest.mark.parametrize(("x0", "y0", "side"), [(-0.36, 0.48, -1.0), (-1.0, 0.8, 1.0)])
def test_q1_at_plus_or_minus_pi_is_on_the_original_s_side(x0: float, y0: float, side: float) -> None:
    """The elbow on the negative x-axis: the original's 2 atan(num/den) takes its sign from den as it rounds
    (-1.1e-16 at (-0.36, 0.48): -pi; 0 at (-1, 0.8): +pi); core's atan2 gives the other side there."""
    t = colon(0.0, 0.001, 0.5)
    xs, ys = x0 + 0.1 * t, y0 + 0.0 * t
    sim = given(0.0, 0.5, 0.001, xs, ys)
    original = original_run(t, xs, ys, 0.001)
    assert sim.q1_initial[0] == pytest.approx(original.q1[0], abs=CLOSE)
    assert sim.q1_initial[0] == pytest.approx(side * math.pi, abs=1e-12)
    assert -math.pi <= sim.q1_initial[0] <= math.pi
    assert_as_the_original(sim, original)
    # twolink's own modes keep atan2's (-pi, pi]: the same pose, its q1 column 2 pi away.
    own = simulate(ARM, Reference.from_samples(xs, ys, 0.001, tmin=0.0, tmax=0.5), 1.0, solver="euler")
    assert own.q1[0] == pytest.approx(-side * math.pi, abs=1e-12)


def test_tmin_equal_to_tmax_is_one_sample() -> None:
    sim = given(0.5, 0.5, 0.001, [0.6], [0.0])
    original = original_run(np.array([0.5]), np.array([0.6]), np.array([0.0]), 0.001)
    assert (sim.tmin, sim.tmax, sim.xstar[0].shape) == ((0.5,), (0.5,), (1, 3))
    assert_as_the_original(sim, original)
    assert len(start_simulation(sim.to_dict())[0][0]) == 1
    with pytest.raises(SimulationError, match="has 1 sample") as caught:
        given(0.5, 0.5, 0.001, [0.6, 0.6], [0.0, 0.0])
    assert caught.value.code == "INVALID_INPUT_SIZE_ERROR"


T = colon(-0.1, 0.001, 1.0)
XS, YS = circle(T)


@pytest.mark.parametrize(
    ("xs", "ys"),
    [
        (XS.reshape(-1, 1), YS),
        (XS, YS.reshape(-1, 1)),
        (XS.reshape(-1, 1), YS.reshape(-1, 1)),
        (np.vstack([XS, XS]), YS),
    ],
    ids=["xs column", "ys column", "both columns", "xs 2xN"],
)
def test_a_signal_that_is_not_a_row_is_invalid_input_size(xs: np.ndarray, ys: np.ndarray) -> None:
    """The original refuses columns; it reads a 2xN xs (row 2 as y), which twolink refuses on purpose."""
    with pytest.raises(SimulationError, match="must be a row vector") as caught:
        given(-0.1, 1.0, 0.001, xs, ys)
    assert caught.value.code == "INVALID_INPUT_SIZE_ERROR"


def test_rows_come_as_lists_flat_arrays_or_one_by_n() -> None:
    sims = [given(-0.1, 1.0, 0.001, xs, ys) for xs, ys in ((XS.tolist(), YS.tolist()), (XS, YS), (XS[None], YS[None]))]
    assert all(np.array_equal(sim.xstar[0], sims[0].xstar[0]) for sim in sims)


def example_1_struct(**changes: object) -> dict[str, object]:
    fields = given(-0.1, 1.0, 0.001, XS, YS).to_dict()
    fields.update(changes)
    return fields


@pytest.mark.parametrize(
    ("changes", "code", "phrase"),
    [
        (dict(tmax=-1.0), "ARG_ERROR", "tmax = -1.0 s before tmin = -0.1 s"),
        (dict(tmax=[-1.0]), "ARG_ERROR", "tmax = -1.0 s before tmin"),
        (dict(sw=3), "ARG_ERROR", "sw = 3"),
        (dict(sw=3, l1=-1.0), "ARG_ERROR", "l1"),
    ],
)
def test_struct_checks_have_the_original_s_codes(changes: dict[str, object], code: str, phrase: str) -> None:
    with pytest.raises(SimulationError, match=phrase) as caught:
        start_simulation(example_1_struct(**changes))
    assert caught.value.code == code


def test_a_struct_with_sw_3_needs_the_given_signal_fields() -> None:
    """The original reads n, tmin, ..., xstardot for every sw > 0, before it checks sw."""
    fields = example_1_struct(sw=3)
    del fields["xstardot"]
    with pytest.raises(SimulationError, match="lacks at least one requested field") as caught:
        start_simulation(fields)
    assert caught.value.code == "INVALID_STRUCT_ERROR"


def test_a_struct_with_tmax_equal_to_tmin_runs() -> None:
    assert len(start_simulation(example_1_struct(tmax=-0.1))[0][0]) == 1101  # the runs cover xstar's times
