"""Fuzz `twolink simulate` and `twolink replay` in process: any argv gives an exit code and one-line messages."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given
from hypothesis import strategies as st

from app.headless.cli import main
from core import read_csv
from core.session import load_session
from tests.common import ROOT
from tests.fuzz.contract import assert_finite_run, outcome, refused
from tests.fuzz.mangling import as_json_bytes, mangled_csv, mangled_document, quick_to_replay
from tests.fuzz.strategies import expressions, fuzz_settings, good_x_expressions, good_y_expressions

REFERENCE_CSV = ROOT / "resources" / "examples" / "circle_reference.csv"
EXAMPLE_SESSION = ROOT / "resources" / "examples" / "example_session.json"
#: The exit codes the CLI documents for users: 0 ok, 2 usage, 3 simulation error. 4 is its "this is a bug" code.
USER_EXIT_CODES = (0, 2, 3)
FUZZ = fuzz_settings(25, suppress_health_check=[HealthCheck.function_scoped_fixture])
_names = itertools.count()

ODD_TEXT = (
    "nan",
    "inf",
    "-inf",
    "1e400",
    "-1e400",
    "1e-320",
    "5e-324",
    "1e300",
    "-1e300",
    "0",
    "-0",
    "-1",
    "",
    " ",
    "abc",
    "1,5",
    "0x10",
    "1_0",
    "\uff11",
    " 1 ",
    "\x00",
    "-",
    "--",
    "=",
    "--x",
    "-h",
    "rk4",
    "9" * 5000,
    "x" * 140_000,
)
number_text = st.one_of(st.floats(-2, 2).map(repr), st.sampled_from(ODD_TEXT), st.text(max_size=5))


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("cli")


def run_cli(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str, str]:
    """``main(argv)``, which must return a user exit code and never raise or print a traceback."""
    capsys.readouterr()
    code = outcome(main, argv)
    assert not refused(code), f"main raised {code}"
    out, err = capsys.readouterr()
    assert isinstance(code, int) and not isinstance(code, bool), code
    assert "Traceback" not in err and "Traceback" not in out
    assert "INTERNAL_ERROR" not in err, err[-400:]
    assert code in USER_EXIT_CODES, (code, err[-400:])
    return code, out, err


def _float(text: str) -> float:
    try:
        return float(text)
    except (ValueError, OverflowError):
        return math.nan


def _tamed(options: dict[str, str]) -> dict[str, str]:
    """A step that makes a long-but-allowed run (slow, valid) replaced by one giving about 100 samples."""
    tmin, tmax = _float(options.get("--tmin", "0")), _float(options.get("--tmax", "nan"))
    h = _float(options.get("--h", "0.001"))
    span = tmax - tmin
    if math.isfinite(span) and span > 0 and math.isfinite(h) and h > 0 and 5000 < span / h <= 2e7:
        options["--h"] = repr(span / 100)
    return options


@st.composite
def simulate_argv(draw: st.DrawFn, folder: Path) -> list[str]:
    tmin = draw(st.floats(-1, 1))
    valid = {
        "--x": st.one_of(good_x_expressions, expressions.filter(lambda e: isinstance(e, str))),
        "--y": st.one_of(good_y_expressions, expressions.filter(lambda e: isinstance(e, str))),
        "--tmin": st.just(repr(tmin)),
        "--tmax": st.just(repr(tmin + draw(st.floats(0.01, 1.0)))),
        "--h": st.sampled_from(["0.001", "0.01", "0.02"]),
        "--l1": st.just("1"),
        "--l2": st.just("0.8"),
        "--vmax": st.sampled_from(["100", "5", "0.5"]),
        "--gain": st.sampled_from(["10", "1"]),
        "--solver": st.sampled_from(["rk4", "euler"]),
        "--elbow": st.sampled_from(["up", "down"]),
        "--out": st.sampled_from(["out.csv", "runs.csv"]),
    }
    bad_text = {
        "--out": st.sampled_from(["", "\x00", "missing-folder/out.csv", ".", "a\x00b"]),
        "--solver": st.sampled_from(["RK4", "", "ode1"]),
        "--elbow": st.sampled_from(["UP", ""]),
    }
    present = draw(st.sets(st.sampled_from(sorted(valid)), min_size=0, max_size=len(valid)))
    present |= draw(st.sampled_from([{"--x", "--y", "--tmax"}, set(), {"--x", "--y", "--tmax", "--out"}]))
    corrupted = draw(st.sets(st.sampled_from(sorted(present)), max_size=2)) if present else set()
    options = {
        name: draw(bad_text.get(name, number_text) if name in corrupted else valid[name]) for name in sorted(present)
    }
    if draw(st.booleans()):
        options.pop("--x", None)
        options.pop("--y", None)
        options["--reference"] = draw(reference_paths(folder))
    options = _tamed(options)
    argv = ["simulate"]
    for name, value in options.items():
        argv += [f"{name}={value}"] if draw(st.booleans()) else [name, value]
    if draw(st.integers(0, 4)) == 0:
        argv.insert(draw(st.integers(0, len(argv))), draw(st.one_of(st.sampled_from(ODD_TEXT), st.text(max_size=4))))
    return argv


@st.composite
def reference_paths(draw: st.DrawFn, folder: Path) -> str:
    choice = draw(st.sampled_from(["example", "mangled", "mangled", "bad"]))
    if choice == "example":
        return str(REFERENCE_CSV)
    if choice == "bad":
        return draw(st.sampled_from(["", "missing.csv", "/", str(EXAMPLE_SESSION), "a\x00b", "/dev/null"]))
    path = folder / f"reference-{next(_names)}.csv"
    path.write_bytes(draw(mangled_csv(REFERENCE_CSV.read_bytes())))
    return str(path)


@FUZZ
@given(st.data())
def test_simulate(capsys: pytest.CaptureFixture[str], folder: Path, data: st.DataObject) -> None:
    argv = data.draw(simulate_argv(folder))
    code, out, err = run_cli(capsys, argv)
    if code == 0 and out.startswith("usage:"):
        # An odd argument was -h (or --help shortened): argparse printed the help and nothing ran.
        assert any(arg.startswith("-h") or (len(arg) > 3 and "--help".startswith(arg)) for arg in argv), argv
        return
    if code == 0:
        assert err == "" and "samples" in out
        out_path = next((arg.split("=", 1)[1] for arg in argv if arg.startswith("--out=")), None)
        if "--out" in argv:
            out_path = argv[argv.index("--out") + 1]
        if out_path:
            for run in read_csv(out_path):
                assert_finite_run(run, increasing=True)
    else:
        assert err.strip(), f"exit {code} without a message"


@st.composite
def session_path(draw: st.DrawFn, folder: Path) -> str:
    choice = draw(st.sampled_from(["example", "mangled", "mangled", "mangled", "bytes", "bad"]))
    if choice == "example":
        return str(EXAMPLE_SESSION)
    if choice == "bad":
        return draw(st.sampled_from(["", "missing.json", "/", str(REFERENCE_CSV), "a\x00b", "/dev/null"]))
    if choice == "bytes":
        data = draw(mangled_csv(EXAMPLE_SESSION.read_bytes()))
    else:
        document = draw(mangled_document(json.loads(EXAMPLE_SESSION.read_bytes())))
        data = as_json_bytes(document, bom=draw(st.booleans()))
    path = folder / f"session-{next(_names)}.json"
    path.write_bytes(data)
    return str(path)


def _quick(path: str) -> bool:
    """False for a session whose replay would be long but allowed (valid and slow: not run here)."""
    session = outcome(load_session, path)
    return refused(session) or all(quick_to_replay(record) for record in session.runs)


@FUZZ
@given(st.data())
def test_replay(capsys: pytest.CaptureFixture[str], folder: Path, data: st.DataObject) -> None:
    path = data.draw(session_path(folder))
    if not _quick(path):
        return
    argv: list[Any] = ["replay", path]
    out_path = data.draw(st.sampled_from([None, "replayed.csv", "missing-folder/x.csv", ""]))
    if out_path is not None:
        argv += ["--out", out_path]
    code, out, err = run_cli(capsys, argv)
    if code == 0 and out_path:
        for run in read_csv(out_path):
            assert_finite_run(run, increasing=True)
    if code != 0:
        assert err.strip(), f"exit {code} without a message"


@FUZZ
@given(
    st.lists(
        st.one_of(st.sampled_from(["simulate", "replay", "--out", "--x", "--h", *ODD_TEXT]), st.text(max_size=6)),
        max_size=6,
    )
)
def test_any_argv(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    run_cli(capsys, argv)
