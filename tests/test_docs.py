"""The documentation holds together: every relative link resolves, and the guide's error help is the docs' table."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from app.model.help_text import ERROR_HELP
from core import ERROR_CLASSES

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def _prose(path: Path) -> str:
    """The page without its fenced code blocks (a link or a heading inside one is an example, not a link)."""
    return re.sub(r"^```.*?^```", "", path.read_text(encoding="utf-8"), flags=re.S | re.M)


def _anchors(path: Path) -> set[str]:
    """The #anchors GitHub makes of a page's headings: lower case, punctuation but - and _ dropped, spaces as -."""
    found: set[str] = set()
    seen: dict[str, int] = {}
    for heading in re.findall(r"^#{1,6}\s+(.*)$", _prose(path), flags=re.M):
        slug = "".join(c for c in heading.strip().replace("`", "").lower() if c.isalnum() or c in " -_").replace(
            " ", "-"
        )
        count = seen.get(slug, 0)
        seen[slug] = count + 1
        found.add(slug if count == 0 else f"{slug}-{count}")
    return found


@pytest.mark.parametrize("page", PAGES, ids=lambda page: page.name)
def test_every_relative_link_reaches_a_file_and_its_heading(page: Path) -> None:
    broken = []
    for target in LINK.findall(_prose(page)):
        if re.match(r"[a-z]+:", target):  # https:, mailto:: not ours to check offline
            continue
        file_part, _, anchor = target.partition("#")
        destination = (page.parent / file_part).resolve() if file_part else page
        if not destination.exists():
            broken.append(f"{target} (no such file)")
        elif anchor and destination.suffix == ".md" and anchor not in _anchors(destination):
            broken.append(f"{target} (no such heading)")
    assert broken == []


def test_the_guides_error_help_is_the_file_formats_error_table() -> None:
    """Word for word, and naming every error code."""
    rows = re.findall(r"^\| `([A-Z_]+)` \| (.*?) \| (.*?) \|$", (ROOT / "docs" / "file-formats.md").read_text(), re.M)
    table = {code: (meaning, remedy) for code, meaning, remedy in rows}
    assert table == ERROR_HELP
    assert set(table) >= set(ERROR_CLASSES)
