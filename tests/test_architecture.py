"""The rules of the house, checked: layers and who may import whom, no import cycles, no Qt where none may be, sizes."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from tests.import_graph import ROOT, cycles, external_imports, import_graph, modules, parsed

QT = {"PySide6", "shiboken6", "pyqtgraph"}
# Modules of the app that must work without Qt: the window model and what it stands on, the command line, and the
# original's API when it runs headless (app.api reaches the window only from inside start_simulation).
QT_FREE_APP = (
    "app.animation.gif",
    "app.animation.settings",
    "app.cli",
    "app.description",
    "app.interrupt",
    "app.jobs",
    "app.parameters",
    "app.start_choice",
    "app.stroke_check",
    "app.system_check",
    "app.model",
    "app.model.batch",
    "app.model.edits",
    "app.model.events",
    "app.model.help_text",
    "app.model.runs",
    "app.model.session_mapping",
    "app.model.strokes",
    "app.model.texts",
    "app.model.ui_state",
    "app.model.window",
)
MAIN_WINDOW_LINES = 450
CLASS_LINES = 400
# A module of core holds one idea: past this many lines it is two (issue 18).
CORE_MODULE_LINES = 700
APP_FUNCTION_LINES = 60


def qt_free_modules() -> list[str]:
    """Every module of core, and the Qt-free modules of the app."""
    # Every module of app.model, listed or not: the window model is Qt-free by definition.
    model = {name for name in modules() if name.startswith("app.model.")} - set(QT_FREE_APP)
    return sorted(name for name in modules() if name == "core" or name.startswith("core.")) + [
        *QT_FREE_APP,
        *sorted(model),
    ]


def reachable_from(name: str, graph: dict[str, set[str]]) -> set[str]:
    """``name`` and every project module it imports, directly or not."""
    seen, todo = set(), [name]
    while todo:
        current = todo.pop()
        if current not in seen:
            seen.add(current)
            todo.extend(graph[current])
    return seen


def test_the_qt_free_app_modules_exist() -> None:
    assert set(QT_FREE_APP) <= set(modules())


def test_there_are_no_import_cycles() -> None:
    assert cycles(import_graph()) == []


def test_the_import_graph_finds_a_cycle_when_there_is_one() -> None:
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_core_never_imports_the_app() -> None:
    graph = import_graph()
    offenders = {
        name: sorted(graph[name])
        for name in graph
        if name.startswith("core") and any(other.startswith("app") for other in graph[name])
    }
    assert offenders == {}


@pytest.mark.parametrize("name", qt_free_modules())
def test_a_qt_free_module_imports_no_qt_even_indirectly(name: str) -> None:
    graph = import_graph()
    reached = reachable_from(name, graph)
    assert {module for module in reached if QT & external_imports(module)} == set()


def test_no_core_module_imports_qt_or_the_app() -> None:
    offenders = []
    for path in sorted((ROOT / "core").glob("*.py")):
        tree = parsed(path)
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            else:
                continue
            for name in names:
                if name.split(".")[0] in (*QT, "app"):
                    offenders.append(f"{path.name}: {name}")
    assert offenders == []


PROBE = """
import importlib, sys
for name in {modules!r}:
    importlib.import_module(name)
from app.cli import main
main(["simulate", "--x", "1 + 0*t", "--y", "0.1*t", "--tmax", "0.1", "--h", "0.01"])
import numpy as np
from app.api import prepare_simulation, start_simulation
t = np.arange(11) * 0.01
start_simulation(prepare_simulation("OFFLINE_GIVEN", "NO_PLOT", 1, 1, 0.8, 0.01, 0.0, 0.1, 0.6 + 0 * t, 0.1 * t))
from app.model import WindowModel
model = WindowModel()
model.run()
loaded = sorted(name for name in sys.modules if name.split(".")[0] in {forbidden!r})
print("LOADED:" + ",".join(loaded))
"""


def test_importing_and_using_the_qt_free_modules_loads_no_qt() -> None:
    script = PROBE.format(modules=qt_free_modules() + ["app.api"], forbidden=QT)
    done = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "LOADED:"


def _definitions(path_glob: str) -> list[tuple[str, ast.AST]]:
    found = []
    for path in sorted(ROOT.glob(path_glob)):
        tree = parsed(path)
        found += [
            (f"{path.relative_to(ROOT)}:{node.name}", node)
            for node in ast.walk(tree)
            if isinstance(node, (ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
        ]
    return found


def _length(node: ast.AST) -> int:
    return int(node.end_lineno) - int(node.lineno) + 1  # type: ignore[attr-defined]


def test_the_main_window_is_wiring_not_a_second_model() -> None:
    lines = (ROOT / "app" / "main_window.py").read_text(encoding="utf-8").count("\n")
    assert lines <= MAIN_WINDOW_LINES


def test_no_class_is_over_400_lines() -> None:
    long = {
        name: _length(node)
        for glob in ("app/**/*.py", "core/*.py")
        for name, node in _definitions(glob)
        if isinstance(node, ast.ClassDef) and _length(node) > CLASS_LINES
    }
    assert long == {}


def test_no_module_of_core_is_over_700_lines() -> None:
    long = {
        str(path.relative_to(ROOT)): lines
        for path in sorted((ROOT / "core").glob("*.py"))
        if (lines := path.read_text(encoding="utf-8").count("\n")) > CORE_MODULE_LINES
    }
    assert long == {}


# Functions of core past the mark, to split: none is left, and the list stays empty (never grow it).
CORE_FUNCTIONS_TO_SPLIT: set[str] = set()


def _code_lines(path: Path, node: ast.AST) -> int:
    """A definition's lines of code: its docstring, comments and blank lines not counted (no comment is cut to fit)."""
    source = path.read_text(encoding="utf-8").splitlines()
    lines = set(range(node.lineno, node.end_lineno + 1))  # type: ignore[attr-defined]
    body = getattr(node, "body", [])
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
        lines -= set(range(body[0].lineno, body[0].end_lineno + 1))  # type: ignore[operator]
    return sum(1 for line in lines if source[line - 1].strip() and not source[line - 1].strip().startswith("#"))


def test_no_function_of_core_is_over_60_lines_of_code() -> None:
    long = {
        name: _code_lines(ROOT / name.split(":")[0], node)
        for name, node in _definitions("core/*.py")
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
        and _code_lines(ROOT / name.split(":")[0], node) > APP_FUNCTION_LINES
    }
    assert set(long) == CORE_FUNCTIONS_TO_SPLIT, long


def test_no_function_of_the_app_is_over_60_lines() -> None:
    long = {
        name: _length(node)
        for name, node in _definitions("app/**/*.py")
        if not isinstance(node, ast.ClassDef) and _length(node) > APP_FUNCTION_LINES
    }
    assert long == {}
