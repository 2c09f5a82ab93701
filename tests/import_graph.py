"""Who imports whom among twolink's folders and modules: ``python tests/import_graph.py`` prints both and any cycle.

Every import counts, also one inside a function or under ``if TYPE_CHECKING:``: a cycle
is a cycle even when Python happens to tolerate it.
"""

from __future__ import annotations

import ast
import functools
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("core", "app")


def module_name(path: Path) -> str:
    """``app.model.window`` for ``app/model/window.py``, ``app.model`` for its ``__init__.py``."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    """Every module of the packages, by name (looked up again only when a file is added to a folder or taken out)."""
    return dict(_modules(_folder_versions()))


def _folder_versions() -> tuple[tuple[str, int], ...]:
    """Each folder of the packages with the time it last changed (a file added, removed or renamed in it)."""
    found, todo = [], [ROOT / package for package in PACKAGES]
    while todo:
        folder = todo.pop()
        found.append((str(folder), folder.stat().st_mtime_ns))
        todo.extend(Path(entry.path) for entry in os.scandir(folder) if entry.is_dir() and entry.name != "__pycache__")
    return tuple(sorted(found))


@functools.cache
def _modules(_versions: tuple[tuple[str, int], ...]) -> tuple[tuple[str, Path], ...]:
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            found[module_name(path)] = path
    return tuple(found.items())


def parsed(path: Path) -> ast.Module:
    """The syntax tree of ``path``, parsed once per version of the file (the architecture tests ask for it often)."""
    return _parsed(path, path.stat().st_mtime_ns)


@functools.cache
def _parsed(path: Path, _version: int) -> ast.Module:
    return ast.parse(path.read_text(encoding="utf-8"))


def imported_names(tree: ast.AST, known: set[str] | frozenset[str] = frozenset()) -> set[str]:
    """Every module an import in ``tree`` names: ``from a import b`` names ``a.b`` when that is a module in
    ``known``, else ``a`` (as import-linter and pydeps count them)."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                submodule = f"{node.module}.{alias.name}"
                names.add(submodule if submodule in known else node.module)
    return names


def import_graph() -> dict[str, set[str]]:
    """Each project module and the project modules it imports."""
    known = modules()
    names = frozenset(known)
    return {
        name: {other for other in _imports(path, names) if other in known and other != name}
        for name, path in known.items()
    }


def _imports(path: Path, known: frozenset[str]) -> frozenset[str]:
    """:func:`imported_names` of the file at ``path``, worked out once per version of the file (and of ``known``)."""
    return _imports_of_version(path, path.stat().st_mtime_ns, known)


@functools.cache
def _imports_of_version(path: Path, version: int, known: frozenset[str]) -> frozenset[str]:
    return frozenset(imported_names(_parsed(path, version), known))


#: The one import that runs against the folders' order, made inside a function so neither side loads the other
#: at import time: the original's API opens the window only when a script asks for a window mode.
LAZY_EDGES = frozenset({("app.headless.api", "app.window.gui")})


def folder_of(name: str) -> str:
    """The folder a module belongs to: ``core``, ``app.canvas`` for ``app.canvas.canvas``, ``app`` for the entry points
    at the top of the package (``app.__main__``, ``app.api``)."""
    parts = name.split(".")
    if parts[0] != "app" or len(parts) == 1:
        return parts[0]
    return "app" if (ROOT / "app" / f"{parts[1]}.py").exists() else f"app.{parts[1]}"


def folder_graph(graph: dict[str, set[str]], lazy: bool = True) -> dict[str, set[str]]:
    """Each folder and the folders its modules import (``lazy=False``: without :data:`LAZY_EDGES`)."""
    folders: dict[str, set[str]] = {folder_of(name): set() for name in graph}
    for name, imported in graph.items():
        for other in imported:
            if (lazy or (name, other) not in LAZY_EDGES) and folder_of(other) != folder_of(name):
                folders[folder_of(name)].add(folder_of(other))
    return folders


def external_imports(name: str) -> set[str]:
    """The top-level packages outside the project that module ``name`` imports (``PySide6``, ``numpy`` …)."""
    return {imported.split(".")[0] for imported in _imports(modules()[name], frozenset())} - set(PACKAGES)


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan's algorithm), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for other in sorted(graph[node]):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            group = []
            while True:
                member = stack.pop()
                group.append(member)
                if member == node:
                    break
            if len(group) > 1:
                found.append(sorted(group))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def main() -> int:
    """Print ``folder -> folders`` and ``module -> imports``, then the cycles (none, one hopes); exit 1 if any.

    The folders' cycles are counted without the documented lazy imports (:data:`LAZY_EDGES`), which are printed.
    """
    graph = import_graph()
    folders = folder_graph(graph, lazy=False)
    print("folders:")
    for name in sorted(folders):
        print(f"  {name} -> {', '.join(sorted(folders[name])) or '(nothing of ours)'}")
    for importer, imported in sorted(LAZY_EDGES):
        print(f"  lazy, inside a function: {importer} -> {imported}")
    print("modules:")
    for name in sorted(graph):
        print(f"{name} -> {', '.join(sorted(graph[name])) or '(nothing of ours)'}")
    found = cycles(graph) + cycles(folders)
    print("cycles: " + ("; ".join(" <-> ".join(group) for group in found) if found else "none"))
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
