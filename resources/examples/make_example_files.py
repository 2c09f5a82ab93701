"""Regenerates the example data beside this file: a reference CSV (t,x,y) and a session with one run of each kind.

Run ``python -m resources.examples.make_example_files``; the files are package data, so
commit what it writes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from core import Arm, LiveSimulator, Reference, SimulationError, Stroke, simulate
from core.session import RunRecord, SamplesInput, Session, save_session

HERE = Path(__file__).resolve().parent
REFERENCE_CSV = HERE / "circle_reference.csv"
SESSION_JSON = HERE / "example_session.json"
ARM = dict(l1=1.0, l2=0.8)


def write_reference_csv(path: Path = REFERENCE_CSV) -> Reference:
    """A circle of radius 0.3 about (0.7, 0.3), 2 s at h = 0.02 s, as ``Reference.from_csv`` reads it.

    At most 0.3π = 0.94 m/s on each axis: it runs at the window's defaults (vmax 1 m/s).
    """
    t = np.arange(101) * 0.02
    x = 0.7 + 0.3 * np.cos(np.pi * t)
    y = 0.3 + 0.3 * np.sin(np.pi * t)
    # repr() is the shortest text that reads back to the identical float.
    lines = ["t,x,y"] + [f"{a!r},{b!r},{c!r}" for a, b, c in zip(t.tolist(), x.tolist(), y.tolist(), strict=True)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return Reference.from_csv(path)


def _stroke() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A hand-drawn-looking arc: uneven timestamps (about 60 Hz) and one repeated point."""
    times = np.cumsum(np.r_[0.0, np.full(30, 1 / 60) + 0.002 * np.sin(np.arange(30))])
    times[12] = times[11]  # the mouse reported the same instant twice
    angle = np.linspace(0.2, 1.4, times.size)
    return times, 1.1 * np.cos(angle), 1.1 * np.sin(angle)


def _live_run(edge: str) -> RunRecord:
    """A scripted drag, pushed frame by frame as the app does, then released (the arm catches up); in 'follow' it strays past the ring."""
    simulator = LiveSimulator(Arm(**ARM), vmax=1.0, h=0.001, edge=edge)
    reach = 1.9 if edge == "follow" else 1.5
    simulator.start(0.0, 1.0, 0.0)
    for frame in range(1, 61):
        t = frame / 60
        radius = 1.0 + (reach - 1.0) * t
        simulator.push(t, radius * np.cos(t), radius * np.sin(t))
        try:
            simulator.advance_to(t)
        except SimulationError:
            break
    if simulator.error is None:
        simulator.release()
    simulator.finish()
    return RunRecord.from_live_simulator(simulator)


def build_session(reference: Reference) -> Session:
    """One run of each kind: expressions (the report's Example 1), a loaded CSV, a stroke, two live drags."""
    given = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, vmax=1.0, h=0.001, **ARM)
    given = given.with_summary(simulate(Arm(**ARM), given.reference(), 1.0))
    loaded = RunRecord.given_samples(
        reference.t, reference.x, reference.y, h=reference.h, vmax=1.0, name=REFERENCE_CSV.name, **ARM
    )
    loaded = loaded.with_summary(simulate(Arm(**ARM), loaded.reference(), 1.0))
    times, xs, ys = _stroke()
    stroke = RunRecord.stroke(times, xs, ys, vmax=1.0, h=0.001, retime_vmax=1.0, **ARM)
    stroke = stroke.with_summary(simulate(Arm(**ARM), stroke.reference(), 1.0, mode="OFFLINE_MANUAL"))
    parameters = {"mode": "ONLINE", "plot_mode": "PLOT_WITH_LINKS", "vmax": 1.0, "h": 0.001, "edge": "follow"}
    return Session(
        parameters=parameters,
        runs=(given, loaded, stroke, _live_run("stop"), _live_run("follow")),
        loaded_reference=SamplesInput.from_reference(reference, REFERENCE_CSV.name),
        pending_strokes=(Stroke(times[:10], xs[:10] - 0.5, ys[:10]),),
    )


def main() -> None:
    """Write both files."""
    reference = write_reference_csv()
    save_session(SESSION_JSON, build_session(reference))
    print(f"wrote {REFERENCE_CSV} and {SESSION_JSON}")


if __name__ == "__main__":
    main()
