"""`twolink sweep`: one parameter (or a grid of two) over lists or ranges of values, the rest as `twolink simulate`.

Writes a summary CSV, one line per run (a grid: each value of the first parameter with every
value of the second).

The runs go through :func:`core.simulate_batch` (in slices, so memory stays bounded) and
each is summarised by :func:`core.summary.summarize`. Imports no Qt.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np

from core import (
    DEFAULT_GAIN,
    ArgError,
    Arm,
    CsvWriter,
    Elbow,
    Reference,
    RunResult,
    SimulationError,
    Solver,
    simulate_batch,
)
from core.atomic import AtomicTextFile, commit_together
from core.batch import release_spare_memory
from core.checks import file_path
from core.law import DampedLeastSquares, JacobianTranspose, Law, parse_law
from core.reference import sample_count
from core.summary import SUMMARY_COLUMNS, RunSummary, settling_tolerance, summarize

#: The parameters a sweep can vary, as their options name them.
SWEPT = ("gain", "vmax", "h", "l1", "l2", "elbow", "dx0", "dy0", "damping", "alpha")
#: The options that give a law's parameter, and the law each implies (so neither goes with --law or the other).
LAW_PARAMETERS: dict[str, tuple[Callable[[float], Law], str]] = {
    "damping": (DampedLeastSquares, "λ of damped least squares"),
    "alpha": (JacobianTranspose, "α of the transpose law"),
}
#: A slice of the sweep holds at most this many bytes of samples: 48 B a sample (q1, q2, x, y, dx, dy), and 88 B
#: more when each run has its own reference (a sweep of h): its t, x, y, vx, vy and the batch's copies of them.
SLICE_BYTES = 256_000_000
_TABLE_BYTES, _OWN_REFERENCE_BYTES = 48, 88
# On a terminal the progress line moves at least every twentieth of the runs.
PROGRESS_SLICES = 20
_VALUES_HELP = "start:stop:count (count values evenly spaced from start to stop, e.g. 1:100:50) or a list 1,2,5"


def values_of(text: str) -> list[float]:
    """The values an option of `twolink sweep` gives: ``1:100:50`` (50 values from 1 to 100, linear), ``1,2,5`` or ``3``.

    Example:
        >>> values_of("1:2:3"), values_of("0.5,2"), values_of("7")
        ([1.0, 1.5, 2.0], [0.5, 2.0], [7.0])
    """
    parts = text.strip().split(":")
    try:
        if len(parts) == 3:
            start, stop, count = float(parts[0]), float(parts[1]), float(parts[2])
            if not (count.is_integer() and 1 <= count <= 1_000_000):
                raise argparse.ArgumentTypeError(
                    f"{text!r}: the count {parts[2].strip()!r} must be a whole number from 1 to 1,000,000 "
                    f"(start:stop:count, e.g. 1:100:50)"
                )
            return [float(value) for value in np.linspace(start, stop, int(count))]
        if len(parts) == 1:
            return [float(part) for part in text.split(",")]
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(f"{text!r} is not a list of values: write {_VALUES_HELP}")


def elbows_of(text: str) -> list[str]:
    """``up``, ``down`` or both, comma-separated."""
    choices = [part.strip() for part in text.split(",")]
    bad = [part for part in choices if part not in {elbow.value for elbow in Elbow}]
    if bad or not choices:
        raise argparse.ArgumentTypeError(f"{text!r}: the elbow is up or down (or up,down to sweep both)")
    return choices


def add_sweep_parser(commands: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """The `sweep` subcommand's options: those of `simulate`, where the sweepable ones take several values."""
    sweep = commands.add_parser(
        "sweep",
        help="simulate one parameter (or a grid of two) over lists or ranges of values and write a summary CSV",
        description=(
            "Simulate the same reference for each value of one parameter (--gain, --vmax, --h, --l1, --l2, "
            f"--elbow, --dx0, --dy0, --damping or --alpha), all at once. VALUES is {_VALUES_HELP}; the other "
            "options as in `twolink simulate`. Two parameters with several values make a grid: each value of the "
            "first (in the order above) with every value of the second. "
            "Writes one line per run: the value(s), status, samples, stop time, "
            "max and RMS |d|, settling time (from the start to the first sample after which |d| stays below "
            "--tolerance, or max(2% of |d0|, 1e-6 m) without it; nan if it ends above it or the run failed), "
            "final |d| and the largest joint rate (rad/s)."
        ),
    )
    source = sweep.add_argument_group("reference (expressions or a file)")
    source.add_argument("--x", metavar="EXPR", help="x(t) as a formula in t, e.g. '0.6*cos(t)'")
    source.add_argument("--y", metavar="EXPR", help="y(t) as a formula in t, e.g. '0.6*sin(t)'")
    source.add_argument("--tmin", type=float, default=0.0, help="start time in s (default 0)")
    source.add_argument("--tmax", type=float, help="end time in s (needed with --x/--y)")
    source.add_argument("--h", type=values_of, metavar="VALUES", help="time step(s) in s (default 0.001)")
    source.add_argument("--reference", metavar="CSV", help="reference file with header t,x,y")
    arm = sweep.add_argument_group("arm and controller (VALUES: one value, or the values swept)")
    arm.add_argument("--l1", type=values_of, default=[1.0], metavar="VALUES", help="length of link 1 in m (1)")
    arm.add_argument("--l2", type=values_of, default=[0.8], metavar="VALUES", help="length of link 2 in m (0.8)")
    arm.add_argument("--vmax", type=values_of, default=[100.0], metavar="VALUES", help="speed limit in m/s (100)")
    arm.add_argument(
        "--gain", type=values_of, default=[DEFAULT_GAIN], metavar="VALUES", help=f"gain K in 1/s ({DEFAULT_GAIN:g})"
    )
    arm.add_argument("--solver", choices=[solver.value for solver in Solver], default=Solver.RK4.value)
    arm.add_argument("--elbow", type=elbows_of, default=[Elbow.UP.value], metavar="up|down|up,down")
    arm.add_argument("--dx0", type=values_of, metavar="VALUES", help="start offset along x in m (default 0)")
    arm.add_argument("--dy0", type=values_of, metavar="VALUES", help="start offset along y in m (default 0)")
    arm.add_argument(
        "--law",
        metavar="LAW",
        help="control law of every run: resolved-rate (default), dls:LAMBDA or transpose:ALPHA",
    )
    arm.add_argument(
        "--damping",
        type=values_of,
        metavar="VALUES",
        help="damped least squares with these λ in m (the law: not with --law or --alpha)",
    )
    arm.add_argument(
        "--alpha",
        type=values_of,
        metavar="VALUES",
        help="the Jacobian transpose law with these α (the law: not with --law or --damping)",
    )
    sweep.add_argument(
        "--tolerance",
        type=float,
        metavar="M",
        help="the settling time is the time until |d| stays below M metres (default: 2%% of |d0|, at least 1e-6 m)",
    )
    sweep.add_argument("--out", metavar="CSV", required=True, help="write the summary here, one line per run")
    sweep.add_argument("--runs", metavar="CSV", help="also write every run's samples here (run,t,q1,q2,x,y,dx,dy)")


@dataclass(frozen=True)
class _Plan:
    """The runs of a sweep: the swept parameters (none, one, or two for a grid), their values run by run, and per
    run what simulate_batch takes.

    The references are not kept: a sweep of many values of h would hold them all (exit 4 for
    a MemoryError). Each run has its step and its sample count; :meth:`references` builds a
    slice's references when the slice comes, and only ``built`` (the first one, which also
    checked the formulas) stays for the whole sweep.
    """

    swept: list[str]
    values: list[list[object]]
    arms: list[Arm]
    steps: list[float]
    lengths: list[int]
    vmax: list[float]
    gains: list[float]
    elbows: list[str]
    offsets: list[tuple[float, float]] | None
    laws: list[Law]
    build: Callable[[float], Reference]
    built: dict[float, Reference]

    def references(self, part: range) -> list[Reference]:
        """The references of the runs in ``part``: one per step h, shared by the runs with that step."""
        made = dict(self.built)
        for k in part:
            if self.steps[k] not in made:
                made[self.steps[k]] = self.build(self.steps[k])
        return [made[self.steps[k]] for k in part]


def _plan(args: argparse.Namespace, parser: argparse.ArgumentParser) -> _Plan:
    """What to run; usage mistakes end in ``parser.error`` (exit 2), bad values raise their SimulationError."""
    if args.reference and (args.x or args.y):
        parser.error("give either --reference or --x/--y, not both")
    if not args.reference and not (args.x and args.y and args.tmax is not None):
        parser.error("give --x, --y and --tmax (or --reference FILE)")
    if args.reference and args.h is not None:
        parser.error("--h comes from the reference file: sweep h with --x/--y/--tmax")
    if args.runs and os.path.abspath(file_path(args.runs)) == os.path.abspath(file_path(args.out)):
        parser.error("--out and --runs name the same file: give each its own")
    _check_law_options(args, parser)
    settling_tolerance(args.tolerance)  # ARG_ERROR before any run for a tolerance that is not a positive length
    given = {name: getattr(args, name) for name in SWEPT if getattr(args, name) is not None}
    given.setdefault("h", [0.001])
    swept, count, each = _grid(given, parser)
    if args.reference:
        loaded = Reference.from_csv(args.reference)
        steps, lengths = [loaded.h] * count, [len(loaded)] * count
        built, build = {loaded.h: loaded}, (lambda h: loaded)
    else:
        steps = [float(h) for h in each("h")]  # type: ignore[arg-type]
        # Every step checked (and counted) before any run; the first reference checks the formulas.
        counts = {h: sample_count(args.tmin, args.tmax, h) for h in steps}
        lengths = [counts[h] for h in steps]

        def build(h: float) -> Reference:
            return Reference.from_expression(args.x, args.y, args.tmin, args.tmax, h)

        built = {steps[0]: build(steps[0])}
    offsets = None
    if "dx0" in given or "dy0" in given:
        given.setdefault("dx0", [0.0])
        given.setdefault("dy0", [0.0])
        offsets = list(zip(each("dx0"), each("dy0"), strict=True))
    return _Plan(
        swept,
        [each(name) for name in swept],
        [Arm(l1, l2) for l1, l2 in zip(each("l1"), each("l2"), strict=True)],  # type: ignore[arg-type]
        steps,
        lengths,
        each("vmax"),  # type: ignore[arg-type]
        each("gain"),  # type: ignore[arg-type]
        each("elbow"),  # type: ignore[arg-type]
        offsets,  # type: ignore[arg-type]
        _laws(args.law, {name: each(name) for name in LAW_PARAMETERS if name in given}, count),
        build,
        built,
    )


def _grid(
    given: dict[str, list[object]], parser: argparse.ArgumentParser
) -> tuple[list[str], int, Callable[[str], list[object]]]:
    """The swept parameters (those with several values: none, one, or two for a grid), the number of runs, and
    each option's value run by run (a grid: each value of the first with every value of the second)."""
    swept = [name for name, values in given.items() if len(values) > 1]
    if len(swept) > 2:
        named = ", ".join("--" + name for name in swept[:-1]) + f" and --{swept[-1]}"
        parser.error(f"sweep one or two parameters at a time: {named} have several values")
    sizes = [len(given[name]) for name in swept]
    count = math.prod(sizes)

    def each(name: str) -> list[object]:
        values = given[name]
        if name not in swept:
            return values * count
        if name == swept[0]:
            return [value for value in values for _ in range(count // sizes[0])]
        return values * sizes[0]

    return swept, count, each


def _laws(law: str | None, given: dict[str, list[object]], count: int) -> list[Law]:
    """Each run's law: --law's for all, or one per run from --damping or --alpha; ARG_ERROR names a bad value's run."""
    for name, (kind, _) in LAW_PARAMETERS.items():
        if name in given:
            laws = []
            for k, value in enumerate(given[name]):
                try:
                    laws.append(kind(value))  # type: ignore[arg-type]  # a float, as values_of reads it
                except ArgError as error:
                    where = f"run {k + 1} of {count}: " if count > 1 else ""
                    raise ArgError(f"{where}{error.message}") from None
            return laws
    return [parse_law(law)] * count


def _check_law_options(args: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
    """At most one of --law, --damping and --alpha: the last two each set the law, so with --law (even the same
    law, whose parameter they would override unsaid) or with each other the sweep would not say which law ran."""
    given = [name for name in LAW_PARAMETERS if getattr(args, name) is not None]
    if len(given) > 1:
        parser.error("--damping sweeps λ of damped least squares and --alpha α of the transpose law: give one")
    if given and args.law is not None:
        what = LAW_PARAMETERS[given[0]][1]
        parser.error(f"--{given[0]} gives {what} (it sets the law): leave out --law {args.law}")


def _slices(plan: _Plan, on_terminal: bool) -> list[range]:
    """Runs in slices of at most :data:`SLICE_BYTES` of samples (and twentieths of the runs on a terminal).

    A slice is as many consecutive runs as fit, at the longest run among them: a sweep of h
    from small to large goes in slices of few long runs, then of many short ones.
    """
    count = len(plan.lengths)
    per_sample = _TABLE_BYTES + (_OWN_REFERENCE_BYTES if len(set(plan.steps)) > 1 else 0)
    most = max(1, math.ceil(count / PROGRESS_SLICES)) if on_terminal else count
    slices: list[range] = []
    start, longest = 0, 0
    for k, length in enumerate(plan.lengths):
        longest = max(longest, length)
        if k > start and ((k - start + 1) * longest * per_sample > SLICE_BYTES or k - start == most):
            slices.append(range(start, k))
            start, longest = k, length
    slices.append(range(start, count))
    return slices


def _run_slice(
    plan: _Plan, part: range, solver: str, runs_csv: CsvWriter | None, tolerance: float | None
) -> list[RunSummary]:
    """The runs of one slice: their summaries (and their samples to ``runs_csv``).

    A function of its own so that the slice's references and results are gone when it
    returns, before the next slice builds its own (and reuses the batch's table).
    """
    references = dict(zip(part, plan.references(part), strict=True))
    results: list[RunResult] = []
    # simulate_batch takes one law: the slice goes in runs of one law (a sweep of λ or α, one run each).
    for group in _same_law(plan.laws, part):
        results += simulate_batch(
            [plan.arms[k] for k in group],
            [references[k] for k in group],
            [plan.vmax[k] for k in group],
            [plan.gains[k] for k in group],
            solver,
            [plan.elbows[k] for k in group],
            None if plan.offsets is None else [plan.offsets[k] for k in group],
            law=plan.laws[group[0]],
        )
    summaries = []
    for k, result in zip(part, results, strict=True):
        summaries.append(summarize(result, tolerance))
        if runs_csv is not None:
            runs_csv.write_rows(k + 1, result.columns())
    return summaries


def _same_law(laws: Sequence[Law], part: range) -> list[range]:
    """``part`` cut where the law changes: consecutive runs of one law each."""
    starts = [k for k in part if k == part.start or laws[k] != laws[k - 1]]
    return [range(start, end) for start, end in zip(starts, [*starts[1:], part.stop], strict=True)]


def _run_slices(
    plan: _Plan, args: argparse.Namespace, runs_csv: CsvWriter | None, progress: TextIO | None
) -> list[RunSummary]:
    """Every run of the plan, slice by slice: their summaries (and their samples to ``runs_csv``)."""
    summaries: list[RunSummary] = []
    count = len(plan.lengths)
    try:
        for part in _slices(plan, progress is not None):
            summaries.extend(_run_slice(plan, part, args.solver, runs_csv, args.tolerance))
            if progress is not None:
                progress.write(f"\rtwolink sweep: {len(summaries):,} of {count:,} runs")
                progress.flush()
    finally:
        if progress is not None:
            progress.write("\n")  # an interrupted sweep's message goes below the progress line too
        release_spare_memory()  # the slices' shared table: nothing stays once the sweep is written
    return summaries


def _value_text(name: str, value: object) -> str:
    """A swept value as the summary writes it: the elbow as its word, a number at full precision."""
    return str(value) if name == "elbow" else repr(value)


def _write_summary(target: AtomicTextFile, plan: _Plan, summaries: Sequence[RunSummary]) -> None:
    """The summary CSV into ``target``: ``run``, the swept parameter(s), then :data:`SUMMARY_COLUMNS`."""
    header = ["run", *plan.swept, *SUMMARY_COLUMNS]
    target.write(",".join(header) + "\n")
    for k, summary in enumerate(summaries):
        values = [_value_text(name, column[k]) for name, column in zip(plan.swept, plan.values, strict=True)]
        target.write(",".join([str(k + 1), *values, *summary.row()]) + "\n")


def run_sweep(args: argparse.Namespace, parser: argparse.ArgumentParser, written: list[Path] | None = None) -> int:
    """`twolink sweep`: 0 when every run ends ok, 3 when one failed or a value is refused (as `simulate`).

    The summary and the runs CSV are committed together (:func:`core.atomic.commit_together`):
    both files, or neither when anything fails (or Ctrl-C comes) before both are complete.
    Their targets are checked before any run. ``written`` gets the paths written.
    """
    started = time.perf_counter()
    try:
        plan = _plan(args, parser)
        summary_file = AtomicTextFile(args.out, "summary CSV")
        files = [summary_file]
        try:
            runs_csv = CsvWriter(args.runs) if args.runs else None
            if runs_csv is not None:
                files.append(runs_csv.file)
            progress = sys.stderr if sys.stderr.isatty() else None
            summaries = _run_slices(plan, args, runs_csv, progress)
            _write_summary(summary_file, plan, summaries)
            paths = commit_together(files)
            if written is not None:
                written.extend(paths)
        finally:
            for file in files:
                file.abort()  # nothing once committed; a failed sweep leaves no temporary file
    except SimulationError as error:
        print(f"twolink: {error.code}: {error.message}", file=sys.stderr)
        return 3
    return _report(plan, summaries, time.perf_counter() - started)


def _report(plan: _Plan, summaries: Sequence[RunSummary], elapsed: float) -> int:
    """The lines a sweep prints: a count of statuses and the range of max |d|; the first failure on stderr."""
    statuses: dict[str, int] = {}
    for summary in summaries:
        statuses[str(summary.status)] = statuses.get(str(summary.status), 0) + 1
    said = ", ".join(f"{number} {status}" for status, number in statuses.items())
    errors = [summary.max_error for summary in summaries if summary.samples]
    spread = f"; max |d| {min(errors):.3g} to {max(errors):.3g} m" if errors else ""
    what = f" of {' × '.join(plan.swept)}" if plan.swept else ""
    print(f"{len(summaries)} runs{what}: {said}{spread}; {elapsed * 1e3:.1f} ms")
    failed = [k for k, summary in enumerate(summaries) if summary.status.failed]
    if not failed:
        return 0
    first = failed[0]
    settings = ", ".join(f"{name} = {column[first]}" for name, column in zip(plan.swept, plan.values, strict=True))
    value = f" ({settings})" if settings else ""
    print(
        f"twolink: {len(failed)} of {len(summaries)} runs failed, the first run {first + 1}{value} with "
        f"{summaries[first].status} (the status column of the summary says which).",
        file=sys.stderr,
    )
    return 3
