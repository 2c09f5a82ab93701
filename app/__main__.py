"""Entry point of `twolink` and `python -m app`: headless subcommands, or the desktop app."""

from __future__ import annotations

import sys
from collections.abc import Sequence

HEADLESS_COMMANDS = {"simulate", "replay", "sweep", "-h", "--help", "--version"}


def main(argv: Sequence[str] | None = None) -> int:
    """Dispatch: a headless subcommand runs without importing Qt; anything else opens the window."""
    arguments = list(sys.argv[1:] if argv is None else argv)
    if arguments and arguments[0] in HEADLESS_COMMANDS:
        from app.headless.interrupt import EXIT_INTERRUPTED, interrupted_line

        try:
            from app.headless.cli import main as cli_main
        except KeyboardInterrupt:  # Ctrl-C while numpy loads: answered as cli_main answers it later
            print(interrupted_line(), file=sys.stderr)
            return EXIT_INTERRUPTED
        return cli_main(arguments)
    from app.headless.system_check import (
        EXIT_KERNEL_PROBLEM,
        EXIT_MISSING_LIBRARIES,
        EXIT_NO_DISPLAY,
        report_kernel_problem,
        report_missing_libraries,
        report_no_display,
    )

    if report_no_display(arguments):  # before the libraries: without a screen they would not help
        return EXIT_NO_DISPLAY
    if report_missing_libraries(arguments):  # before Qt: without its libraries Qt aborts with a generic message
        return EXIT_MISSING_LIBRARIES
    if report_kernel_problem():  # TWOLINK_KERNEL=compiled without numba: not a window whose every run fails
        return EXIT_KERNEL_PROBLEM
    from app.window.gui import main as gui_main  # Qt is imported only here

    return gui_main(arguments)


if __name__ == "__main__":
    sys.exit(main())
