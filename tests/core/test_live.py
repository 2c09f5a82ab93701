"""Live runs (mode 3) driven by scripted pushes: tracking, saturation, leaving the ring, determinism, memory."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

import numpy as np
import pytest

from core import (
    COLUMNS,
    ArgError,
    FirstPointNotReachableError,
    InfiniteSignalError,
    LiveSimulator,
    PointNotReachableError,
    RunResult,
    SingularConfigurationError,
    UnstableIntegrationError,
)
from tests.common import ARM

FRAME = 1.0 / 60.0  # the GUI pushes a cursor sample per frame


def circle(t: float) -> tuple[float, float]:
    """A slow cursor path inside the ring: speed 0.3 m/s."""
    return 1.0 + 0.3 * math.cos(t) - 0.3, 0.3 * math.sin(t)


def run_pushes(
    pushes: Iterable[tuple[float, float, float]],
    advance: Callable[[LiveSimulator, float, int], None] | None = None,
    **options: object,
) -> RunResult:
    """Start at the first push, push the rest, calling ``advance(live, t, index)`` after each."""
    settings = {"vmax": 1.0, "h": 0.001}
    settings.update(options)
    live = LiveSimulator(ARM, **settings)  # type: ignore[arg-type]
    pushes = list(pushes)
    live.start(*pushes[0])
    for index, sample in enumerate(pushes[1:]):
        live.push(*sample)
        if advance is not None:
            advance(live, sample[0], index)
    return live.finish()


def frames(seconds: float) -> list[tuple[float, float, float]]:
    return [(k * FRAME, *circle(k * FRAME)) for k in range(int(round(seconds / FRAME)) + 1)]


def test_start_places_the_arm_with_zero_error() -> None:
    live = LiveSimulator(ARM, vmax=1.0, h=0.001, elbow="down")
    assert not live.started
    live.start(2.0, 1.2, 0.3)
    assert live.started and len(live) == 1 and live.time == 2.0
    t, q1, q2, x, y, dx, dy = live.latest()
    assert (q1, q2) == ARM.inverse(1.2, 0.3, "down")
    assert t == 2.0 and abs(dx) < 1e-15 and abs(dy) < 1e-15


def test_smooth_pushes_are_tracked_on_the_h_grid() -> None:
    result = run_pushes(frames(2.0), lambda live, t, index: live.advance_to(t))
    assert result.ok and result.mode == "ONLINE"
    assert len(result) == 2001
    np.testing.assert_allclose(np.diff(result.t), 0.001, rtol=1e-9)
    assert result.max_error < 1e-6
    assert np.all(np.isfinite(result.columns()))


def test_advance_never_passes_the_last_pushed_sample() -> None:
    live = LiveSimulator(ARM, vmax=1.0, h=0.001)
    live.start(0.0, 1.0, 0.0)
    live.push(0.5, 1.1, 0.0)
    count = live.advance_to(10.0)
    assert count == len(live) == 501
    assert live.time == pytest.approx(0.5)
    assert live.advance_to(0.2) == 501  # going back in time does nothing


def jump_pushes() -> list[tuple[float, float, float]]:
    """The cursor rests for 0.2 s, jumps 0.58 m within one frame (about 35 m/s), then rests for 1.8 s."""
    pushes = []
    for k in range(121):
        t = k * FRAME
        pushes.append((t, 1.0, 0.0) if t <= 0.2 + 1e-12 else (t, 0.5, 0.3))
    return pushes


def test_too_fast_jump_saturates_lags_and_converges() -> None:
    h, vmax, gain = 0.001, 1.0, 10.0
    result = run_pushes(jump_pushes(), lambda live, t, index: live.advance_to(t), vmax=vmax, h=h)
    assert result.ok
    jump_end = int(np.searchsorted(result.t, 0.2 + FRAME))
    # The feed-forward is clipped to vmax, so the arm falls far behind the cursor...
    assert result.error_norm[jump_end] > 0.4
    # ...and its tip moves at most at vmax plus what K adds back: xdot = clip(xdot*) - K (x - x*).
    vx, vy = np.diff(result.x) / h, np.diff(result.y) / h
    bound_x = vmax + gain * np.maximum(np.abs(result.dx[:-1]), np.abs(result.dx[1:]))
    bound_y = vmax + gain * np.maximum(np.abs(result.dy[:-1]), np.abs(result.dy[1:]))
    assert np.all(np.abs(vx) <= bound_x * (1 + 1e-6))
    assert np.all(np.abs(vy) <= bound_y * (1 + 1e-6))
    assert np.max(np.hypot(vx, vy)) < 10.0  # the cursor itself moved at ~35 m/s
    # Then K pulls it back onto the resting cursor.
    assert result.error_norm[-1] < 1e-5
    assert np.all(np.isfinite(result.columns()))


def test_same_jump_without_saturation_is_followed() -> None:
    result = run_pushes(jump_pushes(), lambda live, t, index: live.advance_to(t), vmax=100.0)
    assert result.ok and result.max_error < 1e-6


def test_cursor_leaving_the_ring_stops_with_the_partial_run() -> None:
    live = LiveSimulator(ARM, vmax=10.0, h=0.001)
    live.start(0.0, 1.0, 0.0)
    live.push(0.1, 1.5, 0.0)
    assert live.advance_to(0.1) == 101
    live.push(0.2, 2.5, 0.0)  # crosses r = 1.8 at t = 0.13
    with pytest.raises(PointNotReachableError, match="left the reachable ring") as caught:
        live.advance_to(0.2)
    partial = caught.value.partial
    assert partial is not None and partial.status == "POINT_NOT_REACHABLE_ERROR"
    assert len(partial) == 130  # t = 0 .. 0.129: every reachable sample is kept
    assert partial.t[-1] == pytest.approx(0.129)
    assert np.all(np.isfinite(partial.columns()))
    assert np.all(np.hypot(partial.x, partial.y) < ARM.outer_radius)
    # The run stays stopped and finish() hands back the same partial run.
    with pytest.raises(PointNotReachableError):
        live.advance_to(0.3)
    finished = live.finish()
    assert finished.status == "POINT_NOT_REACHABLE_ERROR"
    np.testing.assert_array_equal(finished.columns(), partial.columns())


def test_unreachable_first_point() -> None:
    live = LiveSimulator(ARM, vmax=1.0, h=0.001)
    with pytest.raises(FirstPointNotReachableError, match=r"First point \(2.50, 0.00\)") as caught:
        live.start(0.0, 2.5, 0.0)
    assert caught.value.partial is not None and len(caught.value.partial) == 0
    assert not live.started


def test_singular_start_stops_with_singular_configuration() -> None:
    # abs(1 - 0.8) rounds to 0.19999999999999996, so (0.2, 0) is strictly inside the ring in
    # floating point, yet the arm is folded flat there (q2 = -pi): the Jacobian is singular.
    live = LiveSimulator(ARM, vmax=1.0, h=0.001)
    live.start(0.0, 0.2, 0.0)
    live.push(0.1, 0.3, 0.0)
    with pytest.raises(SingularConfigurationError) as caught:
        live.advance_to(0.1)
    partial = caught.value.partial
    assert partial is not None and len(partial) == 1
    assert np.all(np.isfinite(partial.columns()))


def test_driving_mistakes_are_arg_errors() -> None:
    live = LiveSimulator(ARM, vmax=1.0, h=0.001)
    with pytest.raises(ArgError):
        live.push(0.1, 1.0, 0.0)
    with pytest.raises(ArgError):
        live.advance_to(0.1)
    live.start(1.0, 1.0, 0.0)
    with pytest.raises(ArgError):
        live.start(1.0, 1.0, 0.0)
    with pytest.raises(ArgError, match="earlier"):
        live.push(0.5, 1.0, 0.0)
    with pytest.raises(InfiniteSignalError):
        live.push(1.5, math.nan, 0.0)
    for bad in ({"vmax": 0.0}, {"h": -1.0}, {"gain": math.inf}, {"solver": "midpoint"}, {"elbow": "left"}):
        settings = {"vmax": 1.0, "h": 0.001, **bad}
        with pytest.raises(ArgError):
            LiveSimulator(ARM, **settings)  # type: ignore[arg-type]


def test_repeated_push_time_keeps_the_first_sample() -> None:
    live = LiveSimulator(ARM, vmax=1.0, h=0.001)
    live.start(0.0, 1.0, 0.0)
    live.push(0.1, 1.1, 0.0)
    live.push(0.1, 1.3, 0.2)
    np.testing.assert_array_equal(live.cursor_samples, [[0.0, 1.0, 0.0], [0.1, 1.1, 0.0]])


def advance_each_push(live: LiveSimulator, t: float, index: int) -> None:
    live.advance_to(t)


def advance_irregularly(live: LiveSimulator, t: float, index: int) -> None:
    if index % 7 == 0:
        live.advance_to(t + 0.123)  # past the last push: must stop at it
    elif index % 5 == 0:
        live.advance_to(t - 0.0104)
        live.advance_to(t - 0.0104)


@pytest.mark.parametrize("solver", ["rk4", "euler"])
@pytest.mark.parametrize("h", [0.001, 0.01, 0.0007])
def test_live_run_depends_on_the_pushes_only(solver: str, h: float) -> None:
    pushes = frames(1.5) + [(1.5 + k * 0.01, *circle(1.5 + k * 0.01)) for k in range(1, 40)]
    runs = [
        run_pushes(pushes, pattern, h=h, solver=solver) for pattern in (advance_each_push, None, advance_irregularly)
    ]
    for other in runs[1:]:
        assert len(other) == len(runs[0])
        for name in COLUMNS:
            np.testing.assert_array_equal(getattr(other, name), getattr(runs[0], name), err_msg=name)


def test_long_run_storage_stays_near_56_bytes_a_sample() -> None:
    live = LiveSimulator(ARM, vmax=1.0, h=1e-5, solver="euler")
    live.start(0.0, *circle(0.0))
    for k in range(1, 121):
        live.push(k * FRAME, *circle(k * FRAME))
        live.advance_to(k * FRAME)
    assert len(live) == 200_001
    assert live.nbytes / len(live) <= 64
    rows = live.rows(1000, 1010)
    assert rows.shape == (10, 7)
    np.testing.assert_allclose(rows[:, 0], np.arange(1000, 1010) * 1e-5, rtol=1e-9)


def test_follow_edge_keeps_running_outside_the_ring() -> None:
    pushes = [(0.0, 1.0, 0.0), (0.2, 1.7, 0.0), (0.4, 2.5, 0.0), (0.8, 2.5, 0.0)]
    result = run_pushes(pushes, lambda live, t, index: live.advance_to(t), vmax=10.0, edge="follow")
    assert result.ok
    assert np.all(np.isfinite(result.columns()))
    assert np.all(np.hypot(result.x, result.y) < ARM.outer_radius)
    assert result.dx[-1] < -0.6  # the error to the real cursor is recorded, not hidden


@pytest.mark.parametrize("edge", ["stop", "follow"])
@pytest.mark.parametrize("solver", ["rk4", "euler"])
def test_absurd_gain_never_escapes_as_value_error(edge: str, solver: str) -> None:
    live = LiveSimulator(ARM, vmax=1.0, h=0.001, gain=1e308, edge=edge, solver=solver)
    live.start(0.0, 1.0, 0.0)
    live.push(0.5, 1.2, 0.3)
    # K·h far beyond any solver's limit: the run ends as diverged, its partial finite.
    with pytest.raises(UnstableIntegrationError) as caught:
        live.advance_to(0.5)
    assert caught.value.partial is not None
    result = live.finish()
    assert result.status == "UNSTABLE_INTEGRATION_ERROR"
    assert np.all(np.isfinite(result.columns()))


def test_the_reference_is_the_whole_cursor_path_interpolated() -> None:
    """Interpolating near the current time only must give exactly what the whole history gives."""
    live = LiveSimulator(ARM, vmax=1.0, h=0.001, solver="euler")
    live.start(0.0, 1.0, 0.3)
    rng = np.random.default_rng(7)
    t = 0.0
    for _frame in range(600):  # 10 s of cursor at 60 Hz, advanced every frame
        t += 1.0 / 60.0
        live.push(t, 1.0 + 0.2 * math.sin(t) + 0.001 * rng.standard_normal(), 0.3 + 0.2 * math.cos(t))
        live.advance_to(t)
    run = live.finish()
    cursor = live.cursor_samples
    assert len(cursor) == 601
    x_ref = np.interp(run.t, cursor[:, 0], cursor[:, 1])
    y_ref = np.interp(run.t, cursor[:, 0], cursor[:, 2])
    assert np.array_equal(run.dx, run.x - x_ref)
    assert np.array_equal(run.dy, run.y - y_ref)


# --------------------------------------------------------------------------- the catch-up after the release
def flicked(hold: float = 0.0, to: tuple[float, float] = (1.0, 0.6), **options: object) -> LiveSimulator:
    """A flick from (1, 0) to ``to`` in six frames (0.6 m in 0.1 s: 6 m/s over vmax 1), held there ``hold`` s more."""
    settings = {"vmax": 1.0, "h": 0.001}
    settings.update(options)
    live = LiveSimulator(ARM, **settings)  # type: ignore[arg-type]
    live.start(0.0, 1.0, 0.0)
    k = 0
    while (k + 1) * FRAME <= 0.1 + hold + 1e-12:
        k += 1
        share = min(1.0, k / 6)
        live.push(k * FRAME, 1.0 + (to[0] - 1.0) * share, to[1] * share)
        live.advance_to(k * FRAME)
    return live


def error_norm(run: RunResult) -> np.ndarray:
    return np.hypot(run.dx, run.dy)


def test_a_flick_released_far_behind_goes_on_for_5_over_k() -> None:
    """x* is held at the release point, the arm closes in at every step, and the run ends there for good."""
    from core.live import CATCH_UP_TIME_CONSTANTS, CATCH_UP_TOLERANCE

    live = flicked()
    at_release = live.latest()
    assert at_release[0] == pytest.approx(0.1) and math.hypot(at_release[5], at_release[6]) > 0.3
    live.release()
    assert live.released and live.catching_up
    with pytest.raises(ArgError, match="finished"):
        live.push(0.2, 1.0, 0.6)
    run = live.finish()
    assert run.ok and not live.catching_up
    # On the h grid past the release, up to release + 5/K (K = 10): the lag 0.32 m only decays to e^-5 of it.
    assert len(run) == 601 and run.t[-1] == pytest.approx(0.1 + CATCH_UP_TIME_CONSTANTS / 10.0)
    np.testing.assert_allclose(np.diff(run.t), 0.001, rtol=1e-9)
    after = run.t >= 0.1 - 1e-12
    assert np.array_equal(run.dx[after], run.x[after] - 1.0)  # x* = (1, 0.6), the release point, all along
    assert np.array_equal(run.dy[after], run.y[after] - 0.6)
    errors = error_norm(run)[after]
    assert np.all(np.diff(errors) < 0.0)  # the arm closes in at every step
    assert CATCH_UP_TOLERANCE < errors[-1] < 0.01 * errors[0]
    # The run ends there for good.
    assert live.advance_to(5.0) == 601 and live.finish() is run


def test_a_released_run_ends_at_the_first_sample_under_tolerance() -> None:
    from core.live import CATCH_UP_TOLERANCE

    live = flicked(hold=0.8)  # the lag has decayed to ~1e-4 m by the release at t = 0.9 s
    live.release()
    run = live.finish()
    errors = error_norm(run)
    released = int(np.searchsorted(run.t, 0.9 - 1e-9))
    assert run.t[released] == pytest.approx(0.9) and 1e-5 < errors[released] < 1e-3
    assert run.ok and run.t[-1] < 0.9 + 0.5  # before the time bound
    assert errors[-1] < CATCH_UP_TOLERANCE <= errors[-2]


def test_a_run_caught_up_at_its_release_ends_there_as_before() -> None:
    pushes = frames(1.0)
    plain = run_pushes(pushes, lambda live, t, index: live.advance_to(t))
    live = LiveSimulator(ARM, vmax=1.0, h=0.001)
    live.start(*pushes[0])
    for sample in pushes[1:]:
        live.push(*sample)
    live.release()
    released = live.finish()
    assert len(released) == len(plain) == 1001
    np.testing.assert_array_equal(released.columns(), plain.columns())


def test_in_follow_mode_a_release_outside_ends_at_the_time_bound() -> None:
    """Released outside the ring, the arm waits at the edge: the error is the distance to the real cursor."""
    live = flicked(to=(2.5, 0.0), edge="follow", gain=4.0)
    live.release()
    run = live.finish()
    assert run.ok and run.t[-1] == pytest.approx(0.1 + 5.0 / 4.0)
    # The arm waits at the edge: the recorded error is the distance to the real cursor.
    assert error_norm(run)[-1] == pytest.approx(2.5 - ARM.outer_radius, abs=0.01)
    assert np.all(np.hypot(run.x, run.y) < ARM.outer_radius)


def catch_up_in_steps(live: LiveSimulator) -> None:
    while live.catching_up:
        live.advance_to(live.time + 0.0173)


def catch_up_irregularly(live: LiveSimulator) -> None:
    for t in (0.05, 0.1000000001, 0.2, 0.2, 0.13, 0.31, 0.3100004):
        live.advance_to(t)


@pytest.mark.parametrize("solver", ["rk4", "euler"])
@pytest.mark.parametrize("edge", ["stop", "follow"])
def test_the_catch_up_depends_on_the_pushes_only(solver: str, edge: str) -> None:
    runs = []
    for pattern in (None, catch_up_in_steps, catch_up_irregularly):
        live = flicked(solver=solver, edge=edge)
        live.release()
        if pattern is not None:
            pattern(live)
        runs.append(live.finish())
    for other in runs[1:]:
        assert len(other) == len(runs[0]) == 601
        for name in COLUMNS:
            assert getattr(other, name).tobytes() == getattr(runs[0], name).tobytes(), name


def test_no_catch_up_after_an_error() -> None:
    live = LiveSimulator(ARM, vmax=10.0, h=0.001)
    live.start(0.0, 1.0, 0.0)
    live.push(0.2, 2.5, 0.0)
    with pytest.raises(PointNotReachableError):
        live.advance_to(0.2)
    live.release()
    assert not live.released and not live.catching_up
    assert live.finish().status == "POINT_NOT_REACHABLE_ERROR"


def test_a_gain_past_the_stability_limit_ends_as_diverged() -> None:
    """Just under the limit its catch-up ends; beyond it the released run ends UNSTABLE_INTEGRATION_ERROR."""
    # Near the limit the catch-up is short: 5/K = 3.3 ms at K = 1500, the last step before it at 0.103 s.
    live = flicked(solver="euler", gain=1500.0)
    live.release()
    run = live.finish()
    assert run.ok and run.t[-1] == pytest.approx(0.103)
    diverging = LiveSimulator(ARM, vmax=1.0, h=0.001, gain=2500.0, solver="euler")  # K·h = 2.5
    diverging.start(0.0, 1.0, 0.0)
    diverging.push(0.05, 1.0, 0.3)
    with pytest.raises(UnstableIntegrationError):
        diverging.advance_to(0.05)
    diverging.release()
    assert diverging.finish().status == "UNSTABLE_INTEGRATION_ERROR"


def test_the_catch_up_never_passes_the_sample_cap(monkeypatch: pytest.MonkeyPatch) -> None:
    import core.live

    monkeypatch.setattr(core.live, "MAX_RUN_SAMPLES", 1_500)
    live = flicked(gain=0.01)  # 5/K = 500 s: the cap comes first
    live.release()
    run = live.finish()
    assert run.ok and len(run) == 1_500


def test_stop_while_catching_up_ends_where_the_run_is() -> None:
    live = flicked()
    live.release()
    live.advance_to(0.25)
    assert len(live) == 251 and live.catching_up
    stopped = live.stop()
    assert stopped.status == "stopped" and len(stopped) == 251
    assert "while the arm caught up" in stopped.message and "t = 0.25 s" in stopped.message
    assert live.finish() is stopped and not live.catching_up
    # Stopped before the arm even reached the release: the pushed path is kept whole.
    early = flicked()
    early.release()
    assert len(early) == 101
    assert len(early.stop()) == 101
