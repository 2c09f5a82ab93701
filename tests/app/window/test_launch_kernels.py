"""At launch the window paints first, then loads the compiled kernels on their thread; a bad TWOLINK_KERNEL stops it."""

from __future__ import annotations

import io

from PySide6.QtWidgets import QApplication

import pytest

from app.__main__ import main as app_main
from app.headless import system_check
from app.window import gui


def test_the_kernels_load_once_the_window_has_painted(qtbot, settings, monkeypatch: pytest.MonkeyPatch) -> None:
    started: list[str] = []
    monkeypatch.setattr(gui, "compile_in_background", lambda: started.append("kernels"))
    window = gui.create_main_window(settings=settings)
    qtbot.addWidget(window)
    QApplication.processEvents()
    assert started == []  # not shown, not painted: nothing loads yet
    window.show()
    qtbot.waitExposed(window)
    qtbot.waitUntil(lambda: started == ["kernels"])
    window.update()
    qtbot.wait(50)
    assert started == ["kernels"]  # once, at the first paint only
    window.close()


@pytest.mark.parametrize(
    ("kernel", "numba_found", "said"),
    [
        ("fast", True, "twolink: ARG_ERROR: TWOLINK_KERNEL must be 'python' or 'compiled'"),
        ("compiled", False, "twolink: ARG_ERROR: TWOLINK_KERNEL=compiled, but the compiled kernels cannot be used"),
    ],
)
def test_a_kernel_that_cannot_run_stops_the_window_saying_why(kernel, numba_found, said, monkeypatch) -> None:
    monkeypatch.setenv("TWOLINK_KERNEL", kernel)
    real_find_spec = system_check.importlib.util.find_spec
    monkeypatch.setattr(
        system_check.importlib.util,
        "find_spec",
        lambda name, *rest: real_find_spec(name, *rest) if numba_found or name != "numba" else None,
    )
    stream = io.StringIO()
    assert system_check.report_kernel_problem(stream)
    assert stream.getvalue().startswith(said)
    monkeypatch.setattr(system_check, "report_no_display", lambda arguments: False)
    monkeypatch.setattr(system_check, "report_missing_libraries", lambda arguments: False)
    assert app_main([]) == system_check.EXIT_KERNEL_PROBLEM  # before any window


@pytest.mark.parametrize("kernel", ["", "python", "compiled"])
def test_a_kernel_that_can_run_lets_the_window_open(kernel: str, monkeypatch: pytest.MonkeyPatch) -> None:
    if kernel == "compiled":
        pytest.importorskip("numba")
    monkeypatch.setenv("TWOLINK_KERNEL", kernel)
    stream = io.StringIO()
    assert not system_check.report_kernel_problem(stream) and stream.getvalue() == ""
