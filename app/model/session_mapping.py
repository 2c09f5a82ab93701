"""Sessions and the window: each run's exact inputs as a core record, and the window state a session file holds (no Qt)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

from app.model.law_choice import LawChoice
from app.model.parameters import CUSTOM_PRESET, PRESETS, SPEEDS, Parameters
from app.model.runs import Path, Run
from app.model.start_choice import StartChoice
from core import LiveSimulator, Reference, RunResult, SimulationError
from core.errors import FileFormatError
from core.inputs import CursorInput, ExpressionInput, SamplesInput, Stroke
from core.law import Law, ResolvedRate
from core.session import DEFAULT_PARAMETERS, RunParameters, RunRecord, Session
from core.vocabulary import Mode

# Beyond this many samples over all runs (about 1.1 GB of results) a session is refused:
# the window never makes that much in one sitting, so such a file is corrupted or not ours.
MAX_SESSION_SAMPLES = 20_000_000
_PARAMETER_FIELDS = frozenset(item.name for item in fields(Parameters))


def retime_vmax(parameters: Parameters) -> float | None:
    """The speed strokes and given signals are retimed to when the panel's "Retime to vmax" is on, else ``None``."""
    return float(parameters.vmax) if parameters.retime else None


def session_parameters(parameters: Parameters) -> dict[str, Any]:
    """The panel's values under the keys of :data:`core.session.DEFAULT_PARAMETERS`, its start off the path and its law
    (each only when set: a field being edited is saved as the default, as the file cannot hold its text)."""
    values = {name: getattr(parameters, name) for name in DEFAULT_PARAMETERS}
    start = parameters.start.pose()
    if start is not None:
        values["start"] = start
    law = parameters.law.law()
    if law is not None and not isinstance(law, ResolvedRate):
        values["law"] = law
    return values


def panel_parameters(values: Mapping[str, Any]) -> Parameters:
    """The panel's values from a session's parameters (keys the panel lacks are left out)."""
    chosen = {name: value for name, value in values.items() if name in _PARAMETER_FIELDS}
    # The panel offers a few playback speeds; a file's other speed falls back to real time.
    if "speed" in chosen and chosen["speed"] not in [value for value, _ in SPEEDS]:
        chosen["speed"] = 1.0
    chosen["start"] = StartChoice.of(values.get("start"))
    chosen["law"] = LawChoice.of(values.get("law"))
    return Parameters(**chosen)


def run_parameters(parameters: Parameters, h: float | None = None) -> RunParameters:
    """The settings a run of the panel's values is made with (``h`` from a loaded file, when it has its own); ARG_ERROR
    while the law's number is invalid (Run is refused then)."""
    return RunParameters(
        l1=parameters.l1,
        l2=parameters.l2,
        vmax=parameters.vmax,
        h=parameters.h if h is None else h,
        gain=parameters.gain,
        solver=parameters.solver,
        elbow=parameters.elbow,
        retime_vmax=retime_vmax(parameters) if parameters.mode is not Mode.LIVE else None,
        start=parameters.start.pose(),
        law=parameters.law.law_of(parameters.law.kind),
    )


def with_law(parameters: Parameters, law: Law) -> Parameters:
    """``parameters`` with ``law`` as the panel's law (Compare the three laws runs the given signal under each)."""
    return replace(parameters, law=LawChoice.of(law))


def given_record(parameters: Parameters, reference: Reference, loaded_name: str | None) -> RunRecord:
    """The record of a Given-signal run of ``reference`` (the panel's formulas, or a loaded CSV when ``loaded_name``).

    The panel's reference is sampled from its formulas exactly as
    :meth:`core.inputs.ExpressionInput.reference` samples them, so the record rebuilds it bit
    for bit (a test pins that). Formulas a record cannot hold fall back to the samples themselves.
    """
    settings = run_parameters(parameters, reference.h)
    if loaded_name is None and reference.source == "expression":
        try:
            signal = ExpressionInput(parameters.x_expr, parameters.y_expr, parameters.tmin, parameters.tmax)
            return RunRecord(Mode.GIVEN, settings, signal)
        except SimulationError:
            pass
    return RunRecord(Mode.GIVEN, settings, SamplesInput.from_reference(reference, loaded_name or ""))


def stroke_record(parameters: Parameters, stroke: Stroke) -> RunRecord:
    """The record of a drawn stroke's run: its raw timestamped points, the step and the retime setting."""
    return RunRecord(Mode.DRAWN, run_parameters(parameters), stroke)


def live_record(simulator: LiveSimulator, run_result: RunResult) -> tuple[RunRecord, Path]:
    """The record of a finished live run (every cursor sample pushed, with its time) and the cursor's path."""
    record = RunRecord.from_live_simulator(simulator, run_result)
    assert isinstance(record.input, CursorInput)
    return record, record.input.path()


def reference_path(record: RunRecord) -> Path:
    """``(x*, y*)`` of everything the run was asked to follow, for the canvas (the cursor path of a live run)."""
    if isinstance(record.input, CursorInput):
        return record.input.path()
    reference = record.reference()
    return reference.x, reference.y


def estimated_samples(record: RunRecord) -> float:
    """About how many samples replaying ``record`` computes (before running it)."""
    h = record.parameters.h
    run_input = record.input
    if isinstance(run_input, ExpressionInput):
        samples = (run_input.tmax - run_input.tmin) / h + 1
    elif isinstance(run_input, SamplesInput):
        samples = float(run_input.t.size)
    elif isinstance(run_input, Stroke):
        samples = run_input.duration_bound(record.parameters.retime_vmax) / h + 1
    else:
        samples = (float(run_input.t[-1]) - float(run_input.t[0])) / h + 1
    if record.stopped_after is not None:
        samples = min(samples, float(record.stopped_after))
    return samples


@dataclass(frozen=True)
class RestoredRun:
    """A run of an opened session: the replayed result, its record, the path it followed, and whether it matched."""

    result: RunResult
    record: RunRecord
    reference_path: Path
    matches_summary: bool


def restored_runs(restored: Sequence[RestoredRun]) -> list[Run]:
    """The runs of an opened session, under the numbers they had (files from before numbers were kept: 1, 2, …)."""
    runs = []
    taken: set[int] = set()
    for index, run in enumerate(restored, start=1):
        number = run.record.number if run.record.number is not None else index
        if number in taken:
            number = max(taken) + 1
        taken.add(number)
        runs.append(Run(number, run.result, replace(run.record, number=number), run.reference_path, exported=True))
    return runs


def check_session_size(session: Session, source: str) -> float:
    """About how many samples replaying ``session`` computes; FILE_FORMAT_ERROR (naming ``source``) if absurdly many."""
    total = sum(estimated_samples(record) for record in session.runs)
    if total > MAX_SESSION_SAMPLES:
        gigabytes = total * 7 * 8 / 1e9
        raise FileFormatError(
            f"{source!r} describes runs of about {total:.3g} samples in all (about {gigabytes:.3g} GB), more than "
            f"the {MAX_SESSION_SAMPLES:,} a window holds: the file is corrupted or was not written by twolink."
        )
    return total


def restored_run(record: RunRecord, result: RunResult) -> RestoredRun | None:
    """The opened run of ``record`` replayed as ``result``, or ``None`` when it replayed to nothing (left out).

    A run whose replay differs from its saved summary is kept (a newer core may round a
    last bit differently) and flagged. A run saved with no samples (a stroke that could not start,
    kept as a row with its error) comes back as it was saved.
    """
    if not len(result) and (record.summary is None or not record.summary.matches(result)):
        return None
    try:
        path = reference_path(record)
    except SimulationError:
        path = (result.x_ref, result.y_ref)
    matches = record.summary is None or record.summary.matches(result)
    return RestoredRun(result, record, path, matches)


def build_session(
    parameters: Parameters,
    records: Sequence[RunRecord],
    loaded_reference: Reference | None,
    loaded_name: str,
    pending_strokes: Sequence[Stroke],
) -> Session:
    """The session of a window: its panel, its runs' records, the loaded CSV and the strokes not yet run."""
    loaded = None if loaded_reference is None else SamplesInput.from_reference(loaded_reference, loaded_name)
    return Session(
        parameters=session_parameters(parameters),
        runs=tuple(records),
        loaded_reference=loaded,
        pending_strokes=tuple(pending_strokes),
    )


def loaded_reference_of(session: Session) -> tuple[Reference | None, str]:
    """The session's loaded reference CSV, exactly as it was read, and its file name."""
    if session.loaded_reference is None:
        return None, ""
    return session.loaded_reference.reference(), session.loaded_reference.name


def preset_key(parameters: Parameters) -> str:
    """The preset whose given signal the parameters hold, or ``"custom"``."""
    signal = (parameters.x_expr, parameters.y_expr, parameters.tmin, parameters.tmax, parameters.h)
    return next(
        (
            preset.key
            for preset in PRESETS
            if (preset.x_expr, preset.y_expr, preset.tmin, preset.tmax, preset.h) == signal
        ),
        CUSTOM_PRESET,
    )
