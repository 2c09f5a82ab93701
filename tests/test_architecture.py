"""The rules of the house, checked: layers and who may import whom, no import cycles, no Qt where none may be, sizes,
and no module of core reaching into another's private state."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from tests.import_graph import (
    LAZY_EDGES,
    ROOT,
    cycles,
    external_imports,
    folder_graph,
    folder_of,
    import_graph,
    modules,
    parsed,
)

QT = {"PySide6", "shiboken6", "pyqtgraph"}
# The folders that must work without Qt: core, the window model with the helpers it uses, and what runs headless (the
# original's API, the command line). A module is Qt-free by where it lives, never by a list of names.
QT_FREE_FOLDERS = ("core", "app.model", "app.headless")
# The folders of app, the architecture (docs/ARCHITECTURE.md); only the entry points live beside them.
APP_FOLDERS = {"canvas", "files", "headless", "model", "panel", "plots", "services", "study", "window"}
APP_ENTRY_POINTS = {"__init__.py", "__main__.py", "api.py"}
MAIN_WINDOW_LINES = 450
CLASS_LINES = 400
# A module of core holds one idea: past this many lines it is two (issue 18).
CORE_MODULE_LINES = 700
APP_FUNCTION_LINES = 60
# A test's name says the behaviour it checks in plain words, short enough to read in a report (issue 18).
TEST_NAME_CHARACTERS = 60


def qt_free_modules() -> list[str]:
    """Every module of the Qt-free folders, and the entry points that stay Qt-free (``app``, ``app.api``)."""
    return sorted(name for name in modules() if folder_of(name) in QT_FREE_FOLDERS) + ["app", "app.api"]


def reachable_from(name: str, graph: dict[str, set[str]]) -> set[str]:
    """``name`` and every project module it imports, directly or not, leaving out the documented lazy imports."""
    seen, todo = set(), [name]
    while todo:
        current = todo.pop()
        if current not in seen:
            seen.add(current)
            todo.extend(other for other in graph[current] if (current, other) not in LAZY_EDGES)
    return seen


def test_every_module_of_the_app_lives_in_a_folder() -> None:
    loose = {path.name for path in (ROOT / "app").glob("*.py")} - APP_ENTRY_POINTS
    folders = {path.name for path in (ROOT / "app").iterdir() if (path / "__init__.py").exists()}
    assert (loose, folders) == (set(), APP_FOLDERS)


def test_the_folders_import_each_other_without_a_cycle() -> None:
    assert cycles(folder_graph(import_graph(), lazy=False)) == []


def test_the_lazy_imports_are_made_inside_a_function() -> None:
    for importer, imported in LAZY_EDGES:
        tree = parsed(modules()[importer])
        top_level = {
            alias.name if isinstance(node, ast.Import) else node.module
            for node in tree.body
            if isinstance(node, (ast.Import, ast.ImportFrom))
            for alias in node.names
        }
        assert imported not in top_level and imported in import_graph()[importer]


def test_the_qt_free_folders_exist() -> None:
    assert {folder_of(name) for name in modules()} >= set(QT_FREE_FOLDERS)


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


def _is_private(name: str) -> bool:
    """``_name`` or ``__name``, not a dunder such as ``__init__``."""
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _on_self(node: ast.Attribute) -> bool:
    return isinstance(node.value, ast.Name) and node.value.id in {"self", "cls"}


def _owned(scope: ast.Module | ast.ClassDef) -> set[str]:
    """The private names ``scope`` defines or assigns in its body; for a class, also those its methods set on self or cls."""
    names = set()
    for statement in scope.body:
        if isinstance(statement, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(statement.name)
        elif isinstance(statement, (ast.Assign, ast.AnnAssign)):
            targets = statement.targets if isinstance(statement, ast.Assign) else [statement.target]
            names |= {node.id for target in targets for node in ast.walk(target) if isinstance(node, ast.Name)}
    if isinstance(scope, ast.ClassDef):
        stored = [
            node for node in ast.walk(scope) if isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store)
        ]
        names |= {node.attr for node in stored if _on_self(node)}
    return {name for name in names if _is_private(name)}


def _classes(tree: ast.AST) -> list[ast.ClassDef]:
    return [node for node in ast.walk(tree) if isinstance(node, ast.ClassDef)]


def _imported_classes(tree: ast.Module, trees: dict[str, ast.Module]) -> dict[str, ast.ClassDef]:
    """The classes of the other modules in ``trees`` that ``tree`` imports by name, by the name it gives them."""
    classes = {}
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.module in trees:
            defined = {item.name: item for item in trees[node.module].body if isinstance(item, ast.ClassDef)}
            classes |= {
                alias.asname or alias.name: defined[alias.name] for alias in node.names if alias.name in defined
            }
    return classes


def _inherited(cls: ast.ClassDef, imported: dict[str, ast.ClassDef]) -> set[str]:
    """The private names of the bases of ``cls`` that come from other modules."""
    bases = [imported[base.id] for base in cls.bases if isinstance(base, ast.Name) and base.id in imported]
    return set().union(*map(_owned, bases))


def _subclass_reaches(cls: ast.ClassDef, imported: dict[str, ast.ClassDef]) -> list[tuple[int, str]]:
    """Where ``cls`` uses on self or cls, or overrides, a private name of a base class from another module."""
    inherited = _inherited(cls, imported)
    on_self = [node for node in ast.walk(cls) if isinstance(node, ast.Attribute) and _on_self(node)]
    methods = [node for node in cls.body if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))]
    return [(node.lineno, f"{cls.name} uses self.{node.attr}") for node in on_self if node.attr in inherited] + [
        (node.lineno, f"{cls.name} overrides {node.name}") for node in methods if node.name in inherited
    ]


def reaches_into(trees: dict[str, ast.Module]) -> list[str]:
    """Where a module of ``trees`` uses another's private state, as ``module:line what``.

    Two patterns: ``x._name`` on anything but self or cls where only another module defines
    ``_name``; and, in a subclass of another module's class, that class's private names used on
    self or cls or overridden (a subclass goes through the base's public hooks).
    """
    imported = {name: _imported_classes(tree, trees) for name, tree in trees.items()}
    defined = {
        name: _owned(tree).union(*(_owned(cls) - _inherited(cls, imported[name]) for cls in _classes(tree)))
        for name, tree in trees.items()
    }
    found = []
    for name, tree in trees.items():
        elsewhere = set().union(*(names for other, names in defined.items() if other != name)) - defined[name]
        attributes = [node for node in ast.walk(tree) if isinstance(node, ast.Attribute) and not _on_self(node)]
        hits = [(node.lineno, ast.unparse(node)) for node in attributes if node.attr in elsewhere]
        hits += [hit for cls in _classes(tree) for hit in _subclass_reaches(cls, imported[name])]
        found += [f"{name}:{line} {what}" for line, what in sorted(hits)]
    return found


def test_no_core_module_reaches_into_private_state() -> None:
    trees = {name: parsed(path) for name, path in modules().items() if name.split(".")[0] == "core"}
    assert reaches_into(trees) == []


REACHING_BASE = """
class Base:
    def __init__(self):
        self._count = 0

    def _hook(self):
        return self._count
"""
REACHING_USER = """
from base import Base

class Sub(Base):
    def _hook(self):
        self._count = 1

class Own:
    def __init__(self, other):
        self._own = other._own

def read(run, own):
    return run._count, own._own, run.__class__
"""


def test_reaching_into_another_modules_private_state_is_found() -> None:
    trees = {"base": ast.parse(REACHING_BASE), "user": ast.parse(REACHING_USER)}
    assert reaches_into(trees) == ["user:5 Sub overrides _hook", "user:6 Sub uses self._count", "user:13 run._count"]


PROBE = """
import importlib, sys
for name in {modules!r}:
    importlib.import_module(name)
from app.headless.cli import main
main(["simulate", "--x", "1 + 0*t", "--y", "0.1*t", "--tmax", "0.1", "--h", "0.01"])
import numpy as np
from app.headless.api import prepare_simulation, start_simulation
t = np.arange(11) * 0.01
start_simulation(prepare_simulation("OFFLINE_GIVEN", "NO_PLOT", 1, 1, 0.8, 0.01, 0.0, 0.1, 0.6 + 0 * t, 0.1 * t))
from app.model import WindowModel
model = WindowModel()
model.run()
loaded = sorted(name for name in sys.modules if name.split(".")[0] in {forbidden!r})
print("LOADED:" + ",".join(loaded))
"""


def test_importing_and_using_the_qt_free_modules_loads_no_qt() -> None:
    script = PROBE.format(modules=qt_free_modules(), forbidden=QT)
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
    lines = (ROOT / "app" / "window" / "main_window.py").read_text(encoding="utf-8").count("\n")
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


def test_no_function_of_the_app_is_over_60_lines_of_code() -> None:
    long = {
        name: lines
        for name, node in _definitions("app/**/*.py")
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
        and (lines := _code_lines(ROOT / name.split(":")[0], node)) > APP_FUNCTION_LINES
    }
    assert long == {}


def _test_functions(path: Path) -> list[str]:
    """The names of the test functions pytest would collect in ``path``: those at module level and in classes."""
    tree = parsed(path)
    definitions = [*tree.body, *(node for c in tree.body if isinstance(c, ast.ClassDef) for node in c.body)]
    return [
        node.name
        for node in definitions
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name.startswith("test")
    ]


def test_every_test_is_named_in_at_most_60_characters() -> None:
    long = {
        f"{path.relative_to(ROOT)}:{name}": len(name)
        for path in sorted((ROOT / "tests").rglob("*.py"))
        for name in _test_functions(path)
        if len(name) > TEST_NAME_CHARACTERS
    }
    assert long == {}
