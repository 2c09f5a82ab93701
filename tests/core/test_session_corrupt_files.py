"""Every malformed session file gives FILE_FORMAT_ERROR naming the file and the field; saving is atomic."""

from __future__ import annotations

import errno
import json
import math
import os
import stat
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from core import ArgError, FileError, FileFormatError, SimulationError
from core.session import (
    ExpressionInput,
    RunParameters,
    RunRecord,
    Session,
    Stroke,
    load_session,
    save_session,
    session_to_json,
)

L1, L2 = 1.0, 0.8


def valid_session() -> Session:
    """A small session with one run of each input kind (summaries where a run was made)."""
    given = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, l1=L1, l2=L2, vmax=1.0, h=0.001)
    samples = RunRecord.given_samples(
        [0.0, 0.1, 0.2], [1.0, 1.01, 1.02], [0.0, 0.0, 0.0], l1=L1, l2=L2, vmax=1.0, h=0.1, name="ref.csv"
    )
    stroke = RunRecord.stroke(
        [0.0, 0.02, 0.02, 0.05], [1.0, 1.01, 1.02, 1.03], [0.0, 0.01, 0.02, 0.03], l1=L1, l2=L2, vmax=1.0, h=0.001
    )
    live = RunRecord.live(
        [[0.0, 1.0, 0.0], [0.02, 1.01, 0.0], [0.04, 1.02, 0.01]], l1=L1, l2=L2, vmax=1.0, h=0.001, edge="follow"
    )
    from core.session import replay_run

    return Session(runs=tuple(record.with_summary(replay_run(record)) for record in (given, samples, stroke, live)))


def valid_document() -> dict:
    return json.loads(session_to_json(valid_session()))


def mutated(change: Callable[[dict], object]) -> str:
    document = valid_document()
    change(document)
    # json.dumps writes NaN and Infinity as bare words, as a careless writer would.
    return json.dumps(document)


def text_replaced(old: str, new: str) -> str:
    text = json.dumps(valid_document())
    assert old in text
    return text.replace(old, new, 1)


def setter(*keys_and_value):
    *keys, value = keys_and_value

    def change(document: dict) -> None:
        target = document
        for key in keys[:-1]:
            target = target[key]
        target[keys[-1]] = value

    return change


def deleter(*keys):
    def change(document: dict) -> None:
        target = document
        for key in keys[:-1]:
            target = target[key]
        del target[keys[-1]]

    return change


VALID_TEXT = json.dumps(valid_document())

# name -> (file content, a phrase the message must contain)
CORRUPT_FILES: dict[str, tuple[str | bytes, str]] = {
    "empty file": ("", "is empty"),
    "only whitespace": ("  \n\t\n", "is empty"),
    "not JSON": ("hello, session", "not valid JSON"),
    "truncated in the middle": (VALID_TEXT[: len(VALID_TEXT) // 2], "truncated"),
    "truncated by one character": (VALID_TEXT[:-1], "truncated"),
    "binary garbage": (b"\xff\xfe\x00\x81session", "not UTF-8"),
    "a list at the top": ("[1, 2, 3]", "top level"),
    "not a twolink session": (mutated(setter("format", "other-app")), "not a twolink session"),
    "future version": (mutated(setter("version", 5)), "newer twolink"),
    "version zero": (mutated(setter("version", 0)), "version"),
    "version as text": (mutated(setter("version", "1")), "version must be a whole number"),
    "version as true": (mutated(setter("version", True)), "version must be a whole number"),
    "missing version": (mutated(deleter("version")), "version is missing"),
    "missing runs": (mutated(deleter("runs")), "runs is missing"),
    "runs not a list": (mutated(setter("runs", {"0": 1})), "runs must be a list"),
    "missing parameter": (mutated(deleter("parameters", "l1")), "parameters.l1 is missing"),
    "unknown parameter": (mutated(setter("parameters", "colour", "red")), "parameters.colour"),
    "parameter of wrong type": (mutated(setter("parameters", "l1", "one")), "parameters.l1 must be a number"),
    "parameter true for a number": (mutated(setter("parameters", "vmax", True)), "parameters.vmax must be a number"),
    "negative length in window": (mutated(setter("parameters", "l2", -0.8)), "parameters.l2 must be greater than 0"),
    "unknown plot mode": (mutated(setter("parameters", "plot_mode", "PLOT_3D")), "parameters.plot_mode"),
    "retime not a flag": (mutated(setter("parameters", "retime", 1)), "parameters.retime must be true or false"),
    "missing run summary": (mutated(lambda d: d["runs"][0].pop("summary")), "runs[0].summary is missing"),
    "missing run input": (mutated(lambda d: d["runs"][1].pop("input")), "runs[1].input is missing"),
    "negative link length": (
        mutated(lambda d: d["runs"][0]["parameters"].update(l1=-1.0)),
        "runs[0].parameters.l1 must be greater than 0",
    ),
    "zero step": (mutated(lambda d: d["runs"][0]["parameters"].update(h=0)), "runs[0].parameters.h"),
    "unknown solver": (
        mutated(lambda d: d["runs"][0]["parameters"].update(solver="rk5")),
        "runs[0].parameters.solver must be one of",
    ),
    "huge number 1e400": (text_replaced('"vmax": 1.0', '"vmax": 1e400'), "must be a finite number"),
    "huge negative number": (text_replaced('"tmin": -0.1', '"tmin": -1e999'), "tmin must be a finite number"),
    "huge integer": (text_replaced('"vmax": 1.0', '"vmax": 1' + "0" * 400), "too large"),
    "integer beyond Python's digit limit": (text_replaced('"vmax": 1.0', '"vmax": 1' + "0" * 5000), "not a usable"),
    "NaN in samples": (
        mutated(lambda d: d["runs"][3]["input"]["x"].__setitem__(1, float("nan"))),
        "runs[3].input.x[1] must be a finite number",
    ),
    "NaN as a parameter": (
        mutated(lambda d: d["runs"][2]["parameters"].update(gain=float("nan"))),
        "runs[2].parameters.gain must be a finite number",
    ),
    "Infinity in times": (
        mutated(lambda d: d["runs"][2]["input"]["times"].__setitem__(3, float("inf"))),
        "runs[2].input.times[3] must be a finite number",
    ),
    "-Infinity in a summary": (
        mutated(lambda d: d["runs"][0]["summary"].update(max_error=float("-inf"))),
        "runs[0].summary.max_error must be a finite number",
    ),
    "arrays of unequal length": (
        mutated(lambda d: d["runs"][3]["input"]["y"].pop()),
        "runs[3].input must hold lists of the same length",
    ),
    "empty arrays": (mutated(lambda d: d["runs"][3]["input"].update(t=[], x=[], y=[])), "at least one sample"),
    "text in an array": (
        mutated(lambda d: d["runs"][1]["input"]["x"].__setitem__(0, "1.0")),
        "runs[1].input.x[0] must be a number",
    ),
    "null instead of an array": (
        mutated(lambda d: d["runs"][1]["input"].update(t=None)),
        "runs[1].input.t must be a list of numbers",
    ),
    "cursor times going back": (
        mutated(lambda d: d["runs"][3]["input"]["t"].__setitem__(2, 0.01)),
        "runs[3].input.t[2] must increase",
    ),
    "stroke times going back": (
        mutated(lambda d: d["runs"][2]["input"]["times"].__setitem__(1, -1.0)),
        "runs[2].input.times[1] must not decrease from one sample to the next: -1.0 follows 0.0",
    ),
    "unknown input kind": (mutated(lambda d: d["runs"][0]["input"].update(kind="spline")), "runs[0].input.kind"),
    "input that does not fit the mode": (
        mutated(lambda d: d["runs"][0].update(mode="ONLINE")),
        "runs[0].input of this ONLINE run must be cursor",
    ),
    "unknown mode": (mutated(lambda d: d["runs"][0].update(mode="OFFLINE_GUESSED")), "runs[0].mode"),
    "samples step differs from the run's": (mutated(lambda d: d["runs"][1]["input"].update(h=0.2)), "runs[1].input.h"),
    "unknown key in a run": (mutated(lambda d: d["runs"][0].update(colour="red")), "runs[0].colour is not a known"),
    "unknown status": (
        mutated(lambda d: d["runs"][0]["summary"].update(status="FINE")),
        "runs[0].summary.status must be one of",
    ),
    "negative sample count": (
        mutated(lambda d: d["runs"][0]["summary"].update(samples=-1)),
        "runs[0].summary.samples must not be negative",
    ),
    "stop point that is not a count": (
        mutated(lambda d: d["runs"][0].update(stopped_after="end")),
        "runs[0].stopped_after must be a whole number",
    ),
    "missing stop point": (mutated(lambda d: d["runs"][0].pop("stopped_after")), "runs[0].stopped_after is missing"),
    "fractional sample count": (
        mutated(lambda d: d["runs"][0]["summary"].update(samples=1.5)),
        "runs[0].summary.samples must be a whole number",
    ),
    "tmax before tmin": (
        mutated(lambda d: d["runs"][0]["input"].update(tmax=-1.0)),
        "runs[0].input.tmax must be greater than tmin",
    ),
    "absurdly long run": (mutated(lambda d: d["runs"][0]["input"].update(tmax=1e300)), "runs[0].input describes a run"),
    # Beyond the last sample too: that one alone may be the sample the cap refused, which ended the run.
    "absurdly long live run": (
        mutated(lambda d: d["runs"][3]["input"]["t"].__setitem__(slice(1, None), [1e200, 2e200])),
        "runs[3].input describes a run",
    ),
    "catch-up on an offline run": (
        mutated(lambda d: d["runs"][0].update(catch_up=True)),
        "runs[0].catch_up can be true for a live run only",
    ),
    "catch-up that is not a flag": (
        mutated(lambda d: d["runs"][3].update(catch_up="yes")),
        "runs[3].catch_up must be true or false",
    ),
    "stop point of a live run that did not catch up": (
        mutated(lambda d: d["runs"][3].update(stopped_after=2)),
        "runs[3].stopped_after must be null for a live run without catch_up",
    ),
    "deeply nested lists": ("[" * 200_000 + "]" * 200_000, "too deeply"),
}


@pytest.mark.parametrize("case", CORRUPT_FILES, ids=list(CORRUPT_FILES))
def test_corrupt_session_file_gives_file_format_error(tmp_path: Path, case: str) -> None:
    content, phrase = CORRUPT_FILES[case]
    path = tmp_path / "broken.json"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    with pytest.raises(FileFormatError) as caught:
        load_session(path)
    assert caught.value.code == "FILE_FORMAT_ERROR"
    assert str(path) in caught.value.message
    assert phrase in caught.value.message


def test_valid_document_used_by_the_corruptions_loads(tmp_path: Path) -> None:
    path = tmp_path / "fine.json"
    path.write_text(VALID_TEXT, encoding="utf-8")
    assert load_session(path) == valid_session()


def test_missing_file_is_a_file_error(tmp_path: Path) -> None:
    with pytest.raises(FileError, match="does not exist"):
        load_session(tmp_path / "nowhere.json")


def test_folder_instead_of_a_file_is_a_file_error(tmp_path: Path) -> None:
    with pytest.raises(FileError, match="folder"):
        load_session(tmp_path)


# --------------------------------------------------------------------------- atomic save
def test_failed_write_leaves_the_old_file_intact(tmp_path: Path, request: pytest.FixtureRequest) -> None:
    path = tmp_path / "session.json"
    save_session(path, valid_session())
    before = path.read_bytes()
    request.getfixturevalue("full_disk")
    with pytest.raises(FileError) as caught:
        save_session(path, Session())
    assert str(path) in caught.value.message and "No space left" in caught.value.message
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["session.json"]  # no temporary file left behind


def test_failed_rename_leaves_the_old_file_intact(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "session.json"
    save_session(path, valid_session())
    before = path.read_bytes()

    def refuse(source: str, target: str) -> None:
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(os, "replace", refuse)
    with pytest.raises(FileError, match="Nothing was overwritten"):
        save_session(path, Session())
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["session.json"]


def test_interrupted_save_removes_its_temporary_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "session.json"
    save_session(path, valid_session())
    before = path.read_bytes()

    def interrupt(descriptor: int) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "fsync", interrupt)
    with pytest.raises(KeyboardInterrupt):
        save_session(path, Session())
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["session.json"]


def test_save_into_a_missing_folder_is_a_file_error(tmp_path: Path) -> None:
    target = tmp_path / "no" / "such" / "session.json"
    with pytest.raises(FileError) as caught:
        save_session(target, Session())
    assert str(target) in caught.value.message


def test_save_keeps_the_permissions_of_the_file_it_replaces(tmp_path: Path) -> None:
    path = tmp_path / "session.json"
    save_session(path, Session())
    os.chmod(path, 0o640)
    save_session(path, valid_session())
    assert stat.S_IMODE(path.stat().st_mode) == 0o640


def test_save_refuses_something_that_is_not_a_session(tmp_path: Path) -> None:
    with pytest.raises(ArgError):
        save_session(tmp_path / "s.json", {"runs": []})  # type: ignore[arg-type]


# --------------------------------------------------------------------------- building records
@pytest.mark.parametrize(
    "build, phrase",
    [
        (lambda: RunRecord.given("t", "t", 0, 1, l1=-1.0, l2=L2, vmax=1.0, h=0.01), "l1 must be greater than 0"),
        (lambda: RunRecord.given("t", "t", 0, 1, l1=L1, l2=L2, vmax=float("nan"), h=0.01), "vmax must be a finite"),
        (lambda: RunRecord.given("t", "t", 1, 0, l1=L1, l2=L2, vmax=1.0, h=0.01), "tmax must be greater than tmin"),
        (lambda: RunRecord.given(None, "t", 0, 1, l1=L1, l2=L2, vmax=1.0, h=0.01), "x_expr must be text"),
        (lambda: RunRecord.live([[0.0, 1.0]], l1=L1, l2=L2, vmax=1.0, h=0.01), "three numbers"),
        (lambda: RunRecord.live([[0.0, 1.0, 0.0], [0.1, 1.0]], l1=L1, l2=L2, vmax=1.0, h=0.01), "three numbers"),
        (lambda: RunRecord.live([[0.0, 1.0, 0.0]], l1=L1, l2=L2, vmax=1.0, h=0.01, edge="bounce"), "edge"),
        (lambda: RunRecord.stroke([0.0, -0.1], [1, 1], [0, 0], l1=L1, l2=L2, vmax=1.0, h=0.01), "must not decrease"),
        (lambda: RunRecord.stroke([0.0, 0.1], [1, 1], [0], l1=L1, l2=L2, vmax=1.0, h=0.01), "same length"),
        (lambda: RunRecord.stroke("abc", [1], [0], l1=L1, l2=L2, vmax=1.0, h=0.01), "list of numbers"),
        (lambda: RunRecord.given_samples(np.array([[0.0]]), [1.0], [0.0], l1=L1, l2=L2, vmax=1.0, h=0.1), "shape"),
        (
            lambda: RunRecord("ONLINE", RunParameters(L1, L2, 1.0, 0.01), ExpressionInput("t", "t", 0, 1)),
            "must be cursor",
        ),
        (lambda: RunRecord("OFFLINE_GIVEN", {"l1": 1}, ExpressionInput("t", "t", 0, 1)), "RunParameters"),
        (lambda: Session(parameters={"bogus": 1}), "bogus"),
        (lambda: Session(parameters={"speed": 0}), "speed must be greater than 0"),
        (lambda: Session(parameters=[1, 2]), "mapping"),
        (lambda: Session(runs=("run",)), "runs[0]"),
        (lambda: Session(pending_strokes=([0.0],)), "pending_strokes[0]"),
        (lambda: Session(version=5), "version"),
    ],
)
def test_bad_values_given_by_the_app_are_arg_errors(build, phrase: str) -> None:
    with pytest.raises(ArgError) as caught:
        build()
    assert isinstance(caught.value, SimulationError) and caught.value.code == "ARG_ERROR"
    assert phrase in caught.value.message


def test_window_parameters_fill_in_defaults_and_stay_read_only() -> None:
    session = Session(parameters={"l1": 2, "speed": None})
    assert session.parameters["l1"] == 2.0 and isinstance(session.parameters["l1"], float)
    assert session.parameters["speed"] == math.inf and session.parameters["mode"] == "OFFLINE_GIVEN"
    with pytest.raises(TypeError):
        session.parameters["l1"] = 3.0  # type: ignore[index]


def test_record_arrays_are_read_only_copies() -> None:
    times = np.array([0.0, 0.1])
    record = RunRecord.stroke(times, [1.0, 1.1], [0.0, 0.0], l1=L1, l2=L2, vmax=2.0, h=0.01)
    times[0] = 5.0
    assert isinstance(record.input, Stroke) and record.input.times[0] == 0.0
    with pytest.raises(ValueError):
        record.input.times[0] = 1.0
