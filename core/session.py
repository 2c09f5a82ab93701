"""Sessions: the window's parameters, every run's record and the studies, saved as JSON so each run replays bit for bit.

The records themselves are :mod:`core.records`; their names are importable from here too (``from
core.session import RunRecord``), as they were before the records had a module of their own.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any, TypeVar

import numpy as np

from core import fields as check
from core.atomic import AtomicTextFile
from core.bounded import read_bounded
from core.checks import file_path, shown
from core.errors import ArgError, FileError, FileFormatError
from core.fields import InvalidField, within
from core.inputs import CursorInput, ExpressionInput, RunInput, SamplesInput, Stroke
from core.law import ResolvedRate
from core.records import DEFAULT_PARAMETERS as DEFAULT_PARAMETERS
from core.records import OPTIONAL_PARAMETERS, start_from_document
from core.records import RecordedOutcome as RecordedOutcome
from core.records import RunParameters as RunParameters
from core.records import RunRecord as RunRecord
from core.records import RunReplay as RunReplay
from core.records import replay_run as replay_run
from core.records import validate_parameters as validate_parameters
from core.results import RunResult
from core.start import StartPose
from core.study_record import MAX_STUDY_RUNS as MAX_STUDY_RUNS
from core.study_record import STUDIED as STUDIED
from core.study_record import Study as Study
from core.study_record import StudyRecord as StudyRecord
from core.summary import LATER_FIGURES, RunSummary
from core.summary import same_summary as same_summary
from core.version import __version__
from core.vocabulary import RunStatus

FORMAT_NAME = "twolink-session"
FORMAT_VERSION = 2
#: The version of a file that holds studies; a session without studies is written as :data:`FORMAT_VERSION`,
#: so twolink versions from before studies still open it.
STUDIES_VERSION = 4
#: The first version with studies: one parameter each, summaries without final_error and max_joint_rate, no
#: settling tolerance. Its files still open (their studies' missing figures are None until replayed).
FIRST_STUDIES_VERSION = 3
#: What changed since each older version, for a replay that comes out different.
#: Version 1 (twolink 0.1) sampled formulas at tmin + k*h rather than on MATLAB's colon, and
#: could start q1 2π off; its files still open, and their runs are replayed by today's rules.
CHANGES_SINCE: Mapping[int, str] = MappingProxyType(
    {
        1: "it was saved by twolink 0.1, which sampled formulas on a slightly different time grid (not MATLAB's "
        "colon) and could start q1 2π off: today's replay follows today's rules",
    }
)
READABLE_VERSIONS = (1, FORMAT_VERSION, FIRST_STUDIES_VERSION, STUDIES_VERSION)
#: The largest session file read (bytes): a reference or a live run of 10,000,000 samples, the most a run may
#: hold, takes under 700 MB. A larger file (or a device, an endless pipe) is refused before it is read whole.
MAX_SESSION_BYTES = 1 << 30
_SESSION_ADVICE = "it is not a session twolink saved; choose the session file itself."


def replay_session(session: Session) -> list[RunResult]:
    """Every run of ``session`` replayed, in order."""
    return [replay_run(record) for record in session.runs]


# --------------------------------------------------------------------------- studies
_STUDY_FLOATS = ("stop_time", "max_error", "rms_error", "settling_time")
#: What a study of a version 4 file may hold besides the fields of version 3 (each written only when set).
_STUDY_OPTIONAL = ("tolerance", "second_parameter", "second_values")


# --------------------------------------------------------------------------- the session
@dataclass(frozen=True, eq=False)
class Session:
    """A saved window: its parameters, the loaded reference, strokes drawn but not yet run, and every run.

    ``parameters`` is checked by :func:`validate_parameters` (keys missing from it take
    their :data:`DEFAULT_PARAMETERS` value) and kept read-only.
    """

    parameters: Mapping[str, Any] = field(default_factory=lambda: dict(DEFAULT_PARAMETERS))
    runs: tuple[RunRecord, ...] = ()
    loaded_reference: SamplesInput | None = None
    pending_strokes: tuple[Stroke, ...] = ()
    version: int = FORMAT_VERSION
    #: The studies of the window (Simulation → Study…), each with the summaries of its runs.
    studies: tuple[StudyRecord, ...] = ()

    def __post_init__(self) -> None:
        if self.version not in READABLE_VERSIONS:
            raise InvalidField(
                "version", f"must be one of {', '.join(map(str, READABLE_VERSIONS))}, found {shown(self.version)}."
            )
        object.__setattr__(self, "studies", tuple(self.studies))
        for index, study in enumerate(self.studies):
            if not isinstance(study, StudyRecord):
                raise InvalidField(f"studies[{index}]", f"must be a StudyRecord, found {shown(study)}.")
        with within("parameters"):
            object.__setattr__(self, "parameters", MappingProxyType(validate_parameters(self.parameters)))
        object.__setattr__(self, "runs", tuple(self.runs))
        object.__setattr__(self, "pending_strokes", tuple(self.pending_strokes))
        numbers: set[int] = set()
        for index, record in enumerate(self.runs):
            if not isinstance(record, RunRecord):
                raise InvalidField(f"runs[{index}]", f"must be a RunRecord, found {shown(record)}.")
            if record.number is not None:
                if record.number in numbers:
                    raise InvalidField(
                        f"runs[{index}].number", f"repeats the number {shown(record.number)} of an earlier run."
                    )
                numbers.add(record.number)
        for index, stroke in enumerate(self.pending_strokes):
            if not isinstance(stroke, Stroke):
                raise InvalidField(f"pending_strokes[{index}]", f"must be a Stroke, found {shown(stroke)}.")
        if self.loaded_reference is not None and not isinstance(self.loaded_reference, SamplesInput):
            raise InvalidField(
                "loaded_reference", f"must be a SamplesInput or None, found {shown(self.loaded_reference)}."
            )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Session):
            return NotImplemented
        return (
            dict(self.parameters) == dict(other.parameters)
            and self.runs == other.runs
            and self.loaded_reference == other.loaded_reference
            and self.pending_strokes == other.pending_strokes
            and self.version == other.version
            and self.studies == other.studies
        )

    __hash__ = None  # type: ignore[assignment]

    def with_run(self, record: RunRecord) -> Session:
        """This session with one more run at the end."""
        return replace(self, runs=self.runs + (record,))


# --------------------------------------------------------------------------- JSON form
def _arrays_document(item: SamplesInput | Stroke | CursorInput) -> dict[str, Any]:
    document: dict[str, Any] = {"kind": item.kind}
    for entry in fields(item):
        value = getattr(item, entry.name)
        # tolist() gives Python floats, which json writes with repr: the shortest exact text.
        document[entry.name] = value.tolist() if isinstance(value, np.ndarray) else value
    return document


def _input_document(run_input: RunInput) -> dict[str, Any]:
    if isinstance(run_input, ExpressionInput):
        return {
            "kind": run_input.kind,
            "x_expr": run_input.x_expr,
            "y_expr": run_input.y_expr,
            "tmin": run_input.tmin,
            "tmax": run_input.tmax,
        }
    return _arrays_document(run_input)


def _parameters_document(parameters: RunParameters) -> dict[str, Any]:
    optional = ("start", "law")
    document = {
        entry.name: getattr(parameters, entry.name) for entry in fields(parameters) if entry.name not in optional
    }
    # Optional, so a run on its path is written as before a start could be chosen (and such files read as before);
    # the law likewise, written only when it is not resolved rate.
    if parameters.start is not None:
        document["start"] = _start_document(parameters.start)
    if not isinstance(parameters.law, ResolvedRate):
        document["law"] = parameters.law.spec
    return document


def _start_document(start: StartPose) -> dict[str, list[float]]:
    """``{"offset": [dx0, dy0]}`` or ``{"q": [q1, q2]}``."""
    if start.offset is not None:
        return {"offset": list(start.offset)}
    assert start.q is not None
    return {"q": list(start.q)}


def _run_document(record: RunRecord) -> dict[str, Any]:
    summary = (
        None
        if record.summary is None
        else {entry.name: getattr(record.summary, entry.name) for entry in fields(record.summary)}
    )
    document = {
        "mode": record.mode,
        "parameters": _parameters_document(record.parameters),
        "input": _input_document(record.input),
        "summary": summary,
        "stopped_after": record.stopped_after,
    }
    # Optional, so files written before runs kept their numbers still read (numbered 1, 2, ...).
    if record.number is not None:
        document["number"] = record.number
    # Optional too: a live run without it (every one saved before the catch-up) ends at its release.
    if record.catch_up:
        document["catch_up"] = True
    return document


def _summary_number(value: float) -> float | str | None:
    """A float of a study's summary for JSON, which has no NaN or infinity: NaN as null, infinities as text."""
    if math.isnan(value):
        return None
    return value if math.isfinite(value) else ("inf" if value > 0 else "-inf")


def _study_document(record: StudyRecord) -> dict[str, Any]:
    study = record.study
    # One list per column (not an object per run): a study of 10,000 runs stays a short, readable file.
    # A figure of a study read from a version 3 file and not replayed is not held: its column is left out.
    held = [name for name in LATER_FIGURES if all(getattr(line, name) is not None for line in record.summaries)]
    columns: dict[str, list[Any]] = {name: [] for name in ("status", "samples", *_STUDY_FLOATS, *held)}
    for summary in record.summaries:
        columns["status"].append(str(summary.status))
        columns["samples"].append(summary.samples)
        for name in (*_STUDY_FLOATS, *held):
            columns[name].append(_summary_number(getattr(summary, name)))
    document: dict[str, Any] = {"parameter": study.parameter, "values": list(study.values)}
    if study.second_parameter is not None:
        document["second_parameter"] = study.second_parameter
        document["second_values"] = list(study.second_values)
    if study.tolerance is not None:
        document["tolerance"] = study.tolerance
    return {**document, "base": _run_document(study.base), "summaries": columns}


def _window_parameter_document(key: str, value: Any) -> Any:
    """One window parameter as the file writes it: infinity as null, the start pose and the law as run records do."""
    if key == "speed" and value == math.inf:
        return None
    if key == "start":
        return _start_document(value)
    return value.spec if key == "law" else value


def session_document(session: Session) -> dict[str, Any]:
    """The session as plain JSON-ready data (dicts, lists, str, float, int, bool, None)."""
    document = {
        "format": FORMAT_NAME,
        # Written in today's format, whatever the version it was read from; studies need version 4.
        "version": STUDIES_VERSION if session.studies else FORMAT_VERSION,
        "generator": f"twolink {__version__}",
        "parameters": {key: _window_parameter_document(key, value) for key, value in session.parameters.items()},
        "loaded_reference": None if session.loaded_reference is None else _arrays_document(session.loaded_reference),
        "pending_strokes": [_arrays_document(stroke) for stroke in session.pending_strokes],
        "runs": [_run_document(record) for record in session.runs],
    }
    if session.studies:
        document["studies"] = [_study_document(record) for record in session.studies]
    return document


def _pretty(value: Any, indent: int = 0) -> str:
    """Indented JSON for objects, but each list of numbers on one line so long runs stay readable."""
    inner = " " * (indent + 2)
    if isinstance(value, dict) and value:
        items = [f"{inner}{json.dumps(key)}: {_pretty(item, indent + 2)}" for key, item in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + " " * indent + "}"
    if isinstance(value, list) and value and any(isinstance(item, dict) for item in value):
        items = [f"{inner}{_pretty(item, indent + 2)}" for item in value]
        return "[\n" + ",\n".join(items) + "\n" + " " * indent + "]"
    return json.dumps(value, ensure_ascii=False, allow_nan=False)


def session_to_json(session: Session) -> str:
    """The session's JSON text (every float written so that it reads back identical)."""
    return _pretty(session_document(session)) + "\n"


def _keys(document: object, name: str, required: Sequence[str], optional: Sequence[str] = ()) -> dict[str, Any]:
    if not isinstance(document, dict):
        if not name:
            raise InvalidField("", f"the file must hold a JSON object at the top level, found {shown(document)}.")
        raise InvalidField(name, f"must be an object, found {shown(document)}.")
    missing = [key for key in required if key not in document]
    if missing:
        raise InvalidField(f"{name}.{missing[0]}" if name else missing[0], "is missing.")
    unknown = [key for key in document if key not in required and key not in optional]
    if unknown:
        raise InvalidField(f"{name}.{unknown[0]}" if name else unknown[0], "is not a known field.")
    return document


ArraysInput = TypeVar("ArraysInput", SamplesInput, Stroke, CursorInput)


def _arrays_from_document(document: object, cls: type[ArraysInput], name: str) -> ArraysInput:
    names: list[str] = [entry.name for entry in fields(cls)]
    data = _keys(
        document,
        name,
        ["kind", *names] if cls is not SamplesInput else ["kind", "t", "x", "y", "h"],
        ["name"] if cls is SamplesInput else (),
    )
    if data["kind"] != cls.kind:
        raise InvalidField(f"{name}.kind", f"must be {cls.kind!r}, found {shown(data['kind'])}.")
    values = {key: data[key] for key in names if key in data}
    with within(name):
        return cls(**values)


def _input_from_document(document: object, name: str) -> RunInput:
    if not isinstance(document, dict):
        raise InvalidField(name, f"must be an object, found {shown(document)}.")
    if "kind" not in document:
        raise InvalidField(f"{name}.kind", "is missing.")
    kind = document["kind"]
    if kind == ExpressionInput.kind:
        data = _keys(document, name, ["kind", "x_expr", "y_expr", "tmin", "tmax"])
        with within(name):
            return ExpressionInput(data["x_expr"], data["y_expr"], data["tmin"], data["tmax"])
    if kind == SamplesInput.kind:
        return _arrays_from_document(document, SamplesInput, name)
    if kind == Stroke.kind:
        return _arrays_from_document(document, Stroke, name)
    if kind == CursorInput.kind:
        return _arrays_from_document(document, CursorInput, name)
    raise InvalidField(f"{name}.kind", f"must be expression, samples, stroke or cursor; found {shown(kind)}.")


def _run_from_document(document: object, name: str) -> RunRecord:
    data = _keys(document, name, ["mode", "parameters", "input", "summary", "stopped_after"], ["number", "catch_up"])
    parameter_names = [entry.name for entry in fields(RunParameters) if entry.name not in ("start", "law")]
    parameters = dict(_keys(data["parameters"], f"{name}.parameters", parameter_names, ["start", "law"]))
    if "start" in parameters:
        parameters["start"] = start_from_document(parameters["start"], f"{name}.parameters.start")
    with within(f"{name}.parameters"):
        run_parameters = RunParameters(**parameters)
    run_input = _input_from_document(data["input"], f"{name}.input")
    summary = None
    if data["summary"] is not None:
        summary_names = [entry.name for entry in fields(RecordedOutcome)]
        summary_data = _keys(data["summary"], f"{name}.summary", summary_names)
        with within(f"{name}.summary"):
            summary = RecordedOutcome(**summary_data)
    with within(name):
        return RunRecord(
            data["mode"],
            run_parameters,
            run_input,
            summary,
            data["stopped_after"],
            data.get("number"),
            data.get("catch_up", False),
        )


def _list(document: object, name: str) -> list[Any]:
    if not isinstance(document, list):
        raise InvalidField(name, f"must be a list, found {shown(document)}.")
    return document


def _summary_float(value: object, name: str) -> float:
    """A float of a study's summary as :func:`_summary_number` writes it (null: NaN)."""
    if value is None:
        return math.nan
    if value in ("inf", "-inf"):
        return float(value)  # one of the two texts
    return check.number(value, name)


def _study_lines(document: object, name: str, version: int) -> tuple[RunSummary, ...]:
    """The summaries of a study from their columns, every column as long as the first."""
    names = [entry.name for entry in fields(RunSummary) if entry.name not in LATER_FIGURES]
    later = LATER_FIGURES if version >= STUDIES_VERSION else ()
    columns = {key: _list(value, f"{name}.{key}") for key, value in _keys(document, name, names, later).items()}
    size = len(columns["status"])
    for key, column in columns.items():
        if len(column) != size:
            raise InvalidField(f"{name}.{key}", f"holds {len(column)} values, but status holds {size}.")
    lines = []
    for index in range(size):
        status = check.choice(columns["status"][index], f"{name}.status[{index}]", RunStatus)
        samples = check.count(columns["samples"][index], f"{name}.samples[{index}]")
        numbers = [_summary_float(columns[key][index], f"{name}.{key}[{index}]") for key in _STUDY_FLOATS]
        figures = [
            _summary_float(columns[key][index], f"{name}.{key}[{index}]") if key in columns else None
            for key in LATER_FIGURES
        ]
        lines.append(RunSummary(status, samples, *numbers, *figures))
    return tuple(lines)


def _study_from_document(document: object, name: str, version: int) -> StudyRecord:
    optional = _STUDY_OPTIONAL if version >= STUDIES_VERSION else ()
    data = _keys(document, name, ["parameter", "values", "base", "summaries"], optional)
    base = _run_from_document(data["base"], f"{name}.base")
    values = _list(data["values"], f"{name}.values")
    second = tuple(_list(data["second_values"], f"{name}.second_values")) if "second_values" in data else ()
    tolerance = data.get("tolerance")
    if tolerance is not None:
        tolerance = check.number(tolerance, f"{name}.tolerance")
    summaries = _study_lines(data["summaries"], f"{name}.summaries", version)
    with within(name):
        study = Study(base, data["parameter"], tuple(values), tolerance, data.get("second_parameter"), second)
        return StudyRecord(study, summaries)


def session_from_document(document: object) -> Session:
    """A session from parsed JSON data; raises ARG_ERROR naming the first bad field."""
    data = _keys(
        document,
        "",
        ["format", "version", "parameters", "loaded_reference", "pending_strokes", "runs"],
        ["generator", "studies"],
    )
    if data["format"] != FORMAT_NAME:
        raise InvalidField("format", f"must be {FORMAT_NAME!r}, found {shown(data['format'])}: not a twolink session.")
    version = data["version"]
    if not isinstance(version, int) or isinstance(version, bool):
        raise InvalidField("version", f"must be a whole number, found {shown(version)}.")
    if version > STUDIES_VERSION:
        raise InvalidField(
            "version",
            f"is {shown(version)}: the file was written by a newer twolink; this one reads versions up to "
            f"{STUDIES_VERSION}. Update twolink to open it.",
        )
    if version not in READABLE_VERSIONS:
        raise InvalidField(
            "version",
            f"is {shown(version)}, which no twolink ever wrote (this one reads versions "
            f"{', '.join(map(str, READABLE_VERSIONS))}).",
        )
    if "studies" in data and version < FIRST_STUDIES_VERSION:
        raise InvalidField(
            "studies",
            f"appear in version {FIRST_STUDIES_VERSION} files and later only, but this file says version {version}: "
            "was its version or its studies edited by hand?",
        )
    parameters = _keys(data["parameters"], "parameters", list(DEFAULT_PARAMETERS), OPTIONAL_PARAMETERS)
    with within("parameters"):
        parameters = validate_parameters(parameters, fill_defaults=False)
    loaded = None
    if data["loaded_reference"] is not None:
        loaded = _arrays_from_document(data["loaded_reference"], SamplesInput, "loaded_reference")
    strokes = tuple(
        _arrays_from_document(stroke, Stroke, f"pending_strokes[{index}]")
        for index, stroke in enumerate(_list(data["pending_strokes"], "pending_strokes"))
    )
    runs = tuple(_run_from_document(run, f"runs[{index}]") for index, run in enumerate(_list(data["runs"], "runs")))
    studies = tuple(
        _study_from_document(study, f"studies[{index}]", version)
        for index, study in enumerate(_list(data.get("studies", []), "studies"))
    )
    return Session(
        parameters=parameters,
        runs=runs,
        loaded_reference=loaded,
        pending_strokes=strokes,
        version=version,
        studies=studies,
    )


def session_from_json(text: str, source: str = "<session>") -> Session:
    """A session from its JSON text; anything malformed raises FILE_FORMAT_ERROR naming ``source`` and the field."""
    if not isinstance(text, str):
        raise ArgError(f"session_from_json needs the file's text (a str), got {shown(text)}.")
    if not text.strip():
        raise FileFormatError(f"{source!r} is empty: it is not a session file.")
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        truncated = " (the file looks truncated)" if error.pos >= len(text.rstrip()) else ""
        raise FileFormatError(
            f"{source!r} is not valid JSON{truncated}: {error.msg} at line {error.lineno}, column {error.colno}."
        ) from None
    except ValueError:
        # Python refuses integers of more than 4300 digits: a corrupted file, not a number.
        raise FileFormatError(
            f"{source!r} is not a usable session file: it holds a number with thousands of digits (is it corrupted?)."
        ) from None
    except RecursionError:
        raise FileFormatError(f"{source!r} nests lists or objects too deeply to be a session file.") from None
    try:
        return session_from_document(document)
    except InvalidField as error:
        raise FileFormatError(f"{source!r} is not a valid session file: {error.message}") from None
    except RecursionError:  # pragma: no cover - nesting deep enough to parse but not to walk
        raise FileFormatError(f"{source!r} nests lists or objects too deeply to be a session file.") from None


# --------------------------------------------------------------------------- files
def save_session(path: str | Path, session: Session) -> Path:
    """Write ``session`` as JSON atomically: a failure (permission, full disk) leaves any earlier file intact.

    The text goes to a temporary file beside ``path``, is flushed to disk, then renamed
    over ``path``. Raises FILE_ERROR naming the path.
    """
    if not isinstance(session, Session):
        raise ArgError(f"save_session needs a Session, got {shown(session)}.")
    text = session_to_json(session)
    file = AtomicTextFile(path, what="the session", newline="\n")
    file.write(text)
    return file.commit()


def load_session(path: str | Path) -> Session:
    """Read a session file; FILE_ERROR if it cannot be read, FILE_FORMAT_ERROR (with the reason) if it is malformed."""
    path = file_path(path, "session")
    try:
        raw = read_bounded(path, MAX_SESSION_BYTES, "session file", _SESSION_ADVICE)
    except FileNotFoundError:
        raise FileError(f"Session file {str(path)!r} does not exist.") from None
    except IsADirectoryError:
        raise FileError(f"{str(path)!r} is a folder, not a session file.") from None
    except OSError as error:
        raise FileError(f"Cannot read session file {str(path)!r}: {error.strerror or error}.") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        raise FileFormatError(f"{str(path)!r} is not a session file: byte {error.start} is not UTF-8 text.") from None
    return session_from_json(text, str(path))
