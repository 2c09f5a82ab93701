"""What a loaded reference file or an opened session puts in the window model, and the window as a session (no Qt).

Pure functions of the values :class:`app.model.window.WindowModel` holds; the model keeps the
state and says what changed.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

from app.model import session_mapping
from app.model.parameters import FILE_PRESET, Parameters
from app.model.runs import Run
from core import Reference
from core.inputs import Stroke
from core.session import Session
from core.vocabulary import Mode


@dataclass(frozen=True)
class LoadedReference:
    """A reference loaded from a file (or handed over by a script) as the given signal."""

    reference: Reference
    name: str
    label: str


def with_loaded_values(parameters: Parameters, loaded: LoadedReference | None) -> Parameters:
    """``parameters`` showing what the loaded file really uses: its tmin and tmax, and in Given signal its h."""
    if loaded is None:
        return parameters
    reference = loaded.reference
    h = reference.h if parameters.mode is Mode.GIVEN else parameters.h
    return replace(parameters, tmin=reference.tmin, tmax=reference.tmax, h=h)


def opened(
    parameters: Parameters, loaded: tuple[Reference | None, str]
) -> tuple[LoadedReference | None, Parameters, str]:
    """What an opened session's panel shows: its loaded file (if any), the parameters, and the preset key."""
    reference, name = loaded
    if reference is None:
        return None, parameters, session_mapping.preset_key(parameters)
    file = LoadedReference(reference, name, f"File: {name or 'samples'}")
    return file, with_loaded_values(parameters, file), FILE_PRESET


def window_session(
    parameters: Parameters, runs: Iterable[Run], loaded: LoadedReference | None, strokes: Sequence[Stroke]
) -> Session:
    """The window as a session: parameters, the loaded CSV in use, strokes not yet run, and every run's record."""
    records = [run.record for run in runs if run.record is not None]
    return session_mapping.build_session(
        parameters,
        records,
        None if loaded is None else loaded.reference,
        "" if loaded is None else loaded.name,
        strokes,
    )
