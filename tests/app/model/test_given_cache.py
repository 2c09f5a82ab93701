"""Panel edits that do not change the given signal's inputs never rebuild or recheck it (issue 11: 72 ms at 1e6 samples)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import app.model.parameters as parameters_module
from app.model import WindowModel
from app.model.parameters import PRESETS_BY_KEY, Parameters, validate, with_preset
from core import Mode, PlotMode, Reference, Solver


@pytest.fixture
def counted(monkeypatch) -> dict[str, int]:
    """Counts the builds of the given signal from its formulas and the checks of a given signal against the arm."""
    counts = {"built": 0, "checked": 0}
    build, check = parameters_module._given_reference, parameters_module.check_given

    def counting_build(*args, **kwargs):
        counts["built"] += 1
        return build(*args, **kwargs)

    def counting_check(*args, **kwargs):
        counts["checked"] += 1
        return check(*args, **kwargs)

    monkeypatch.setattr(parameters_module, "_given_reference", counting_build)
    monkeypatch.setattr(parameters_module, "check_given", counting_check)
    parameters_module.GIVEN_SIGNALS.forget()
    parameters_module.GIVEN_CHECKS.forget()
    return counts


def benchmark() -> Parameters:
    return with_preset(Parameters(), PRESETS_BY_KEY["benchmark"])


def test_edits_that_leave_the_signal_alone_never_rebuild_it(counted):
    """Nor check it again: gain, solver, plot mode and speed are no inputs of the signal."""
    model = WindowModel(benchmark())
    assert counted == {"built": 1, "checked": 1}
    reference = model.given_reference
    for edit in (
        {"gain": 25.0},
        {"solver": Solver.EULER},
        {"plot_mode": PlotMode.NONE},
        {"speed": 2.0},
        {"gain": 10.0},
    ):
        model.set_parameters(replace(model.parameters, **edit))
    assert counted == {"built": 1, "checked": 1}
    assert model.given_reference is reference


def test_an_input_edit_rebuilds_or_rechecks_only_what_it_changes(counted):
    model = WindowModel(benchmark())
    model.set_parameters(replace(model.parameters, vmax=50.0))  # the same signal, checked again
    assert counted == {"built": 1, "checked": 2}
    model.set_parameters(replace(model.parameters, l2=0.7))
    assert counted == {"built": 1, "checked": 3}
    model.set_parameters(replace(model.parameters, x_expr="0.6*cos(10*t)"))
    assert counted == {"built": 2, "checked": 4}
    np.testing.assert_array_equal(model.given_reference.x, 0.6 * np.cos(10 * model.given_reference.t))
    model.set_parameters(replace(model.parameters, tmax=5.0, h=0.002))
    assert counted == {"built": 3, "checked": 5}
    assert len(model.given_reference) == 2501


def test_a_cached_signal_is_the_one_built_afresh_bit_for_bit():
    parameters = replace(benchmark(), tmin=-0.0)
    cached = validate(parameters).reference
    parameters_module.GIVEN_SIGNALS.forget()
    parameters_module.GIVEN_CHECKS.forget()
    fresh = validate(parameters).reference
    assert cached is not None and fresh is not None and cached is not fresh
    for name in ("t", "x", "y"):
        np.testing.assert_array_equal(getattr(cached, name), getattr(fresh, name))
    # -0.0 and 0.0 are different inputs (a key by == would take one for the other): built again.
    assert validate(replace(parameters, tmin=0.0)).reference is not cached


def test_field_problems_come_back_with_a_cached_signal(counted):
    model = WindowModel(replace(benchmark(), x_expr="0.7*cos(10*t"))
    problem = model.validation.problems["xExprEdit"]
    model.set_parameters(replace(model.parameters, gain=20.0))
    assert model.validation.problems == {"xExprEdit": problem}
    assert counted["built"] == 1
    assert not model.validation.ok and model.given_reference is None


def test_a_loaded_signal_is_not_checked_again_for_other_edits(counted):
    """Gain and solver edits leave a loaded signal alone."""
    model = WindowModel(benchmark())
    t = np.arange(0.0, 2.0, 0.001)
    loaded = Reference.from_samples(1.0 + 0.2 * np.cos(t), 0.2 * np.sin(t), 0.001, tmin=0.0)
    model.use_reference(loaded, "circle.csv")
    assert model.parameters.mode is Mode.GIVEN
    checked = counted["checked"]
    model.set_parameters(replace(model.parameters, gain=30.0))
    model.set_parameters(replace(model.parameters, solver=Solver.EULER))
    assert counted["checked"] == checked
    assert model.validation.given_check is not None and model.validation.given_check.drawn is loaded
