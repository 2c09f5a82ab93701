"""What many tests share: the repository's root, the panel's default arm, a record's run by core.simulate alone."""

from __future__ import annotations

from pathlib import Path

from core import Arm, RunResult, SimulationError, simulate
from core.records import RunRecord

#: The checkout's top folder (pyproject.toml, resources/, the packages).
ROOT = Path(__file__).resolve().parents[1]

#: The panel's default arm (l1 = 1 m, l2 = 0.8 m: the ring 0.2 m < r < 1.8 m), the report's.
ARM = Arm(1.0, 0.8)


def simulated_alone(record: RunRecord) -> RunResult:
    """core.simulate of a Given-signal record's run, by itself (a failed run: the partial run its error carries)."""
    parameters = record.parameters
    try:
        return simulate(
            parameters.arm(),
            record.reference(),
            parameters.vmax,
            parameters.gain,
            parameters.solver,
            parameters.elbow,
            **parameters.start_keywords(),
            law=parameters.law,
        )
    except SimulationError as error:
        assert isinstance(error.partial, RunResult)
        return error.partial
