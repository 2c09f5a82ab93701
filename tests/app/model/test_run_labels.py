"""Compared runs labelled by what differs among them: the run's number and each differing parameter with its unit."""

from __future__ import annotations

from dataclasses import replace

import pytest

import core
from app.model.run_labels import comparison_labels, run_labels, start_label
from app.model.runs import RunList
from core.session import RunParameters, RunRecord, replay_run
from core.start import StartPose
from core.vocabulary import EdgePolicy, Elbow, Solver

BASE = RunParameters(l1=1.0, l2=0.8, vmax=1.0, h=0.001)


def labels(*parameters: RunParameters | None, first: int = 3) -> list[str]:
    return comparison_labels([(number, p) for number, p in enumerate(parameters, start=first)])


def test_runs_at_three_gains_are_labelled_by_gain_and_unit():
    assert labels(*(replace(BASE, gain=gain) for gain in (3.0, 10.0, 30.0))) == [
        "run 3 · K = 3 1/s",
        "run 4 · K = 10 1/s",
        "run 5 · K = 30 1/s",
    ]


def test_a_run_alone_or_runs_that_agree_have_numbers_only():
    assert labels(BASE) == ["run 3"]
    assert labels(replace(BASE, start=StartPose(offset=(0.1, 0.0)))) == ["run 3"]
    assert labels(BASE, replace(BASE), BASE) == ["run 3", "run 4", "run 5"]
    assert comparison_labels([]) == []


@pytest.mark.parametrize(
    ("laws", "expected"),
    [
        (("resolved-rate", "dls:0.05"), ["run 1 · resolved rate", "run 2 · DLS λ = 0.05 m"]),
        (("dls:0.05", "dls:0.1"), ["run 1 · DLS λ = 0.05 m", "run 2 · DLS λ = 0.1 m"]),
        (("transpose:20", "resolved-rate"), ["run 1 · transpose α = 20", "run 2 · resolved rate"]),
    ],
)
def test_runs_of_other_laws_are_labelled_by_law_and_parameter(laws, expected):
    runs = RunList()
    for law in laws:
        record = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.05, l1=1.0, l2=0.8, vmax=1.0, h=0.01, law=law)
        runs.add(replay_run(record), record)
    assert run_labels(list(runs)) == {1: expected[0], 2: expected[1]}
    # A run read from a results CSV says nothing of its law.
    runs.add(core.simulate(core.Arm(1.0, 0.8), core.Reference.from_expression("0.6", "0", 0.0, 0.01, 0.01), vmax=1.0))
    assert run_labels(list(runs))[3] == "run 3 · parameters unknown"


def test_every_differing_parameter_is_named_with_its_unit():
    other = RunParameters.of(
        l1=1.2, l2=0.7, vmax=0.5, h=0.01, gain=25, solver=Solver.EULER, elbow=Elbow.DOWN, edge=EdgePolicy.FOLLOW,
        retime_vmax=0.5, start=StartPose(q=(0.9, -1.6)), law="dls:0.05",
    )  # fmt: skip
    assert labels(BASE, other) == [
        "run 3 · resolved rate · RK4 · K = 10 1/s · h = 0.001 s · vmax = 1 m/s · l1 = 1 m · l2 = 0.8 m"
        " · start on path · elbow up · stops at the edge · not retimed",
        "run 4 · DLS λ = 0.05 m · Euler · K = 25 1/s · h = 0.01 s · vmax = 0.5 m/s · l1 = 1.2 m · l2 = 0.7 m"
        " · start q (0.9, -1.6) rad · elbow down · follows the edge · retimed to vmax",
    ]
    # Only what differs: the same two with the same law, gain and arm.
    assert labels(replace(BASE, h=0.01), replace(BASE, vmax=2.0)) == [
        "run 3 · h = 0.01 s · vmax = 1 m/s",
        "run 4 · h = 0.001 s · vmax = 2 m/s",
    ]


def test_starts_and_retiming_are_told_with_their_units():
    assert start_label(None) == "start on path"
    assert start_label(StartPose(offset=(0.05, -0.02))) == "start offset (0.05, -0.02) m"
    assert labels(replace(BASE, retime_vmax=0.3), replace(BASE, retime_vmax=None)) == [
        "run 3 · retimed to 0.3 m/s",
        "run 4 · not retimed",
    ]


def test_close_values_get_the_digits_that_tell_them_apart():
    assert labels(replace(BASE, gain=10.0), replace(BASE, gain=10.0000001), replace(BASE, gain=20.0)) == [
        "run 3 · K = 10 1/s",
        "run 4 · K = 10.0000001 1/s",
        "run 5 · K = 20 1/s",
    ]
    assert labels(replace(BASE, h=0.1), replace(BASE, h=0.1 + 2**-55)) == [
        "run 3 · h = 0.10000000000000001 s",
        "run 4 · h = 0.10000000000000003 s",
    ]


def test_a_run_without_parameters_says_so():
    assert labels(replace(BASE, gain=3.0), None, replace(BASE, gain=30.0)) == [
        "run 3 · K = 3 1/s",
        "run 4 · parameters unknown",
        "run 5 · K = 30 1/s",
    ]
    assert labels(None) == ["run 3"]
    assert labels(None, None) == ["run 3", "run 4"]
    assert labels(BASE, None) == ["run 3", "run 4 · parameters unknown"]
