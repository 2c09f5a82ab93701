"""Help → About: the version, and which loops run the laws (compiled or Python)."""

from __future__ import annotations

import importlib.util

from PySide6.QtWidgets import QMessageBox

import pytest

import core


@pytest.fixture
def about_text(window, monkeypatch: pytest.MonkeyPatch):
    """Help → About triggered as the menu would; the text its box shows (the modal box itself not opened)."""
    shown: list[str] = []
    monkeypatch.setattr(QMessageBox, "about", lambda parent, title, text: shown.append(text))

    def read() -> str:
        window.commands.about.trigger()
        assert len(shown) == 1
        return shown.pop()

    return read


def test_about_says_the_version_and_the_python_kernels(about_text, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("TWOLINK_KERNEL", "python")
    text = about_text()
    assert f"twolink {core.__version__}" in text
    assert "<b>Kernels</b>: Python (TWOLINK_KERNEL=python)." in text


def test_about_says_the_compiled_kernels_when_they_run(about_text, monkeypatch: pytest.MonkeyPatch) -> None:
    if importlib.util.find_spec("numba") is None:
        pytest.skip("numba is not installed here")
    monkeypatch.setenv("TWOLINK_KERNEL", "compiled")
    assert "<b>Kernels</b>: compiled (numba " in about_text()


def test_about_names_an_unknown_kernel_choice(about_text, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("TWOLINK_KERNEL", "fast")
    assert "<b>Kernels</b>: none (TWOLINK_KERNEL must be &#x27;python&#x27; or &#x27;compiled&#x27;" in about_text()
