"""The control law's terms at one sample: the feed-forward ẋ*, the correction −Kδ, the tip velocity the law gives,
and the manipulability ellipse.

Every law (:mod:`core.law`) starts from the command ``u = ẋ* − K (x(q) − x*)`` and turns it into
joint rates its own way. At a sample, :class:`LawTerms` holds the two tip velocities the
command adds up, the tip velocity ``J q̇`` the run's law makes of it (``u`` itself under
resolved rate, ``J Jᵀ (J Jᵀ + λ² I)⁻¹ u`` under damped least squares, ``α J Jᵀ u`` under the
transpose law), and the ellipse of J Jᵀ: the tip velocities reachable with a joint speed of
1 rad/s, whose semi-axes are the singular values of J along the eigenvectors of J Jᵀ. Near a
singular pose the ellipse flattens; at one it is a segment.

:func:`law_terms_at` reads a run's own samples and parameters and feeds forward what the
simulator fed: the forward difference of x* (the backward one at the last sample), clipped
to ±vmax and taken towards the nearest reachable point as a live run's edge policy says.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core.arm import Arm
from core.checks import finite_number, positive_number, shown, whole_number
from core.errors import ArgError
from core.law import Law, ResolvedRate, parse_law
from core.live import LiveSimulator, edge_rate, nearest_reachable
from core.reference import Reference
from core.results import RunResult
from core.simulator import Simulator
from core.vocabulary import EdgePolicy, FloatArray, Mode

#: Points of the closed polyline :meth:`LawTerms.ellipse` returns (the first repeated at the end).
ELLIPSE_POINTS = 97
#: The most points :meth:`LawTerms.ellipse` draws: far more than a screen shows, and a few megabytes.
MAX_ELLIPSE_POINTS = 100_000
#: The window draws each velocity as where it would move the tip in this time: 1 m/s is 0.5 m, under a
#: third of the default reach, and the 0.6 m/s of the report's circle still reads at a glance.
ARROW_SECONDS = 0.5
#: The window draws the ellipse as where joint moves of this size take the tip (1 rad/s for 0.2 s): about
#: a tenth of the reach across at its widest, so it stays a mark at the tip and not a second ring.
ELLIPSE_RADIANS = 0.2
Vector = tuple[float, float]


@dataclass(frozen=True)
class LawTerms:
    """The law at one sample. Velocities in m/s; the ellipse's semi-axes in m/s per rad/s of joint speed.

    ``major_axis`` and ``minor_axis`` are unit vectors (``minor_axis`` is ``major_axis``
    turned by +90°); ``semi_axes`` is ``(σ1, σ2)`` with ``σ1 >= σ2 >= 0``, the singular values
    of J, so ``σ1 σ2 = l1 l2 |sin q2|`` and ``σ1² + σ2²`` is the sum of J's squared entries.
    ``tip_velocity`` is ``J q̇`` with the rate ``law`` asks for there (NaN where it is not defined:
    resolved rate at a singular pose, or a run whose law is not recorded).
    """

    tip: Vector
    feed_forward: Vector
    correction: Vector
    semi_axes: Vector
    major_axis: Vector
    minor_axis: Vector
    tip_velocity: Vector = (math.nan, math.nan)
    law: Law | None = None
    """The run's law (``None``: not recorded, and ``tip_velocity`` is NaN)."""

    @property
    def command(self) -> Vector:
        """The tip velocity the law asks for, ``ẋ* − Kδ`` (m/s)."""
        return self.feed_forward[0] + self.correction[0], self.feed_forward[1] + self.correction[1]

    def ellipse(self, radians: float, points: int = ELLIPSE_POINTS) -> tuple[FloatArray, FloatArray]:
        """The ellipse around the tip as a closed polyline: where joint moves of ``|Δq| = radians`` take the tip.

        That is the tip velocities of 1 rad/s of joint speed, times ``radians`` seconds (to first order in Δq).
        """
        radians = finite_number("radians", radians)
        count = whole_number("points", points, at_least=3)
        if count > MAX_ELLIPSE_POINTS:  # each point costs memory: a huge count would allocate terabytes
            raise ArgError(f"points must be at most {MAX_ELLIPSE_POINTS:,}, found {shown(count)}: draw fewer points.")
        angle = np.linspace(0.0, 2.0 * math.pi, count)
        major = radians * self.semi_axes[0] * np.cos(angle)
        minor = radians * self.semi_axes[1] * np.sin(angle)
        xs: FloatArray = self.tip[0] + major * self.major_axis[0] + minor * self.minor_axis[0]
        ys: FloatArray = self.tip[1] + major * self.major_axis[1] + minor * self.minor_axis[1]
        return xs, ys


def _ellipse_axes(arm: Arm, q1: float, q2: float) -> tuple[Vector, Vector, Vector]:
    """``(σ1, σ2)``, the major and the minor axis of J Jᵀ at ``(q1, q2)``, from the singular value decomposition of J."""
    left, singular, _ = np.linalg.svd(arm.jacobian(q1, q2))
    ux, uy = float(left[0, 0]), float(left[1, 0])
    # The direction of an axis has no sign: one is chosen so that the same pose always draws the same.
    if ux < 0.0 or (ux == 0.0 and uy < 0.0):
        ux, uy = -ux, -uy
    return (float(singular[0]), float(singular[1])), (ux, uy), (-uy, ux)


def _tip_velocity(
    arm: Arm, law: Law | None, at_edge: bool, q: Vector, goal: Vector, feed: Vector, gain: float
) -> Vector:
    """``J q̇`` with the rate ``law`` asks for at ``q`` (``at_edge``: resolved rate as a live run following the edge
    steps it, damped); NaN where the law is not defined or not known."""
    if law is None:
        return math.nan, math.nan
    with np.errstate(all="ignore"):  # a huge gain overflows: NaN, not a warning
        if at_edge:
            rate = np.array(edge_rate(arm, gain)(*q, *goal, *feed))
        else:
            rate = law.rate(arm, np.array(q), np.array(goal), np.array(feed), gain)
        velocity = arm.jacobian(*q) @ rate
    return float(velocity[0]), float(velocity[1])


def _terms(
    arm: Arm, q: Vector, tip: Vector, error: Vector, feed: Vector, gain: float, law: Law | None, at_edge: bool = False
) -> LawTerms:
    """The terms at pose ``q``: ``error`` is δ from the point the law steers to (``tip − error``)."""
    semi_axes, major, minor = _ellipse_axes(arm, *q)
    goal = tip[0] - error[0], tip[1] - error[1]
    velocity = _tip_velocity(arm, law, at_edge, q, goal, feed, gain)
    return LawTerms(tip, feed, (-gain * error[0], -gain * error[1]), semi_axes, major, minor, velocity, law)


def law_terms(
    arm: Arm,
    q1: float,
    q2: float,
    x_ref: float,
    y_ref: float,
    vx_ref: float,
    vy_ref: float,
    gain: float,
    law: Law | str | None = None,
) -> LawTerms:
    """The law's terms with the arm at ``(q1, q2)``, the reference at ``(x_ref, y_ref)`` moving at ``(vx_ref, vy_ref)``,
    under ``law`` (resolved rate by default).

    Example:
        >>> terms = law_terms(Arm(1.0, 1.0), 0.0, math.pi / 2, 1.0, 0.9, 0.5, 0.0, gain=10.0)
        >>> terms.tip, terms.feed_forward, [round(c, 9) for c in terms.correction]
        ((1.0, 1.0), (0.5, 0.0), [-0.0, -1.0])
        >>> [round(c, 9) for c in terms.tip_velocity]  # resolved rate: the tip moves at u = ẋ* − Kδ
        [0.5, -1.0]
    """
    if not isinstance(arm, Arm):
        raise ArgError(f"arm must be an Arm, got {type(arm).__name__}.")
    q1, q2 = finite_number("q1", q1), finite_number("q2", q2)
    goal = finite_number("x_ref", x_ref), finite_number("y_ref", y_ref)
    feed = finite_number("vx_ref", vx_ref), finite_number("vy_ref", vy_ref)
    gain = positive_number("gain", gain, "1/s")
    tip = arm.forward(q1, q2)
    return _terms(arm, (q1, q2), tip, (tip[0] - goal[0], tip[1] - goal[1]), feed, gain, parse_law(law))


def _run_parameters(result: RunResult) -> tuple[Arm, float, float]:
    """The arm, gain and step ``result`` was computed with; ARG_ERROR when it does not record them."""
    # RunResult checked each (core.checks): a number is the simulator's value, NaN one the run does not record.
    live = result.mode is Mode.LIVE  # a live run's feed-forward is clipped to ±vmax
    values = (result.l1, result.l2, result.gain, result.h) + ((result.vmax,) if live else ())
    if any(math.isnan(value) for value in values):
        vmax = f", vmax={result.vmax:g}" if live else ""
        raise ArgError(
            f"The law's terms need the run's l1, l2, gain, h{' and vmax' if live else ''}, and this run does not "
            f"record them all (l1={result.l1:g}, l2={result.l2:g}, gain={result.gain:g}, h={result.h:g}{vmax}): "
            "a results CSV keeps the samples only; open the session it came from, or run it again."
        )
    return Arm(result.l1, result.l2), result.gain, result.h


def _sample_index(index: object, count: int) -> int:
    """``index`` as a sample of ``count`` (negative ones from the end, as Python's), else ARG_ERROR."""
    number = whole_number("index", index)
    if count == 0:
        raise ArgError("This run has no samples: there are no law's terms to show.")
    if not -count <= number < count:
        raise ArgError(f"index must be a sample of the run, -{count} to {count - 1}, found {shown(number)}.")
    return number % count


def _live_goal(arm: Arm, edge: EdgePolicy | None, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """What a live run steers towards from its recorded x*: the nearest reachable point with edge "follow"."""
    return nearest_reachable(arm, x, y) if edge is EdgePolicy.FOLLOW else (x, y)


def law_terms_at(result: RunResult, index: int) -> LawTerms:
    """The law's terms at sample ``index`` of ``result`` (``-1``: the last), with the feed-forward the simulator used.

    The reference speed is the forward difference of the run's ``x_ref, y_ref`` columns
    (:func:`core.reference.forward_difference`: backward at the last sample, 0 for a single
    sample); a live run's is clipped to ±vmax, towards the nearest reachable point with edge
    "follow", as :class:`core.LiveSimulator` feeds it. ARG_ERROR for a run without its
    parameters (a results CSV) or an index that is not one of its samples.
    """
    if not isinstance(result, RunResult):
        raise ArgError(f"law_terms_at needs a RunResult, got {type(result).__name__}.")
    arm, gain, h = _run_parameters(result)
    count = len(result)
    j = _sample_index(index, count)
    # The two samples of the difference: j and the next, or the previous and j at the last sample.
    pair = [j] if count == 1 else [j, j + 1] if j + 1 < count else [j - 1, j]
    x_ref = result.x[pair] - result.dx[pair]
    y_ref = result.y[pair] - result.dy[pair]
    live = result.mode is Mode.LIVE
    x_goal, y_goal = _live_goal(arm, result.edge, x_ref, y_ref) if live else (x_ref, y_ref)
    feed = (0.0, 0.0)
    if count > 1:
        with np.errstate(over="ignore"):
            vx, vy = (x_goal[1] - x_goal[0]) / h, (y_goal[1] - y_goal[0]) / h
        if live:
            vx, vy = np.clip(vx, -result.vmax, result.vmax), np.clip(vy, -result.vmax, result.vmax)
        feed = float(vx), float(vy)
    tip = float(result.x[j]), float(result.y[j])
    follow = live and result.edge is EdgePolicy.FOLLOW
    if follow:
        at = pair.index(j)
        error = tip[0] - float(x_goal[at]), tip[1] - float(y_goal[at])
    else:
        error = float(result.dx[j]), float(result.dy[j])  # δ as recorded: −Kδ is −gain times it exactly
    q = float(result.q1[j]), float(result.q2[j])
    return _terms(arm, q, tip, error, feed, gain, result.law, follow and isinstance(result.law, ResolvedRate))


def latest_law_terms(simulator: Simulator | LiveSimulator) -> LawTerms | None:
    """The law's terms at the latest sample of a run being computed (``None`` before its first sample).

    An offline run feeds forward its reference's speed at that sample (the step it takes
    next). A live run's next step waits for the cursor, so its latest step's is shown: the
    backward difference of the last two samples of x*, clipped to ±vmax, as it fed them.
    """
    if isinstance(simulator, Simulator):
        return _latest_offline(simulator)
    if not isinstance(simulator, LiveSimulator):
        raise ArgError(f"latest_law_terms needs a Simulator or a LiveSimulator, got {type(simulator).__name__}.")
    count = len(simulator)
    if count == 0:
        return None
    rows = simulator.rows(max(0, count - 2), count)
    x_goal, y_goal = _live_goal(simulator.arm, simulator.edge, rows[:, 3] - rows[:, 5], rows[:, 4] - rows[:, 6])
    feed = (0.0, 0.0)
    if len(rows) == 2:
        vmax, h = simulator.vmax, simulator.h
        with np.errstate(over="ignore"):
            feed = (
                float(np.clip((x_goal[1] - x_goal[0]) / h, -vmax, vmax)),
                float(np.clip((y_goal[1] - y_goal[0]) / h, -vmax, vmax)),
            )
    last = rows[-1]
    tip = float(last[3]), float(last[4])
    if simulator.edge is EdgePolicy.FOLLOW:
        error = tip[0] - float(x_goal[-1]), tip[1] - float(y_goal[-1])
    else:
        error = float(last[5]), float(last[6])
    at_edge = simulator.edge is EdgePolicy.FOLLOW and isinstance(simulator.law, ResolvedRate)
    q = float(last[1]), float(last[2])
    return _terms(simulator.arm, q, tip, error, feed, simulator.gain, simulator.law, at_edge)


def _latest_offline(simulator: Simulator) -> LawTerms | None:
    count = len(simulator)
    if count == 0:
        return None
    j = count - 1
    row = simulator.rows(j, count)[0]
    reference: Reference = simulator.reference
    feed = float(reference.vx[j]), float(reference.vy[j])
    tip = float(row[3]), float(row[4])
    q = float(row[1]), float(row[2])
    return _terms(simulator.arm, q, tip, (float(row[5]), float(row[6])), feed, simulator.gain, simulator.law)
