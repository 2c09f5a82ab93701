"""Fuzz core.session with mangled session files and documents, hostile arguments, and replays of what still loads."""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from core import Arm
from core.session import (
    RunRecord,
    Session,
    load_session,
    replay_run,
    save_session,
    session_from_document,
    session_from_json,
)
from tests.common import ROOT
from tests.fuzz.contract import assert_finite_run, assert_left_intact, folder_state, outcome, refused
from tests.fuzz.mangling import as_json_bytes, mangled_csv, mangled_document, quick_to_replay
from tests.fuzz.strategies import (
    arguments,
    bad_paths,
    bad_values,
    bad_write_paths,
    edges,
    elbows,
    fuzz_settings,
    gains,
    paths,
    solvers,
    speeds,
    steps,
    tame,
)

EXAMPLE_SESSION = ROOT / "resources" / "examples" / "example_session.json"
EXAMPLE_BYTES = EXAMPLE_SESSION.read_bytes()
EXAMPLE_DOCUMENT: dict[str, Any] = json.loads(EXAMPLE_BYTES)
FUZZ = fuzz_settings(35)
EXAMPLE = load_session(EXAMPLE_SESSION)
_names = itertools.count()


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("mangled-sessions")


def check_replay(record: RunRecord) -> None:
    """Replay ``record`` if it is quick to: it returns a finite run, with its error as status (replay_run never raises)."""
    if not quick_to_replay(record):
        return
    run = outcome(replay_run, record)
    assert not refused(run), f"replay_run raised {run}"
    assert_finite_run(run, increasing=True)
    if record.stopped_after is not None and run.status == "stopped":
        assert len(run) <= record.stopped_after


def test_the_example_loads_and_replays() -> None:
    session = load_session(EXAMPLE_SESSION)
    assert len(session.runs) == 5
    for record in session.runs:
        assert record.summary is not None and record.summary.matches(replay_run(record))


@FUZZ
@given(mangled_document(EXAMPLE_DOCUMENT), st.data())
def test_mangled_session_document(document: Any, data: st.DataObject) -> None:
    session = outcome(session_from_document, document)
    if refused(session):
        return
    assert isinstance(session, Session)
    if session.runs:
        check_replay(data.draw(st.sampled_from(session.runs)))


@FUZZ
@given(
    st.one_of(
        st.tuples(mangled_document(EXAMPLE_DOCUMENT), st.booleans(), st.booleans()).map(
            lambda case: as_json_bytes(case[0], bom=case[1], nul=case[2])
        ),
        mangled_csv(EXAMPLE_BYTES),
    ),
    st.data(),
)
def test_mangled_session_file(folder: Path, data_bytes: bytes, data: st.DataObject) -> None:
    path = folder / f"session-{next(_names)}.json"
    path.write_bytes(data_bytes)
    session = outcome(load_session, path)
    if refused(session):
        assert session.code == "FILE_FORMAT_ERROR", session.error
        return
    assert isinstance(session, Session)
    if session.runs:
        check_replay(data.draw(st.sampled_from(session.runs)))
    # What loads saves, and reads back equal.
    again = folder / f"saved-{next(_names)}.json"
    saved = outcome(save_session, again, session)
    assert not refused(saved), saved
    assert load_session(saved) == session


@FUZZ
@given(st.one_of(bad_values, st.text(max_size=20), st.just(EXAMPLE_BYTES), st.just(EXAMPLE_BYTES.decode()[:-40])))
def test_session_from_json_values(text: Any) -> None:
    session = outcome(session_from_json, text, "fuzz.json")
    if refused(session):
        # Text that is no session is the file's fault; anything but text is the caller's.
        assert session.code == ("FILE_FORMAT_ERROR" if isinstance(text, str) else "ARG_ERROR"), session.error
    else:
        assert isinstance(session, Session)


@FUZZ
@given(bad_paths)
def test_load_session_paths(path: Any) -> None:
    session = outcome(load_session, path)
    if not refused(session):
        assert isinstance(path, str) and Path(path).is_file()  # only a session an example saved in the scratch folder


@FUZZ
@given(st.one_of(bad_write_paths, st.just("saved.json")), st.one_of(st.just(None), bad_values, st.just("session")))
def test_save_session_arguments(path: Any, session: Any) -> None:
    good = EXAMPLE
    for value in (session, good):
        before = folder_state(Path.cwd())
        saved = outcome(save_session, path, value)
        if refused(saved):
            assert_left_intact(before, Path.cwd())
        else:
            assert value is good and load_session(saved) == good


@FUZZ
@given(bad_values)
def test_replay_run_arguments(record: Any) -> None:
    run = outcome(replay_run, record)
    assert refused(run) and run.code == "ARG_ERROR"


@st.composite
def record_builders(draw: st.DrawFn) -> tuple[Any, dict[str, Any]]:
    """One of RunRecord's builders and its keyword arguments, a few of them hostile."""
    xs, ys = draw(paths(Arm(1.0, 0.8), min_size=2, max_size=15))
    h = draw(steps)
    stamps = [k * 0.01 for k in range(len(xs))]
    common = {"l1": st.just(1.0), "l2": st.just(0.8), "vmax": speeds, "h": st.just(h), "gain": gains}
    common |= {"solver": solvers, "elbow": elbows}
    kind = draw(st.sampled_from(["given", "given_samples", "stroke", "live"]))
    if kind == "given":
        valid = {"x_expr": st.just("0.6*cos(t)"), "y_expr": st.just("0.6*sin(t)"), "tmin": st.just(0.0)}
        valid["tmax"] = st.just(draw(st.floats(0.05, 0.5)))
    elif kind == "given_samples":
        valid = {"t": st.just([k * h for k in range(len(xs))]), "x": st.just(xs), "y": st.just(ys)}
        valid["name"] = st.just("ref.csv")
    elif kind == "stroke":
        valid = {"times": st.just(stamps), "xs": st.just(xs), "ys": st.just(ys)}
        valid["retime_vmax"] = st.one_of(st.none(), speeds)
    else:
        valid = {"cursor_samples": st.just([list(row) for row in zip(stamps, xs, ys, strict=True)]), "edge": edges}
    args = draw(arguments(valid | common, max_bad=2))
    args["h"] = tame(args["h"])
    if "retime_vmax" in args:
        args["retime_vmax"] = tame(args["retime_vmax"], low=0.1)
    builder = getattr(RunRecord, kind)
    positional = [args.pop(name) for name in ("x_expr", "y_expr", "tmin", "tmax") if kind == "given"]
    positional += [args.pop(name) for name in ("t", "x", "y") if kind == "given_samples"]
    positional += [args.pop(name) for name in ("times", "xs", "ys") if kind == "stroke"]
    positional += [args.pop("cursor_samples")] if kind == "live" else []
    return (lambda: builder(*positional, **args)), args


@FUZZ
@given(record_builders())
def test_run_record_builders_replay_and_save(folder: Path, case: tuple[Any, dict[str, Any]]) -> None:
    build, _ = case
    record = outcome(build)
    if refused(record):
        return
    assert isinstance(record, RunRecord)
    check_replay(record)
    if quick_to_replay(record):
        record = record.with_summary(replay_run(record))
    session = outcome(Session, runs=(record,))
    assert not refused(session), session
    saved = outcome(save_session, folder / f"built-{next(_names)}.json", session)
    assert not refused(saved), saved
    assert load_session(saved) == session
