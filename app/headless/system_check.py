"""Before the window opens: say there is no display, name the libraries Qt's X11 (xcb) plugin lacks (not Qt's abort),
or say why the compiled kernels asked for cannot be used."""

from __future__ import annotations

import ctypes.util
import importlib.util
import os
import re
import subprocess
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TextIO

from core.errors import ArgError
from core.kernel_path import KERNEL_VARIABLE, KernelChoice, requested_kernel

EXIT_MISSING_LIBRARIES = 1
EXIT_NO_DISPLAY = 1
EXIT_KERNEL_PROBLEM = 1

# Debian/Ubuntu package of each library the xcb plugin loads, directly or not (`dpkg -S` on Debian 12); a library
# not listed here is still named in the message, only without its package.
PACKAGES = {
    "libEGL.so.1": "libegl1",
    "libGL.so.1": "libgl1",
    "libGLX.so.0": "libglx0",
    "libGLdispatch.so.0": "libglvnd0",
    "libX11.so.6": "libx11-6",
    "libX11-xcb.so.1": "libx11-xcb1",
    "libXau.so.6": "libxau6",
    "libXdmcp.so.6": "libxdmcp6",
    "libdbus-1.so.3": "libdbus-1-3",
    "libfontconfig.so.1": "libfontconfig1",
    "libfreetype.so.6": "libfreetype6",
    "libglib-2.0.so.0": "libglib2.0-0",
    "libgthread-2.0.so.0": "libglib2.0-0",
    "libxcb.so.1": "libxcb1",
    "libxcb-cursor.so.0": "libxcb-cursor0",
    "libxcb-icccm.so.4": "libxcb-icccm4",
    "libxcb-image.so.0": "libxcb-image0",
    "libxcb-keysyms.so.1": "libxcb-keysyms1",
    "libxcb-randr.so.0": "libxcb-randr0",
    "libxcb-render.so.0": "libxcb-render0",
    "libxcb-render-util.so.0": "libxcb-render-util0",
    "libxcb-shape.so.0": "libxcb-shape0",
    "libxcb-shm.so.0": "libxcb-shm0",
    "libxcb-sync.so.1": "libxcb-sync1",
    "libxcb-util.so.1": "libxcb-util1",
    "libxcb-xfixes.so.0": "libxcb-xfixes0",
    "libxcb-xkb.so.1": "libxcb-xkb1",
    "libxkbcommon.so.0": "libxkbcommon0",
    "libxkbcommon-x11.so.0": "libxkbcommon-x11-0",
}
# What libqxcb.so and libQt6XcbQpa.so.6 need directly (readelf -d), for when ldd cannot say.
PLUGIN_NEEDS = (
    "libEGL.so.1",
    "libGL.so.1",
    "libX11.so.6",
    "libX11-xcb.so.1",
    "libdbus-1.so.3",
    "libfontconfig.so.1",
    "libglib-2.0.so.0",
    "libxcb.so.1",
    "libxcb-cursor.so.0",
    "libxcb-icccm.so.4",
    "libxcb-image.so.0",
    "libxcb-keysyms.so.1",
    "libxcb-randr.so.0",
    "libxcb-render.so.0",
    "libxcb-render-util.so.0",
    "libxcb-shape.so.0",
    "libxcb-shm.so.0",
    "libxcb-sync.so.1",
    "libxcb-util.so.1",
    "libxcb-xfixes.so.0",
    "libxcb-xkb.so.1",
    "libxkbcommon.so.0",
    "libxkbcommon-x11.so.0",
)
NOT_FOUND = re.compile(r"^\s*(\S+)\s+=>\s+not found\s*$", re.MULTILINE)

LddRunner = Callable[[Sequence[Path]], str | None]


def xcb_will_be_used(arguments: Sequence[str] = (), environ: Mapping[str, str] | None = None) -> bool:
    """Whether Qt will load its xcb plugin: on Linux, unless ``-platform``, QT_QPA_PLATFORM or a Wayland session say otherwise."""
    if not sys.platform.startswith("linux"):
        return False
    environ = os.environ if environ is None else environ
    requested = environ.get("QT_QPA_PLATFORM", "")
    arguments = list(arguments)
    if "-platform" in arguments[:-1]:  # Qt's own command-line option wins over the variable
        requested = arguments[arguments.index("-platform") + 1]
    if requested.strip():
        # Qt tries a list like "wayland;xcb" in order, and takes arguments as in "xcb:display=:1".
        return requested.split(";")[0].split(":")[0].strip() == "xcb"
    # Unset: Qt 6 takes Wayland in a Wayland session (xcb is then only its fallback), and xcb anywhere else.
    return environ.get("XDG_SESSION_TYPE", "").lower() != "wayland"


def plugin_files() -> list[Path]:
    """The xcb plugin of the PySide6 wheel and the Qt library it is built on, those of them that exist."""
    spec = importlib.util.find_spec("PySide6")  # finds the package without importing (loading) Qt
    if spec is None or not spec.submodule_search_locations:
        return []
    qt = Path(next(iter(spec.submodule_search_locations))) / "Qt"
    candidates = [qt / "plugins" / "platforms" / "libqxcb.so", qt / "lib" / "libQt6XcbQpa.so.6"]
    return [path for path in candidates if path.is_file()]


def run_ldd(files: Sequence[Path]) -> str | None:
    """ldd's report on ``files``, or None when there is no ldd or it could not read them."""
    try:
        done = subprocess.run(["ldd", *map(str, files)], capture_output=True, text=True, timeout=30, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout if done.returncode == 0 else None


def missing_xcb_libraries(
    files: Sequence[Path] | None = None,
    ldd: LddRunner = run_ldd,
    find_library: Callable[[str], str | None] = ctypes.util.find_library,
) -> list[str]:
    """The sonames the xcb plugin needs and the dynamic linker cannot find, in ldd's order; [] when all are there."""
    files = plugin_files() if files is None else files
    report = ldd(files) if files else None
    if report is not None:
        return list(dict.fromkeys(NOT_FOUND.findall(report)))
    # No ldd (or no plugin where the wheel puts it): look up the plugin's direct needs by name, "libxcb-xkb.so.1" as "xcb-xkb".
    return [soname for soname in PLUGIN_NEEDS if find_library(soname[3:].split(".so")[0]) is None]


def has_display(arguments: Sequence[str] = (), environ: Mapping[str, str] | None = None) -> bool:
    """Whether a display is named for the window: DISPLAY, WAYLAND_DISPLAY, Qt's ``-display`` or ``xcb:display=``."""
    environ = os.environ if environ is None else environ
    platform = " ".join([environ.get("QT_QPA_PLATFORM", ""), *arguments])
    named = "-display" in arguments[:-1] or "display=" in platform
    return named or any(environ.get(name, "").strip() for name in ("DISPLAY", "WAYLAND_DISPLAY"))


def no_display_message() -> str:
    """What to tell a user who starts the window where there is no screen: how to get one, and what runs without."""
    return "\n".join(
        [
            "twolink cannot open its window: there is no display (DISPLAY is not set).",
            "Start it from a desktop session; over ssh, connect with X forwarding (ssh -X); on a machine without a",
            "screen, give it a virtual one:",
            "  sudo apt-get install xvfb && xvfb-run -a make run",
            "The headless commands (`twolink simulate`, `twolink sweep`, `twolink replay`) work without a display,",
            "and so do the tests (`make test` runs Qt offscreen).",
        ]
    )


def report_no_display(
    arguments: Sequence[str] = (), stream: TextIO | None = None, environ: Mapping[str, str] | None = None
) -> bool:
    """True, after telling ``stream`` (stderr) how to get one, when Qt would load xcb and no display is named."""
    if not xcb_will_be_used(arguments, environ) or has_display(arguments, environ):
        return False
    print(no_display_message(), file=stream or sys.stderr)
    return True


def missing_packages_message(missing: Sequence[str]) -> str:
    """What to tell the user: the missing libraries, their Debian/Ubuntu packages and the apt-get line that installs them."""
    packages = list(dict.fromkeys(PACKAGES[soname] for soname in missing if soname in PACKAGES))
    lines = ["twolink cannot open its window: Qt's X11 platform plugin (xcb) needs system libraries that are missing:"]
    lines += [f"  {soname}  (package {PACKAGES.get(soname, 'unknown')})" for soname in missing]
    if packages:
        lines += ["Install them on Debian/Ubuntu with:", f"  sudo apt-get install {' '.join(packages)}"]
    lines.append("The headless commands (`twolink simulate`, `twolink replay`) work without them.")
    return "\n".join(lines)


def report_missing_libraries(
    arguments: Sequence[str] = (),
    stream: TextIO | None = None,
    find_missing: Callable[[], list[str]] | None = None,
) -> bool:
    """True, after telling ``stream`` (stderr) what to install, when the window cannot open for missing libraries."""
    if not xcb_will_be_used(arguments):
        return False
    missing = (find_missing or missing_xcb_libraries)()
    if missing:
        print(missing_packages_message(missing), file=stream or sys.stderr)
    return bool(missing)


def report_kernel_problem(stream: TextIO | None = None) -> bool:
    """True, after telling ``stream`` (stderr) why, when ``TWOLINK_KERNEL`` cannot be read or asks for the compiled
    kernels where numba is not installed: the window would fail each run with it. (numba is looked for, not loaded:
    the window loads it on a thread once it has painted.)"""
    try:
        choice = requested_kernel()
    except ArgError as error:
        print(f"twolink: {error.code}: {error.message}", file=stream or sys.stderr)
        return True
    if choice is KernelChoice.COMPILED and importlib.util.find_spec("numba") is None:
        print(
            f"twolink: {ArgError.code}: {KERNEL_VARIABLE}=compiled, but the compiled kernels cannot be used: numba is "
            f"not installed. Install numba, or unset {KERNEL_VARIABLE} (or set it to 'python') to run the same laws "
            "in Python.",
            file=stream or sys.stderr,
        )
        return True
    return False
