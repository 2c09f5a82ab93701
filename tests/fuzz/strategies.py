"""Shared hypothesis strategies for the fuzz tests: hostile values of every kind, and small valid arms, paths and steps."""

from __future__ import annotations

import copy
import math
import numbers
import os
from typing import Any

import numpy as np
from hypothesis import Phase, settings
from hypothesis import strategies as st

from core import Arm, Reference

HUGE_INT = 10**400
#: Shrinking a failure to a minimal example takes minutes here (many distinct bugs, each shrunk): off by default so
#: the directory runs in seconds; ``TWOLINK_FUZZ_SHRINK=1`` turns it on to get minimal failing examples.
SHRINK = os.environ.get("TWOLINK_FUZZ_SHRINK", "") == "1"
_PHASES = tuple(Phase) if SHRINK else (Phase.explicit, Phase.generate, Phase.target)
#: The profiles of the fuzz tests, chosen by ``TWOLINK_FUZZ_PROFILE``. Both: no deadline (a slow first call is no
#: finding) and no example database (only Hypothesis's own caches go to ``.hypothesis/``, which git ignores).
#:
#: * ``ci`` (the default, what ``make test`` runs): derandomized, so every run of the suite tries the same
#:   examples and a failure in CI is the same failure on any machine; each test's own example count.
#: * ``deep``: random examples, :data:`DEEP_FACTOR` times as many, for a hunt before a release.
PROFILES = ("ci", "deep")
DEEP_FACTOR = 50
settings.register_profile("twolink-fuzz-ci", deadline=None, database=None, derandomize=True, phases=_PHASES)
settings.register_profile("twolink-fuzz-deep", deadline=None, database=None, derandomize=False, phases=_PHASES)
PROFILE = os.environ.get("TWOLINK_FUZZ_PROFILE", "ci")
if PROFILE not in PROFILES:
    raise ValueError(f"TWOLINK_FUZZ_PROFILE must be one of {', '.join(PROFILES)}, not {PROFILE!r}")


def fuzz_settings(max_examples: int, **options: Any) -> settings:
    """The settings of one fuzz test: its profile's (see :data:`PROFILES`) with its own count of examples."""
    scale = DEEP_FACTOR if PROFILE == "deep" else 1
    return settings(settings.get_profile(f"twolink-fuzz-{PROFILE}"), max_examples=max_examples * scale, **options)


#: Numbers at the edges of what a float (or a Python int) can hold, and the usual suspects.
SPECIAL_NUMBERS: tuple[Any, ...] = (
    HUGE_INT,
    -HUGE_INT,
    math.nan,
    math.inf,
    -math.inf,
    1e-320,
    5e-324,
    -5e-324,
    1e300,
    -1e300,
    1.7976931348623157e308,
    -1.7976931348623157e308,
    0,
    0.0,
    -0.0,
    -1,
    -2.5,
    2**63,
    2**64 + 1,
    np.float64(math.nan),
    np.float64(math.inf),
    np.float32(1.5),
    np.float32(3e38),
    np.int64(-1),
    np.int64(2**62),
    np.uint8(255),
    np.bool_(True),
)

#: Things that are not numbers at all (or only look like one).
ODD_SCALARS: tuple[Any, ...] = (
    "1",
    "nan",
    "inf",
    "",
    " ",
    "rk4",
    "euler",
    "up",
    "down",
    "stop",
    "follow",
    "OFFLINE_GIVEN",
    "NO_PLOT",
    "0.6*cos(t)",
    "a\x00b",
    "\x00",
    "\ufeff",
    None,
    b"1",
    b"",
    b"\x00",
    True,
    False,
    1j,
    complex(math.nan, 1.0),
    (),
    (1.0, 2.0),
    [],
    [1.0],
    [[1.0]],
    [1, [2, [3, [4]]]],
    [math.nan, 1.0],
    [None],
    ["1", "2"],
    {},
    {"a": 1},
    {1.0},
    Ellipsis,
)

DTYPES = ("float64", "float32", "int64", "uint8", "bool", "object", "<U3", "complex128")
SHAPES: tuple[tuple[int, ...], ...] = ((), (0,), (1,), (2,), (3,), (5,), (2, 2), (0, 3), (3, 1), (1, 3), (2, 7))


def _elements(dtype: str) -> st.SearchStrategy[Any]:
    if dtype in ("float64", "float32"):
        return st.one_of(st.floats(width=32 if dtype == "float32" else 64), st.floats(-2.0, 2.0))
    if dtype == "int64":
        return st.integers(-(2**63), 2**63 - 1)
    if dtype == "uint8":
        return st.integers(0, 255)
    if dtype == "bool":
        return st.booleans()
    if dtype == "<U3":
        return st.one_of(st.sampled_from(["1", "0.5", "nan", "inf", "", "a", "-1"]), st.text(max_size=3))
    if dtype == "complex128":
        return st.complex_numbers(allow_nan=True, allow_infinity=True)
    return st.one_of(st.floats(), st.none(), st.text(max_size=3), st.integers(), st.just(HUGE_INT))


@st.composite
def numpy_arrays(draw: st.DrawFn) -> np.ndarray:
    """An array of any of :data:`DTYPES` and :data:`SHAPES` (0-d, empty and 2-D included)."""
    dtype = draw(st.sampled_from(DTYPES))
    shape = draw(st.sampled_from(SHAPES))
    size = math.prod(shape)
    items = draw(st.lists(_elements(dtype), min_size=size, max_size=size))
    array = np.empty(size, dtype=dtype)
    for index, item in enumerate(items):
        array[index] = item
    return array.reshape(shape)


def _fresh(value: Any) -> Any:
    """A copy, so no test run can change a value another run will get."""
    return copy.deepcopy(value)


#: Any hostile value: special numbers, non-numbers, arrays of any dtype and shape, nested lists.
bad_values: st.SearchStrategy[Any] = st.one_of(
    st.sampled_from(SPECIAL_NUMBERS).map(_fresh),
    st.sampled_from(ODD_SCALARS).map(_fresh),
    numpy_arrays(),
    st.floats(),
    st.integers(),
    st.text(max_size=6),
    st.binary(max_size=4),
    st.recursive(
        st.one_of(st.floats(), st.integers(), st.none(), st.text(max_size=2)), lambda inner: st.lists(inner, max_size=3)
    ),
)


def _relative(value: Any) -> Any:
    """A text path made relative and kept inside the working folder (the tests run as root in a scratch folder)."""
    if isinstance(value, str):
        value = value.lstrip("/").replace("..", "__")
    return value


#: Paths to write that are not usable: text ones are relative (the fuzz tests run in a scratch folder).
bad_write_paths: st.SearchStrategy[Any] = st.one_of(
    st.sampled_from(["", "\x00", "a\x00b.csv", "missing-folder/file.csv", ".", "sub/"]),
    bad_values.map(_relative),
)
#: Paths to read that are not readable files: missing, folders, empty, NUL bytes, non-text.
bad_paths: st.SearchStrategy[Any] = st.one_of(
    st.sampled_from(["/nonexistent-folder-xyz/file.csv", "/", "/dev/null", "/proc", "/etc/shadow-none"]),
    bad_write_paths,
)


@st.composite
def arguments(
    draw: st.DrawFn,
    valid: dict[str, st.SearchStrategy[Any]],
    max_bad: int = 2,
    bad: st.SearchStrategy[Any] = bad_values,
) -> dict[str, Any]:
    """Valid keyword arguments with up to ``max_bad`` of them replaced by hostile values (shrinks to all valid)."""
    corrupted = draw(st.sets(st.sampled_from(sorted(valid)), max_size=max_bad))
    return {name: draw(bad if name in corrupted else strategy) for name, strategy in valid.items()}


# --------------------------------------------------------------------------- valid values
lengths = st.floats(0.2, 2.0)
steps = st.floats(0.005, 0.05)
speeds = st.floats(0.5, 20.0)
gains = st.floats(0.1, 50.0)
solvers = st.sampled_from(["rk4", "euler"])
elbows = st.sampled_from(["up", "down"])
edges = st.sampled_from(["stop", "follow"])
modes = st.sampled_from(["OFFLINE_GIVEN", "OFFLINE_MANUAL"])
times = st.floats(-2.0, 2.0)
arms = st.builds(Arm, lengths, lengths)


def ring_point(arm: Arm, u: float, angle: float) -> tuple[float, float]:
    """The point at the share ``u`` (0..1) of the way across the reachable ring, at ``angle``."""
    r = arm.inner_radius + u * (arm.outer_radius - arm.inner_radius)
    return r * math.cos(angle), r * math.sin(angle)


@st.composite
def paths(draw: st.DrawFn, arm: Arm, min_size: int = 1, max_size: int = 40) -> tuple[list[float], list[float]]:
    """A small wobbly path, mostly inside the ring of ``arm`` (sometimes grazing or leaving it)."""
    n = draw(st.integers(min_size, max_size))
    u0 = draw(st.floats(0.05, 0.95))
    a0 = draw(st.floats(-math.pi, math.pi))
    du = draw(st.floats(-0.05, 0.05))
    da = draw(st.floats(-0.1, 0.1))
    points = [ring_point(arm, u0 + k * du, a0 + k * da) for k in range(n)]
    return [p[0] for p in points], [p[1] for p in points]


@st.composite
def references(draw: st.DrawFn, arm: Arm, max_size: int = 40) -> Reference:
    """A small valid reference (a few dozen samples) around the ring of ``arm``."""
    xs, ys = draw(paths(arm, max_size=max_size))
    return Reference.from_samples(xs, ys, draw(steps), tmin=draw(times))


# --------------------------------------------------------------------------- expressions
_ATOMS = ("t", "pi", "e", "1", "0.5", "-1", "0", "1e400", "1e-320", "9**9**9", "10**400", "0x" + "f" * 300, "t^2")
_UNARY_FUNCTIONS = ("sin", "cos", "tan", "exp", "log", "sqrt", "abs", "sign", "floor", "round", "arcsin", "cosh")
_BINARY_FUNCTIONS = ("hypot", "mod", "minimum", "max", "arctan2", "heaviside")
_OPERATORS = ("+", "-", "*", "/", "**", "%", "^", "<", "<=", "==", "!=", "//", "&", "@")
ODD_EXPRESSIONS = (
    "",
    " ",
    "\x00",
    "t\x00",
    "\ud800",
    "import os",
    "__import__('os')",
    "lambda: 0",
    "t.real",
    "t[0]",
    "[t]",
    "(t, t)",
    "t if t else t",
    "'a'",
    "1j",
    "True",
    "x",
    "sin",
    "sin(t, t)",
    "where(t)",
    "where(t > 0, t, 'a')",
    "clip(t, 1, 0)",
    "sin(t)(t)",
    "sin(*t)",
    "sin(x=t)",
    "(" * 300 + "t" + ")" * 300,
    "-" * 1500 + "t",
    "+".join(["t"] * 900),
    "t" * 2001,
    "1" + "0" * 1500,
    "t ** -1",
    "1/0",
    "0/0",
    "log(0)",
    "sqrt(-1)",
    "exp(1000*t)",
    "t < t < t",
    "where(t > 0, 1, 2)",
    "round(pi)",
    "0.6*cos(t)",
    "0.6*sin(t)",
)


def _composite_expressions(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    return st.one_of(
        st.tuples(inner, st.sampled_from(_OPERATORS), inner).map(lambda p: f"({p[0]}){p[1]}({p[2]})"),
        st.tuples(st.sampled_from(_UNARY_FUNCTIONS), inner).map(lambda p: f"{p[0]}({p[1]})"),
        st.tuples(st.sampled_from(_BINARY_FUNCTIONS), inner, inner).map(lambda p: f"{p[0]}({p[1]}, {p[2]})"),
        st.tuples(inner, inner, inner).map(lambda p: f"where({p[0]}, {p[1]}, {p[2]})"),
        inner.map(lambda p: f"-({p})"),
    )


#: Formulas in t: grammatical nonsense, forbidden syntax, overflows, and random text.
expressions: st.SearchStrategy[Any] = st.one_of(
    st.recursive(st.sampled_from(_ATOMS), _composite_expressions, max_leaves=6),
    st.sampled_from(ODD_EXPRESSIONS),
    st.text(max_size=12),
)

#: A formula that gives a small curve inside a ring of inner radius <= 0.9 and outer >= 1.2 (for l1 = 1, l2 = 0.8 and
#: the like), so runs from them go deep.
good_x_expressions = st.sampled_from(["0.6*cos(t)", "1.0 + 0.1*t", "cos(t)", "0.9"])
good_y_expressions = st.sampled_from(["0.6*sin(t)", "0.1*t", "sin(t)", "0.2"])


def is_real(value: object) -> bool:
    """True for a real number that is not a bool (what the core takes as a number)."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def tame(value: Any, low: float = 1e-3, tiny: float = 1e-300) -> Any:
    """``value``, unless it is a usable step (or speed) between ``tiny`` and ``low``: then ``low``.

    A bad-but-valid step such as 1e-7 makes a run of millions of samples, under the core's cap of 10,000,000:
    seconds per example that test nothing a step of 5e-324 (a run far over the cap, refused at once) does not.
    Every hostile value (non-numbers, NaN, inf, 0, negatives, 5e-324, 1e300, huge ints) is kept.
    """
    try:
        number = float(value) if is_real(value) else math.nan
    except OverflowError:
        return value
    return low if tiny < number < low else value
