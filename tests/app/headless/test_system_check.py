"""The start-up check of Qt's xcb libraries: what ldd reports missing, the message that names the packages, and the exit."""

from __future__ import annotations

import io
import os
import shutil
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

import pytest

from app.headless import system_check
from app.headless.system_check import (
    PACKAGES,
    PLUGIN_NEEDS,
    LddRunner,
    has_display,
    missing_packages_message,
    missing_xcb_libraries,
    no_display_message,
    plugin_files,
    report_missing_libraries,
    report_no_display,
    run_ldd,
    xcb_will_be_used,
)
from tests.common import ROOT

PLUGIN = Path("/venv/PySide6/Qt/plugins/platforms/libqxcb.so")
# Two of ldd's "not found" lines, one of them for both files (ldd lists each file's libraries in full).
LDD_REPORT = f"""{PLUGIN}:
\tlinux-vdso.so.1 (0x00007ffd8a1f2000)
\tlibQt6XcbQpa.so.6 => /venv/PySide6/Qt/lib/libQt6XcbQpa.so.6 (0x00007f2c5c000000)
\tlibxcb-cursor.so.0 => not found
\tlibxcb-icccm.so.4 => /lib/x86_64-linux-gnu/libxcb-icccm.so.4 (0x00007f2c5bff0000)
\tlibxcb-xkb.so.1 => not found
/venv/PySide6/Qt/lib/libQt6XcbQpa.so.6:
\tlibxcb-cursor.so.0 => not found
\tlibc.so.6 => /lib/x86_64-linux-gnu/libc.so.6 (0x00007f2c5b800000)
"""


def fake_ldd(report: str | None) -> tuple[list[Sequence[Path]], LddRunner]:
    """An ldd stand-in that returns ``report`` and records the files it was asked about."""
    asked: list[Sequence[Path]] = []

    def ldd(files: Sequence[Path]) -> str | None:
        asked.append(files)
        return report

    return asked, ldd


def test_the_missing_libraries_are_ldds_not_found_lines_in_order() -> None:
    """Each named once, in the order of ldd's report."""
    asked, ldd = fake_ldd(LDD_REPORT)
    assert missing_xcb_libraries([PLUGIN], ldd=ldd) == ["libxcb-cursor.so.0", "libxcb-xkb.so.1"]
    assert asked == [[PLUGIN]]


def test_nothing_is_missing_when_ldd_finds_every_library() -> None:
    _, ldd = fake_ldd(LDD_REPORT.replace("not found", "/lib/x86_64-linux-gnu/libfound.so (0x1)"))
    assert missing_xcb_libraries([PLUGIN], ldd=ldd) == []


def test_without_ldd_the_plugins_needs_are_looked_up_by_name() -> None:
    _, ldd = fake_ldd(None)
    looked_up: list[str] = []

    def find_library(name: str) -> str | None:
        looked_up.append(name)
        return None if name in ("xcb-cursor", "X11-xcb") else f"lib{name}.so"

    missing = missing_xcb_libraries([PLUGIN], ldd=ldd, find_library=find_library)
    assert missing == ["libX11-xcb.so.1", "libxcb-cursor.so.0"]
    assert "xcb-xkb" in looked_up and "xkbcommon-x11" in looked_up and "dbus-1" in looked_up


def test_the_message_names_each_library_its_package_and_apt_get() -> None:
    """One line per library with its package, then the sudo apt-get install line for them all."""
    message = missing_packages_message(["libxcb-cursor.so.0", "libxcb-xkb.so.1", "libgthread-2.0.so.0"])
    assert "libxcb-cursor.so.0  (package libxcb-cursor0)" in message
    assert "libxcb-xkb.so.1  (package libxcb-xkb1)" in message
    assert "sudo apt-get install libxcb-cursor0 libxcb-xkb1 libglib2.0-0" in message
    assert "xcb" in message.splitlines()[0]


def test_a_library_of_no_known_package_is_still_named() -> None:
    message = missing_packages_message(["libxcb-cursor.so.0", "libsomething.so.7"])
    assert "libsomething.so.7  (package unknown)" in message
    assert "sudo apt-get install libxcb-cursor0\n" in message


def test_every_direct_need_of_the_plugin_has_its_package() -> None:
    assert set(PLUGIN_NEEDS) <= set(PACKAGES)


@pytest.mark.parametrize(
    ("arguments", "environ", "expected"),
    [
        ((), {}, True),
        ((), {"QT_QPA_PLATFORM": "xcb"}, True),
        ((), {"QT_QPA_PLATFORM": "xcb:display=:1"}, True),
        ((), {"QT_QPA_PLATFORM": "offscreen"}, False),
        ((), {"QT_QPA_PLATFORM": "wayland;xcb"}, False),
        ((), {"XDG_SESSION_TYPE": "wayland"}, False),
        ((), {"XDG_SESSION_TYPE": "x11"}, True),
        ((), {"QT_QPA_PLATFORM": "xcb", "XDG_SESSION_TYPE": "wayland"}, True),
        (("-platform", "offscreen"), {"QT_QPA_PLATFORM": "xcb"}, False),
        (("-platform", "xcb"), {"QT_QPA_PLATFORM": "offscreen"}, True),
    ],
)
def test_the_check_runs_only_where_qt_will_load_xcb(
    monkeypatch: pytest.MonkeyPatch, arguments: tuple[str, ...], environ: dict[str, str], expected: bool
) -> None:
    monkeypatch.setattr(sys, "platform", "linux")
    assert xcb_will_be_used(arguments, environ) is expected


def test_no_check_off_linux(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys, "platform", "darwin")
    assert xcb_will_be_used((), {"QT_QPA_PLATFORM": "xcb"}) is False


def test_nothing_is_printed_when_nothing_is_missing(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("QT_QPA_PLATFORM", "xcb")
    stream = io.StringIO()
    assert report_missing_libraries(stream=stream, find_missing=list) is False
    assert stream.getvalue() == ""


def test_the_report_prints_the_message_when_something_is_missing(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("QT_QPA_PLATFORM", "xcb")
    stream = io.StringIO()
    assert report_missing_libraries(stream=stream, find_missing=lambda: ["libxcb-cursor.so.0"]) is True
    assert stream.getvalue() == missing_packages_message(["libxcb-cursor.so.0"]) + "\n"


def test_offscreen_is_not_checked_at_all(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("QT_QPA_PLATFORM", "offscreen")
    stream = io.StringIO()

    def never() -> list[str]:
        raise AssertionError("the libraries are looked for although Qt will not load xcb")

    assert report_missing_libraries(stream=stream, find_missing=never) is False
    assert stream.getvalue() == ""


@pytest.mark.skipif(
    shutil.which("ldd") is None or shutil.which("ldconfig") is None or not plugin_files(),
    reason="needs ldd, ldconfig and the PySide6 wheel's plugin",
)
def test_on_this_machine_the_check_names_the_uncached_libraries() -> None:
    """ldd reads the real xcb plugin; the check names exactly what it needs that ldconfig's cache lacks."""
    # Which libraries a machine has is its own business (a fresh CI machine has fewer than a desktop): the check
    # must name exactly the system libraries of ldd's report that ldconfig's cache does not hold.
    files = plugin_files()
    assert [path.name for path in files] == ["libqxcb.so", "libQt6XcbQpa.so.6"]
    report = run_ldd(files)
    assert report is not None and "libxcb-cursor.so.0 " in report
    listed = subprocess.run(["ldconfig", "-p"], capture_output=True, text=True, check=True).stdout
    cached = {line.split()[0] for line in listed.splitlines()[1:] if line.strip()}
    named = {line.split()[0] for line in report.splitlines() if "=>" in line}
    assert set(missing_xcb_libraries()) == {soname for soname in named if soname in PACKAGES and soname not in cached}


ENTRY = """
import sys
import app.headless.system_check
app.headless.system_check.missing_xcb_libraries = lambda: ["libxcb-cursor.so.0", "libxkbcommon-x11.so.0"]
from app.__main__ import main
status = main([])
print("QT LOADED" if "PySide6" in sys.modules else "NO QT")
sys.exit(status)
"""


def _environ_for_xcb(**extra: str) -> dict[str, str]:
    hidden = ("QT_QPA_PLATFORM", "XDG_SESSION_TYPE", "DISPLAY", "WAYLAND_DISPLAY")
    return {key: value for key, value in os.environ.items() if key not in hidden} | extra


def test_the_entry_point_exits_with_the_message_before_qt_loads() -> None:
    environ = _environ_for_xcb(DISPLAY=":97")
    done = subprocess.run(
        [sys.executable, "-c", ENTRY], cwd=ROOT, env=environ, capture_output=True, text=True, timeout=60
    )
    assert done.returncode == system_check.EXIT_MISSING_LIBRARIES
    assert done.stdout.strip() == "NO QT"
    assert done.stderr.strip() == missing_packages_message(["libxcb-cursor.so.0", "libxkbcommon-x11.so.0"])
    assert "sudo apt-get install libxcb-cursor0 libxkbcommon-x11-0" in done.stderr


@pytest.mark.parametrize(
    ("arguments", "environ", "expected"),
    [
        ((), {}, False),
        ((), {"DISPLAY": ""}, False),
        ((), {"DISPLAY": ":0"}, True),
        ((), {"WAYLAND_DISPLAY": "wayland-0"}, True),
        (("-display", ":1"), {}, True),
        (("-platform", "xcb:display=:1"), {}, True),
        ((), {"QT_QPA_PLATFORM": "xcb:display=:1"}, True),
        (("-display",), {}, False),
    ],
)
def test_a_display_is_named_by_the_environment_or_qt_options(
    arguments: tuple[str, ...], environ: dict[str, str], expected: bool
) -> None:
    assert has_display(arguments, environ) is expected


def test_no_display_is_reported_only_where_xcb_would_be_loaded(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys, "platform", "linux")
    stream = io.StringIO()
    assert report_no_display((), stream, {"QT_QPA_PLATFORM": "offscreen"}) is False
    assert report_no_display((), stream, {"DISPLAY": ":0"}) is False
    assert stream.getvalue() == ""
    assert report_no_display((), stream, {}) is True
    assert stream.getvalue() == no_display_message() + "\n"


ENTRY_WITHOUT_DISPLAY = """
import sys
import app.headless.system_check
def never():
    raise AssertionError("the libraries are looked for although there is no display")
app.headless.system_check.missing_xcb_libraries = never
from app.__main__ import main
status = main([])
print("QT LOADED" if "PySide6" in sys.modules else "NO QT")
sys.exit(status)
"""


def test_without_a_display_the_entry_point_says_how_to_get_one() -> None:
    """It exits with the message, naming xvfb-run, before Qt is loaded."""
    done = subprocess.run(
        [sys.executable, "-c", ENTRY_WITHOUT_DISPLAY],
        cwd=ROOT,
        env=_environ_for_xcb(),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == system_check.EXIT_NO_DISPLAY
    assert done.stdout.strip() == "NO QT"
    assert done.stderr.strip() == no_display_message()
    assert "there is no display" in done.stderr and "xvfb-run -a make run" in done.stderr
