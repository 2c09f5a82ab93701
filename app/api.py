"""The original's scripting API under its public name: ``from app.api import prepare_simulation, start_simulation``.

The code lives in :mod:`app.headless.api` (the headless folder); this name is what scripts written for the
MATLAB original and the docs import, so it stays.
"""

from app.headless.api import (
    MAX_H_STEP,
    GuiUnavailableError,
    SimulationDescription,
    prepare_simulation,
    run_simulation,
    start_simulation,
)

__all__ = [
    "MAX_H_STEP",
    "GuiUnavailableError",
    "SimulationDescription",
    "prepare_simulation",
    "run_simulation",
    "start_simulation",
]
