"""app.api's ``law`` keyword: carried in the description, run headless and in the window (a law of your own: headless)."""

from __future__ import annotations

import sys
import types

import numpy as np
import pytest

from app.api import SimulationDescription, prepare_simulation, run_simulation, start_simulation
from core import ArgError, InvalidStructError, RunStatus, SingularConfigurationError
from core.law import DampedLeastSquares, JacobianTranspose, ResolvedRate
from tests.core.helpers import HalfResolvedRate

H_STEP, TMAX = 0.01, 1.49
# Into the origin of an equal-link arm and held there (tests/core/test_law.py's folded_into_the_origin):
# the arm folds flat mid-run, where J^-1 does not exist.
FOLDED_X, FOLDED_Y = np.r_[np.linspace(0.5, 1e-12, 100), np.full(50, 1e-12)], np.zeros(150)


def folded(**keywords: object) -> SimulationDescription:
    return prepare_simulation(
        "OFFLINE_GIVEN", "NO_PLOT", 100, 1, 1, H_STEP, 0.0, TMAX, FOLDED_X, FOLDED_Y, gain=150, solver="rk4",
        **keywords,  # type: ignore[arg-type]
    )  # fmt: skip


def test_at_the_folded_pose_resolved_rate_stops_and_dls_goes_on() -> None:
    """Headless, through start_simulation and run_simulation, the law given as text or as DampedLeastSquares."""
    with pytest.raises(SingularConfigurationError) as raised:
        start_simulation(folded())
    assert raised.value.partial is not None and len(raised.value.partial) == 100
    assert raised.value.partial.law == ResolvedRate()
    (run,) = run_simulation(folded(law="dls:0.05"))
    assert run.status is RunStatus.OK and len(run) == 150 and run.law == DampedLeastSquares(0.05)
    t, *_ = start_simulation(folded(law=DampedLeastSquares(0.05)))
    assert len(t[0]) == 150


@pytest.mark.parametrize(
    ("law", "expected"),
    [(None, ResolvedRate()), ("resolved-rate", ResolvedRate()), ("dls:0.05", DampedLeastSquares(0.05)),
     (JacobianTranspose(0.5), JacobianTranspose(0.5)), (" Transpose:0.5 ", JacobianTranspose(0.5))],
)  # fmt: skip
def test_the_law_keyword_is_kept_in_the_description_and_its_dict(law: object, expected: object) -> None:
    description = folded(law=law)
    assert description.law == expected and description.to_dict()["law"] == expected
    assert SimulationDescription.from_struct(description.to_dict()).law == expected


def test_the_positional_api_is_unchanged_and_runs_resolved_rate() -> None:
    description = prepare_simulation("OFFLINE_GIVEN", "NO_PLOT", 100, 1, 1, H_STEP, 0.0, TMAX, FOLDED_X, FOLDED_Y)
    assert description.law == ResolvedRate()


@pytest.mark.parametrize(
    ("law", "said"),
    [
        ("newton", "law must be one of resolved-rate, dls:λ, transpose:α"),
        ("dls:-1", "the damping λ must be at least 0"),
        ("transpose:0", "the transpose gain α must be"),
        ("dls:", "law must be one of"),
        (3, "law must be one of"),
    ],
)
def test_a_law_that_is_not_one_is_the_arg_error_of_a_bad_keyword(law: object, said: str) -> None:
    with pytest.raises(ArgError) as raised:
        folded(law=law)
    assert raised.value.code == "ARG_ERROR" and raised.value.message.startswith(said)
    assert "\n" not in raised.value.message


def test_a_dict_gives_the_law_as_text_checked_as_the_keyword() -> None:
    fields = folded().to_dict()
    (run,) = run_simulation({**fields, "law": "dls:0.05"})
    assert run.status is RunStatus.OK and run.law == DampedLeastSquares(0.05)
    with pytest.raises(ArgError, match="law must be one of"):
        run_simulation({**fields, "law": "newton"})
    with pytest.raises(InvalidStructError, match="Field 'law' of sim_struct must be a law or its text form"):
        run_simulation({**fields, "law": 0.05})


@pytest.mark.parametrize(
    ("mode", "plot_mode"),
    [("OFFLINE_MANUAL", "PLOT_NO_LINKS"), ("OFFLINE_GIVEN", "PLOT_WITH_LINKS"), ("ONLINE", "PLOT_WITH_LINKS")],
)
def test_the_window_runs_the_scripts_law_in_every_mode(
    monkeypatch: pytest.MonkeyPatch, mode: str, plot_mode: str
) -> None:
    seen: list[SimulationDescription] = []
    fake_gui = types.ModuleType("app.window.gui")

    def run_scripted(description: SimulationDescription) -> list[object]:
        seen.append(description)
        return []

    fake_gui.run_scripted = run_scripted  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "app.window.gui", fake_gui)
    arguments = (mode, plot_mode, 100, 1, 1, H_STEP, 0.0, TMAX, FOLDED_X, FOLDED_Y)
    for law in ("dls:0.05", JacobianTranspose(20.0), "resolved-rate", None):
        start_simulation(prepare_simulation(*arguments, law=law))  # type: ignore[arg-type]
    assert [description.law for description in seen] == [
        DampedLeastSquares(0.05),
        JacobianTranspose(20.0),
        ResolvedRate(),
        ResolvedRate(),
    ]
    # A law of your own has no place in the window's panel: said, rather than run as another law.
    with pytest.raises(ArgError) as raised:
        start_simulation(prepare_simulation(*arguments, law=HalfResolvedRate()))  # type: ignore[arg-type]
    assert "'half-resolved-rate' is a law of your own, which the twolink window cannot run" in raised.value.message
    assert len(seen) == 4
