"""The headless command line: `twolink simulate`, `replay` and `sweep`. Imports no Qt, so it starts fast and runs anywhere."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from app.headless.interrupt import EXIT_INTERRUPTED, interrupted_line
from app.headless.sweep import add_sweep_parser, run_sweep
from core import DEFAULT_GAIN, Arm, Elbow, Reference, RunResult, SimulationError, Solver, simulate, write_csv
from core.checks import shown
from core.kernel_path import kernel_in_use
from core.version import __version__

EXIT_OK = 0
EXIT_USAGE = 2
EXIT_SIMULATION_ERROR = 3
EXIT_INTERNAL_ERROR = 4
#: Options that take two numbers; a negative one among them cannot be joined to the option with ``=``.
PAIR_OPTIONS = ("--start-offset", "--start-q")


def build_parser() -> argparse.ArgumentParser:
    """The parser of `twolink simulate` (and of the subcommands later issues add)."""
    parser = argparse.ArgumentParser(
        prog="twolink",
        description="Planar two-link arm simulator. Without a subcommand, opens the desktop app.",
    )
    parser.add_argument(
        "--version", action=_VersionAction, help="print the version and which kernels the runs use, then exit"
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    run = commands.add_parser(
        "simulate",
        help="simulate a reference headless and write the results as CSV",
        description="Simulate x(t), y(t) (or a reference CSV) with resolved-rate control, headless.",
    )
    source = run.add_argument_group("reference (expressions or a file)")
    source.add_argument("--x", metavar="EXPR", help="x(t) as a formula in t, e.g. '0.6*cos(t)'")
    source.add_argument("--y", metavar="EXPR", help="y(t) as a formula in t, e.g. '0.6*sin(t)'")
    source.add_argument("--tmin", type=float, default=0.0, help="start time in s (default 0)")
    source.add_argument("--tmax", type=float, help="end time in s (needed with --x/--y)")
    source.add_argument("--h", type=float, default=0.001, help="time step in s (default 0.001)")
    source.add_argument("--reference", metavar="CSV", help="reference file with header t,x,y")
    arm = run.add_argument_group("arm and controller")
    arm.add_argument("--l1", type=float, default=1.0, help="length of link 1 in m (default 1)")
    arm.add_argument("--l2", type=float, default=0.8, help="length of link 2 in m (default 0.8)")
    arm.add_argument("--vmax", type=float, default=100.0, help="speed limit per axis in m/s (default 100)")
    arm.add_argument("--gain", type=float, default=DEFAULT_GAIN, help=f"gain K in 1/s (default {DEFAULT_GAIN:g})")
    arm.add_argument(
        "--solver",
        choices=[solver.value for solver in Solver],
        default=Solver.RK4.value,
        help="integration (default rk4)",
    )
    arm.add_argument(
        "--elbow",
        choices=[elbow.value for elbow in Elbow],
        default=Elbow.UP.value,
        help="start pose branch (default up)",
    )
    arm.add_argument(
        "--law",
        default="resolved-rate",
        metavar="LAW",
        help="control law: resolved-rate (default, J^-1), dls:LAMBDA (damped least squares, LAMBDA in m) "
        "or transpose:ALPHA (Jacobian transpose)",
    )
    _add_start_options(run)
    run.add_argument("--out", metavar="CSV", help="write the results here (run,t,q1,q2,x,y,dx,dy)")
    replay = commands.add_parser(
        "replay",
        help="re-run every run of a saved session headless and write the results as CSV",
        description="Re-run every run of a session file (File > Save session in the app), without a window.",
    )
    replay.add_argument("session", metavar="SESSION.json", help="a session saved by the app")
    replay.add_argument("--out", metavar="CSV", help="write every replayed run here (run,t,q1,q2,x,y,dx,dy)")
    add_sweep_parser(commands)
    return parser


class _VersionAction(argparse.Action):
    """``--version``: the version, and which loops run the laws (that loads them, so only when asked)."""

    def __init__(self, option_strings: Sequence[str], dest: str, help: str | None = None) -> None:  # noqa: A002
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, help=help)

    def __call__(self, parser: argparse.ArgumentParser, *_: object) -> None:
        try:
            print(f"twolink {__version__}\nkernels: {kernel_in_use()}")
        except SimulationError as error:  # TWOLINK_KERNEL unreadable, or compiled kernels asked for and missing
            parser.exit(EXIT_SIMULATION_ERROR, f"twolink {__version__}\ntwolink: {error.code}: {error.message}\n")
        parser.exit()


def _add_start_options(run: argparse.ArgumentParser) -> None:
    """``--start-offset DX DY`` or ``--start-q Q1 Q2`` (at most one): a start off the path."""
    start = run.add_argument_group(
        "start pose (default: on the path, at the first point)"
    ).add_mutually_exclusive_group()
    start.add_argument(
        "--start-offset",
        nargs=2,
        type=float,
        metavar=("DX", "DY"),
        help="start off the path: at the first point moved by (DX, DY) m",
    )
    start.add_argument(
        "--start-q",
        nargs=2,
        type=float,
        metavar=("Q1", "Q2"),
        help="start at the joint angles Q1, Q2 (rad)",
    )


def _run_replay(args: argparse.Namespace, written: list[Path]) -> int:
    # Imported here so `twolink simulate` does not pay for the session module.
    from core.session import CHANGES_SINCE, load_session, replay_run

    try:
        session = load_session(args.session)
    except SimulationError as error:
        print(f"twolink: {error.code}: {error.message}", file=sys.stderr)
        return EXIT_SIMULATION_ERROR
    replayed = []
    numbers = []
    for index, record in enumerate(session.runs, start=1):
        # The number the run had in the window that saved it (older files: its place in the file).
        number = record.number if record.number is not None else index
        numbers.append(number)
        started = time.perf_counter()
        run_result = replay_run(record)
        elapsed = time.perf_counter() - started
        replayed.append(run_result)
        print(
            f"run {shown(number)}: {record.mode}, {len(run_result)} samples, {run_result.duration:.6g} s, "
            f"max |d| {run_result.max_error:.3g} m, status {run_result.status}, {elapsed * 1e3:.1f} ms"
        )
        # A replay that differs from the recorded run means it no longer reproduces: say so loudly.
        if record.summary is not None and not record.summary.matches(run_result):
            recorded = record.summary
            why = f": {CHANGES_SINCE[session.version]}" if session.version in CHANGES_SINCE else ""
            print(
                f"twolink: warning: run {shown(number)} differs from the recorded run ({shown(recorded.samples)} samples, "
                f"max |d| {recorded.max_error!r} m, status {recorded.status}){why}.",
                file=sys.stderr,
            )
    if not session.runs:
        print("The session holds no runs.")
    if args.out:
        try:
            written.append(write_csv(args.out, replayed, numbers))
        except SimulationError as error:
            print(f"twolink: {error.code}: {error.message}", file=sys.stderr)
            return EXIT_SIMULATION_ERROR
    return EXIT_OK


def _run_simulate(args: argparse.Namespace, parser: argparse.ArgumentParser, written: list[Path]) -> int:
    if args.reference and (args.x or args.y):
        parser.error("give either --reference or --x/--y, not both")
    if not args.reference and not (args.x and args.y and args.tmax is not None):
        parser.error("give --x, --y and --tmax (or --reference FILE)")
    started = time.perf_counter()
    try:
        arm = Arm(args.l1, args.l2)
        if args.reference:
            reference = Reference.from_csv(args.reference)
        else:
            reference = Reference.from_expression(args.x, args.y, args.tmin, args.tmax, args.h)
    except SimulationError as error:
        print(f"twolink: {error.code}: {error.message}", file=sys.stderr)
        return EXIT_SIMULATION_ERROR
    status = EXIT_OK
    run_result: RunResult | None
    try:
        run_result = simulate(
            arm,
            reference,
            args.vmax,
            args.gain,
            args.solver,
            args.elbow,
            start_offset=args.start_offset,
            start_q=args.start_q,
            law=args.law,
        )
    except SimulationError as error:
        print(f"twolink: {error.code}: {error.message}", file=sys.stderr)
        run_result = error.partial
        status = EXIT_SIMULATION_ERROR
    elapsed = time.perf_counter() - started
    if run_result is not None:
        print(
            f"{len(run_result)} samples, max |dx| {run_result.max_abs_dx:.3g} m, "
            f"max |dy| {run_result.max_abs_dy:.3g} m, "
            f"status {run_result.status}, {elapsed * 1e3:.1f} ms"
        )
        if args.out:
            try:
                written.append(write_csv(args.out, [run_result]))
            except SimulationError as error:
                print(f"twolink: {error.code}: {error.message}", file=sys.stderr)
                return EXIT_SIMULATION_ERROR
    return status


def _joined_negative_numbers(arguments: Sequence[str]) -> list[str]:
    """``--tmin -1e-3`` as ``--tmin=-1e-3``: argparse takes ``-1e-3`` for an option, not a number.

    The two numbers of a :data:`PAIR_OPTIONS` option cannot be joined; a negative one is
    given a leading space instead, which argparse does not take for an option and float() ignores.
    """
    joined: list[str] = []
    pair_values = 0
    for argument in arguments:
        if pair_values:
            pair_values -= 1
            joined.append(f" {argument}" if _is_negative_number(argument) else argument)
        elif joined and joined[-1].startswith("--") and "=" not in joined[-1] and _is_negative_number(argument):
            joined[-1] = f"{joined[-1]}={argument}"
        else:
            joined.append(argument)
        if argument in PAIR_OPTIONS:
            pair_values = 2
    return joined


def _is_negative_number(text: str) -> bool:
    """``-1e-3``, and values of `twolink sweep` that start with one (``-0.1:0.1:5``, ``-1,2``)."""
    if not text.startswith("-"):
        return False
    try:
        for part in text.replace(":", ",").split(","):
            float(part)
    except ValueError:
        return False
    return True


def main(argv: Sequence[str] | None = None) -> int:
    """Run a headless subcommand; returns the process exit code. Never a traceback: every problem is a line.

    Ctrl-C stops it with :data:`EXIT_INTERRUPTED` and one line saying what was written: files
    are replaced only when complete, so an interrupted command leaves every earlier file intact.
    """
    written: list[Path] = []
    try:
        return _main(argv, written)
    except KeyboardInterrupt:
        print(interrupted_line(written), file=sys.stderr)
        return EXIT_INTERRUPTED


def _main(argv: Sequence[str] | None, written: list[Path]) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(_joined_negative_numbers(sys.argv[1:] if argv is None else argv))
    except SystemExit as exit_request:
        return int(exit_request.code or 0)
    try:
        if args.command == "simulate":
            return _run_simulate(args, parser, written)
        if args.command == "replay":
            return _run_replay(args, written)
        if args.command == "sweep":
            return run_sweep(args, parser, written)
    except SystemExit as exit_request:  # parser.error() on a bad combination of options
        return int(exit_request.code or 0)
    except SimulationError as error:
        print(f"twolink: {error.code}: {error.message}", file=sys.stderr)
        return EXIT_SIMULATION_ERROR
    except Exception as bug:  # a bug: one line for a report, never a traceback in the user's face
        print(f"twolink: INTERNAL_ERROR: {type(bug).__name__}: {bug}. Please report this.", file=sys.stderr)
        return EXIT_INTERNAL_ERROR
    parser.print_help()
    return EXIT_USAGE
