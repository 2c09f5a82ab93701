"""What tells compared runs apart: each run's label, its number and the parameters that differ among the runs
compared, with their units (``run 3 · K = 3 1/s``, ``run 4 · DLS λ = 0.05 m``), for the canvas legend, the plots'
key and the runs' tooltips (no Qt)."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from app.model.law_choice import law_text
from app.model.parameters import SOLVER_LABELS
from app.model.runs import Run
from core.session import RunParameters
from core.start import StartPose
from core.vocabulary import EdgePolicy

#: Between the run's number and each parameter that differs.
SEPARATOR = " · "
#: What a compared run says when it does not say how it was made (one read from a results CSV).
UNKNOWN_PARAMETERS = "parameters unknown"
#: Significant digits a number is shown with, the fewest first: more only when fewer would show two different
#: values alike (a gain of 10 and one of 10.0000001 are two runs).
DIGITS = (6, 10, 17)
#: As many digits as tell every float from every other: two parameters differ when their texts at this differ.
EXACT = DIGITS[-1]

#: One parameter as a label says it, with ``digits`` significant digits for its numbers.
Part = Callable[[RunParameters, int], str]


def _number(value: float, digits: int) -> str:
    return f"{value:.{digits}g}"


def start_label(start: StartPose | None, digits: int = DIGITS[0]) -> str:
    """Where a run started, with its unit: ``start on path``, ``start offset (0.05, -0.02) m``, ``start q (0.9, -1.6)
    rad``.

    Example:
        >>> start_label(StartPose(q=(0.9, -1.6)))
        'start q (0.9, -1.6) rad'
    """
    if start is None:
        return "start on path"
    pair, kind, unit = (start.offset, "offset", "m") if start.offset is not None else (start.q, "q", "rad")
    assert pair is not None
    return f"start {kind} ({_number(pair[0], digits)}, {_number(pair[1], digits)}) {unit}"


def _retime_label(parameters: RunParameters, digits: int) -> str:
    speed = parameters.retime_vmax
    if speed is None:
        return "not retimed"
    return "retimed to vmax" if speed == parameters.vmax else f"retimed to {_number(speed, digits)} m/s"


EDGE_WORDS = {EdgePolicy.STOP: "stops at the edge", EdgePolicy.FOLLOW: "follows the edge"}

#: Every parameter a run holds, in the runs table's column order, then those it has no column for.
PARTS: tuple[Part, ...] = (
    lambda p, digits: law_text(p.law, digits),
    lambda p, digits: SOLVER_LABELS.get(p.solver, str(p.solver)),
    lambda p, digits: f"K = {_number(p.gain, digits)} 1/s",
    lambda p, digits: f"h = {_number(p.h, digits)} s",
    lambda p, digits: f"vmax = {_number(p.vmax, digits)} m/s",
    lambda p, digits: f"l1 = {_number(p.l1, digits)} m",
    lambda p, digits: f"l2 = {_number(p.l2, digits)} m",
    lambda p, digits: start_label(p.start, digits),
    lambda p, digits: f"elbow {p.elbow.value}",
    lambda p, digits: EDGE_WORDS.get(p.edge, str(p.edge)),
    _retime_label,
)


def _differing_texts(part: Part, known: Sequence[RunParameters]) -> list[str] | None:
    """Each run's text of ``part``, with the fewest digits that keep different values apart; ``None`` when all agree."""
    exact = {part(parameters, EXACT) for parameters in known}
    if len(exact) < 2:
        return None
    for digits in DIGITS:
        texts = [part(parameters, digits) for parameters in known]
        if len(set(texts)) == len(exact):
            return texts
    raise AssertionError("unreachable: the exact texts tell the values apart")


def comparison_labels(compared: Sequence[tuple[int, RunParameters | None]]) -> list[str]:
    """The label of each compared run ``(number, parameters)``, in order: ``run N`` and, when several are
    compared, every parameter that differs among them, with its unit. A run alone is ``run N``; a run whose
    parameters are not known says so when compared with runs whose parameters are.

    Example:
        >>> slow, fast = RunParameters(1.0, 0.8, 1.0, 0.001, gain=3), RunParameters(1.0, 0.8, 1.0, 0.001, gain=30)
        >>> comparison_labels([(3, slow), (4, fast)])
        ['run 3 · K = 3 1/s', 'run 4 · K = 30 1/s']
        >>> comparison_labels([(3, slow)])
        ['run 3']
    """
    labels = [[f"run {number}"] for number, _ in compared]
    if len(compared) < 2:
        return [label[0] for label in labels]
    known = [
        (label, parameters) for label, (_, parameters) in zip(labels, compared, strict=True) if parameters is not None
    ]
    for part in PARTS:
        texts = _differing_texts(part, [parameters for _, parameters in known])
        for (label, _), text in zip(known, texts or (), strict=False):
            label.append(text)
    for label, (_, parameters) in zip(labels, compared, strict=True):
        if parameters is None and known:  # among runs none of which says how it was made, none is told apart
            label.append(UNKNOWN_PARAMETERS)
    return [SEPARATOR.join(label) for label in labels]


def run_labels(runs: Sequence[Run]) -> dict[int, str]:
    """The label of each of these runs (compared with each other), by run number."""
    labels = comparison_labels([(run.number, run.parameters) for run in runs])
    return {run.number: label for run, label in zip(runs, labels, strict=True)}
