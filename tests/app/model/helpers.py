"""What several tests of the window model share: strokes and a run finished without the window."""

from __future__ import annotations

import math

import numpy as np

from app.model import WindowModel
from core import Stroke


def finish_running(model: WindowModel) -> None:
    """Drive the running runs to their ends as the frame loop would, as fast as possible."""
    clock = [0.0]

    def now() -> float:
        return clock[0]

    while model.running is not None:
        job = model.running.job
        error = None
        try:
            job.advance(now(), now, math.inf)
        except Exception as raised:  # noqa: BLE001 - the run's SimulationError, as Runner.tick catches it
            error = raised
        clock[0] += 1.0
        if error is not None or job.finished:
            result = error.partial if error is not None and error.partial is not None else job.result()
            model.run_ended(result, error)


def stroke(points: list[tuple[float, float]], step: float = 0.1) -> Stroke:
    return Stroke(np.arange(len(points)) * step, [p[0] for p in points], [p[1] for p in points])
