"""Studies in session files: they round-trip, bad study documents name their field, versions, and replays check."""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from core import FileFormatError, StartPose
from core.session import (
    FORMAT_VERSION,
    STUDIES_VERSION,
    RunRecord,
    Session,
    load_session,
    save_session,
    session_document,
    session_from_json,
    session_to_json,
)
from core.study import Study, StudyRecord, StudyRun, replay_study
from core.summary import RunSummary
from core.vocabulary import RunStatus


def base(**changes: Any) -> RunRecord:
    settings: dict[str, Any] = dict(l1=1.0, l2=0.8, vmax=1.0, h=0.005, gain=10.0, solver="euler")
    settings.update(changes)
    return RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.5, **settings)


def studied(study: Study, runs: int | None = None) -> StudyRecord:
    run = StudyRun(study, runs)
    while not run.done:
        run.step(4)
    return run.record()


def session_with_studies() -> Session:
    # Gains up to 1000 with h = 5 ms: the last runs are unstable (NaN settling times, short runs).
    gains = studied(Study(base(start=StartPose(offset=(0.03, 0.0))), "gain", (1.0, 10.0, 100.0, 1000.0)))
    offsets = studied(Study(base(retime_vmax=1.0), "dy0", (0.0, 0.02, 0.04)), runs=2)  # as a cancelled study
    return Session(runs=(base(),), studies=(gains, offsets))


def test_a_session_with_studies_round_trips(tmp_path: Path) -> None:
    session = session_with_studies()
    gains = session.studies[0]
    assert any(math.isnan(line.settling_time) for line in gains.summaries)  # NaN is written as null
    assert gains.summaries[-1].status is RunStatus.UNSTABLE_INTEGRATION_ERROR
    path = save_session(tmp_path / "studies.json", session)
    document = json.loads(path.read_text(encoding="utf-8"))
    assert document["version"] == STUDIES_VERSION == 4
    assert None in document["studies"][0]["summaries"]["settling_time"]
    assert document["studies"][1]["summaries"]["status"] == ["ok", "ok"]
    again = load_session(path)
    assert again == replace(session, version=STUDIES_VERSION)
    assert [len(record.summaries) for record in again.studies] == [4, 2]
    assert not again.studies[1].complete and again.studies[0].complete
    assert again.studies[1].study.record(1).parameters.start == StartPose(offset=(0.0, 0.02))


def test_infinite_summary_values_round_trip() -> None:
    line = RunSummary(RunStatus.OK, 3, 1.0, math.inf, math.inf, math.nan)
    session = Session(studies=(StudyRecord(Study(base(), "gain", (1.0,)), (line,)),))
    again = session_from_json(session_to_json(session))
    assert again.studies[0].summaries[0].max_error == math.inf and again.studies == session.studies


def test_sessions_without_studies_stay_at_version_2(tmp_path: Path) -> None:
    plain = Session(runs=(base(),))
    assert session_document(plain)["version"] == FORMAT_VERSION == 2
    assert "studies" not in session_document(plain)
    reopened = load_session(save_session(tmp_path / "plain.json", plain))
    assert reopened.studies == () and reopened.version == 2


def test_an_old_file_with_studies_or_a_newer_version_is_refused() -> None:
    document = session_document(session_with_studies())
    document["version"] = 2
    with pytest.raises(
        FileFormatError, match=r"studies appear in version 3 files and later only, but this file says version 2"
    ):
        session_from_json(json.dumps(document), "old.json")
    document["version"] = 5
    with pytest.raises(FileFormatError, match=r"version is 5: the file was written by a newer twolink; .* up to 4"):
        session_from_json(json.dumps(document), "new.json")


def _edit(change: Callable[[dict[str, Any]], object]) -> str:
    document = session_document(session_with_studies())
    change(document["studies"][0])
    return json.dumps(document)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda study: study.pop("values"), "studies[0].values is missing"),
        (lambda study: study.update(extra=1), "studies[0].extra is not a known field"),
        (lambda study: study.update(parameter="solver"), "studies[0].parameter must be one of gain, vmax"),
        (lambda study: study.update(values="1,2"), "studies[0].values must be a list"),
        (lambda study: study["values"].__setitem__(2, -5), "studies[0].values[2] (-5.0) is not a valid gain"),
        (lambda study: study["values"].__setitem__(1, None), "studies[0].values[1] must be a number"),
        (lambda study: study["values"].__setitem__(1, 10**400), "studies[0].values[1] is too large to be a number"),
        (lambda study: study.update(values=[]), "studies[0].values must hold 1 to 10,000 numbers"),
        (lambda study: study["base"].update(mode="ONLINE"), "studies[0].base.input of this ONLINE run must be"),
        (lambda study: study["base"]["parameters"].update(l1=-1), "studies[0].base.parameters.l1"),
        (lambda study: study["summaries"].pop("rms_error"), "studies[0].summaries.rms_error is missing"),
        (lambda study: study["summaries"]["status"].__setitem__(1, "fine"), "studies[0].summaries.status[1]"),
        (lambda study: study["summaries"]["samples"].__setitem__(0, -1), "studies[0].summaries.samples[0] must not"),
        (lambda study: study["summaries"]["max_error"].__setitem__(0, "big"), "studies[0].summaries.max_error[0]"),
        (lambda study: study["summaries"]["stop_time"].pop(), "studies[0].summaries.stop_time holds 3 values, but"),
        (
            lambda study: [study["summaries"][key].append(study["summaries"][key][0]) for key in study["summaries"]],
            "studies[0].summaries holds 5 runs, more than the study's 4 values",
        ),
    ],
)
def test_corrupt_study_documents_name_the_field(change: Callable[[dict[str, Any]], object], field: str) -> None:
    with pytest.raises(FileFormatError) as caught:
        session_from_json(_edit(change), "bad.json")
    assert caught.value.code == "FILE_FORMAT_ERROR"
    assert "'bad.json' is not a valid session file: " + field in caught.value.message


def test_studies_must_be_a_list_of_study_records() -> None:
    document = session_document(session_with_studies())
    document["studies"] = {"parameter": "gain"}
    with pytest.raises(FileFormatError, match="studies must be a list"):
        session_from_json(json.dumps(document))
    with pytest.raises(FileFormatError, match=r"studies\[0\] must be an object"):
        session_from_json(json.dumps({**document, "studies": [3]}))


def test_a_replay_reproduces_the_summaries_and_spots_a_change() -> None:
    session = session_from_json(session_to_json(session_with_studies()))
    for recorded in session.studies:
        replayed, differing = replay_study(recorded)
        assert differing == [] and replayed == recorded
    gains = session.studies[0]
    changed_line = replace(gains.summaries[2], max_error=gains.summaries[2].max_error * (1 + 1e-15))
    changed = StudyRecord(gains.study, (*gains.summaries[:2], changed_line, gains.summaries[3]))
    assert changed != gains
    assert replay_study(changed)[1] == [2]


def version_3_document() -> dict[str, Any]:
    """A session with studies as twolink wrote it before version 4: no final_error or max_joint_rate columns."""
    document = session_document(session_with_studies())
    document["version"] = 3
    for study in document["studies"]:
        for name in ("final_error", "max_joint_rate"):
            del study["summaries"][name]
    return document


def test_a_version_3_file_opens_and_a_replay_adds_the_figures() -> None:
    session = session_from_json(json.dumps(version_3_document()), "old.json")
    assert session.version == 3
    gains = session.studies[0]
    assert all(line.final_error is None and line.max_joint_rate is None for line in gains.summaries)
    replayed, differing = replay_study(gains)
    assert differing == []  # the figures it holds are reproduced; the missing ones are not compared
    assert all(line.final_error is not None for line in replayed.summaries)
    # Saved again it is a version 4 file; a study still lacking them is written without their columns.
    document = session_document(session)
    assert document["version"] == 4 and "final_error" not in document["studies"][0]["summaries"]
    assert "final_error" in session_document(replace(session, studies=(replayed,)))["studies"][0]["summaries"]


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda study: study.update(tolerance=0.001), "studies[0].tolerance is not a known field"),
        (lambda study: study["summaries"].update(final_error=[]), "studies[0].summaries.final_error is not a known"),
    ],
)
def test_a_version_3_file_holds_none_of_version_4s_fields(
    change: Callable[[dict[str, Any]], object], field: str
) -> None:
    document = version_3_document()
    change(document["studies"][0])
    with pytest.raises(FileFormatError, match=re.escape(field)):
        session_from_json(json.dumps(document), "old.json")


def test_a_grid_study_with_a_tolerance_round_trips_and_replays(tmp_path: Path) -> None:
    grid = Study(base(), "gain", (10.0, 500.0, 300.0), 1e-4, "h", (0.002, 0.005))
    record = studied(grid, runs=5)  # cancelled before its last cell
    path = save_session(tmp_path / "grid.json", Session(studies=(record,)))
    document = json.loads(path.read_text(encoding="utf-8"))["studies"][0]
    assert document["second_parameter"] == "h" and document["second_values"] == [0.002, 0.005]
    assert document["tolerance"] == 1e-4 and len(document["summaries"]["max_joint_rate"]) == 5
    again = load_session(path).studies[0]
    assert again == record and again.study.is_grid and again.study.tolerance == 1e-4
    assert replay_study(again) == (record, [])
    statuses = [str(line.status) for line in again.summaries]
    assert statuses == ["ok", "ok", "ok", "UNSTABLE_INTEGRATION_ERROR", "ok"]  # K h = 2.5 at (500, 0.005)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda study: study.update(tolerance="small"), "studies[0].tolerance must be a number"),
        (lambda study: study.update(tolerance=-1), "studies[0].tolerance is not a settling tolerance"),
        (lambda study: study.update(second_values=[0.01]), "studies[0].second_values are given without"),
        (lambda study: study.update(second_parameter="h"), "studies[0].second_values must hold 1 to 10,000"),
        (lambda study: study.update(second_parameter="elbow", second_values=[1]), "studies[0].second_parameter must"),
    ],
)
def test_corrupt_version_4_study_fields_are_named(change: Callable[[dict[str, Any]], object], field: str) -> None:
    with pytest.raises(FileFormatError, match=re.escape(field)):
        session_from_json(_edit(change), "bad.json")
