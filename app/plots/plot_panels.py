"""What each time plot shows: its axis, its two series, and their values from a finished run or a block of a running one."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from core import RunResult
from core.derived import Rates, rates
from core.vocabulary import FloatArray

Series = tuple[FloatArray, FloatArray]
"""``(t, values)`` of one curve."""


class Panel(StrEnum):
    """The time plots a user can show, top to bottom."""

    ERROR = "error"
    ANGLES = "angles"
    RATES = "rates"
    SINGULARITY = "singularity"
    SPEED = "speed"


#: Shown at the first launch (and what the window always showed before the others existed).
DEFAULT_PANELS = (Panel.ERROR, Panel.ANGLES)
DEGREES_PER_RADIAN = 180.0 / math.pi


@dataclass(frozen=True)
class PanelSpec:
    """One time plot: its menu text, its axis and the names of its (at most two) curves."""

    panel: Panel
    title: str
    symbol: str
    series: tuple[str, ...]
    tip: str

    def unit(self, degrees: bool) -> str:
        """The axis unit, in radians or degrees where the panel shows angles."""
        return {
            Panel.ERROR: "m",
            Panel.ANGLES: "°" if degrees else "rad",
            Panel.RATES: "°/s" if degrees else "rad/s",
            Panel.SINGULARITY: "",
            Panel.SPEED: "m/s",
        }[self.panel]

    def axis_label(self, degrees: bool) -> str:
        """The left axis' text, e.g. ``q (rad)``."""
        unit = self.unit(degrees)
        return f"{self.symbol} ({unit})" if unit else self.symbol


SPECS: dict[Panel, PanelSpec] = {
    spec.panel: spec
    for spec in (
        PanelSpec(
            Panel.ERROR, "Tracking error δx, δy", "δ", ("δx", "δy"), "x(q) − x*(t): the error the law drives to 0"
        ),
        PanelSpec(Panel.ANGLES, "Joint angles q1, q2", "q", ("q1", "q2"), "The joint angles"),
        PanelSpec(
            Panel.RATES,
            "Joint rates dq1/dt, dq2/dt",
            "dq/dt",
            ("dq1/dt", "dq2/dt"),
            "Each step's change of angle over its length: under resolved rate they grow without bound near a singular "
            "pose, damped least squares keeps them bounded (Simulation → Compare the three laws shows them)",
        ),
        PanelSpec(
            Panel.SINGULARITY,
            "Distance from singular |sin q2|",
            "|sin q2|",
            ("|sin q2|",),
            "det J = l1 l2 sin q2: at 0 the arm is stretched or folded and J cannot be inverted",
        ),
        PanelSpec(
            Panel.SPEED,
            "Tip speed |vx|, |vy| and vmax",
            "|v|",
            ("|vx|", "|vy|"),
            "Each axis of the tip's velocity against vmax, which limits each axis of the reference",
        ),
    )
}


def _scaled(values: FloatArray, scale: float) -> FloatArray:
    return values if scale == 1.0 else values * scale


def finished_series(panel: Panel, run: RunResult, degrees: bool, run_rates: Callable[[], Rates]) -> list[Series]:
    """The curves of ``panel`` for a whole run; ``run_rates`` gives the run's rates (computed once, when needed)."""
    scale = DEGREES_PER_RADIAN if degrees else 1.0
    if panel is Panel.ERROR:
        return [(run.t, run.dx), (run.t, run.dy)]
    if panel is Panel.ANGLES:
        return [(run.t, _scaled(run.q1, scale)), (run.t, _scaled(run.q2, scale))]
    if panel is Panel.SINGULARITY:
        return [(run.t, np.abs(np.sin(run.q2)))]
    found = run_rates()
    if panel is Panel.RATES:
        return [(found.t, _scaled(found.q1_rate, scale)), (found.t, _scaled(found.q2_rate, scale))]
    return [(found.t, np.abs(found.vx)), (found.t, np.abs(found.vy))]


def live_series(panel: Panel, samples: list[FloatArray], rate_columns: list[FloatArray], degrees: bool) -> list[Series]:
    """The curves of ``panel`` while a run goes, from the drawn samples ``(t, δx, δy, q1, q2)`` and rates
    ``(t, dq1/dt, dq2/dt, |vx|, |vy|)``."""
    scale = DEGREES_PER_RADIAN if degrees else 1.0
    t, dx, dy, q1, q2 = samples
    if panel is Panel.ERROR:
        return [(t, dx), (t, dy)]
    if panel is Panel.ANGLES:
        return [(t, _scaled(q1, scale)), (t, _scaled(q2, scale))]
    if panel is Panel.SINGULARITY:
        return [(t, np.abs(np.sin(q2)))]
    rate_t, q1_rate, q2_rate, vx, vy = rate_columns
    if panel is Panel.RATES:
        return [(rate_t, _scaled(q1_rate, scale)), (rate_t, _scaled(q2_rate, scale))]
    return [(rate_t, vx), (rate_t, vy)]


class RateCache:
    """The rates of the runs shown, computed once per run (a 1e6-sample run takes tens of ms)."""

    def __init__(self) -> None:
        self._cache: dict[int, tuple[RunResult, Rates]] = {}

    def of(self, run: RunResult) -> Rates:
        """``run``'s rates, from the cache when it was asked before."""
        kept = self._cache.get(id(run))
        if kept is None or kept[0] is not run:
            kept = (run, rates(run))
            self._cache[id(run)] = kept
        return kept[1]

    def keep_only(self, runs: list[RunResult]) -> None:
        """Forget the rates of every run not in ``runs``."""
        wanted = {id(run) for run in runs}
        self._cache = {key: value for key, value in self._cache.items() if key in wanted}


def value_span(series: list[Series], extra: tuple[float, ...] = ()) -> tuple[float, float] | None:
    """The lowest and highest finite value of ``series`` (and ``extra``), or ``None`` when there is none."""
    lows, highs = [], []
    for _, values in series:
        finite = values[np.isfinite(values)] if values.size else values
        if finite.size:
            lows.append(float(finite.min()))
            highs.append(float(finite.max()))
    for value in extra:
        if math.isfinite(value):
            lows.append(value)
            highs.append(value)
    return (min(lows), max(highs)) if lows else None
