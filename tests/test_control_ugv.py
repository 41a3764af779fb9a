"""UGV kinematics, wheel conversion and VP tracking (hshc.control.ugv)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hshc.control import ControlParameterError, ControlShapeError
from hshc.control.ugv import (
    DiffDriveParams,
    UnicycleTracker,
    body_velocity,
    saturate_twist,
    unicycle_derivatives,
    unicycle_step,
    wheel_speeds,
)

DT = 0.02  # the 50 Hz control/log rate of the paper
speeds = st.floats(-3.0, 3.0, allow_nan=False)


@settings(max_examples=100, deadline=None)
@given(v=speeds, w=speeds, r=st.floats(0.02, 0.5), b=st.floats(0.1, 1.5))
def test_wheel_conversion_round_trip(v, w, r, b):
    p = DiffDriveParams(wheel_radius=r, track=b)
    wheels = wheel_speeds(v, w, p)
    np.testing.assert_allclose(wheels, [(v - b * w / 2) / r, (v + b * w / 2) / r])
    v2, w2 = body_velocity(wheels, p)
    assert v2 == pytest.approx(v, abs=1e-9) and w2 == pytest.approx(w, abs=1e-9)


def test_unicycle_step_is_exact_and_vectorised():
    poses = np.array([[0.0, 0.0, 0.0], [1.0, -2.0, 2.0], [0.5, 0.5, -1.0]])
    v, w = np.array([0.5, 1.0, 0.3]), np.array([0.0, 0.7, -2.0])
    fine = poses.copy()
    for _ in range(2000):  # RK4 of eq. ugv_kine with a tiny step
        k1 = unicycle_derivatives(fine, v, w)
        k2 = unicycle_derivatives(fine + 0.5e-3 * k1, v, w)
        k3 = unicycle_derivatives(fine + 0.5e-3 * k2, v, w)
        k4 = unicycle_derivatives(fine + 1e-3 * k3, v, w)
        fine = fine + 1e-3 / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(unicycle_step(poses, v, w, 2.0), fine, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(v=st.floats(-10, 10), w=st.floats(-10, 10))
def test_saturation_respects_every_limit_and_keeps_curvature(v, w):
    p = DiffDriveParams()
    vs, ws = saturate_twist(v, w, p)
    assert abs(vs) <= p.max_linear + 1e-12 and abs(ws) <= p.max_angular + 1e-12
    assert np.all(np.abs(wheel_speeds(vs, ws, p)) <= p.max_wheel_speed + 1e-9)
    np.testing.assert_allclose(vs * w, ws * v, atol=1e-9)  # same w / v
    assert vs * v >= 0 and ws * w >= 0


def run_tracker(tracker, poses, target_fn, duration):
    """Unicycle closed loop at 50 Hz; returns time, poses history and targets history."""
    n = int(round(duration / DT))
    hist, targets = np.empty((n, *poses.shape)), np.empty((n, len(poses), 2))
    for k in range(n):
        tgt, tvel = target_fn(k * DT)
        v, w = tracker.command(poses, tgt, tvel)
        poses = unicycle_step(poses, v, w, DT)
        hist[k], targets[k] = poses, target_fn((k + 1) * DT)[0]
    return np.arange(1, n + 1) * DT, hist, targets


def test_tracker_converges_to_a_point_moving_on_a_circle():
    tracker = UnicycleTracker(DiffDriveParams(), lookahead=0.15, gain=1.5)
    radius, speed = 2.0, 0.5

    def target(t):
        phase = speed / radius * t + np.array([0.0, 2.1, 4.2])  # three robots, three VPs
        pos = radius * np.stack([np.cos(phase), np.sin(phase)], -1)
        vel = speed * np.stack([-np.sin(phase), np.cos(phase)], -1)
        return pos, vel

    start = np.array([[0.0, 0.0, np.pi], [-3.0, 1.0, 0.0], [1.0, -3.0, -2.0]])
    t, hist, targets = run_tracker(tracker, start, target, 15.0)
    q_err = np.linalg.norm(
        tracker.lookahead_point(hist.reshape(-1, 3)).reshape(-1, 3, 2) - targets, axis=-1
    )
    centre_err = np.linalg.norm(hist[..., :2] - targets, axis=-1)
    assert q_err[t >= 8.0].max() < 1e-3  # exponential convergence of the look-ahead point
    assert centre_err[t >= 8.0].max() < tracker.lookahead + 1e-3


def test_tracker_error_decays_at_the_gain_rate_without_saturation():
    tracker = UnicycleTracker(DiffDriveParams(), lookahead=0.2, gain=1.0)
    start = np.array([0.0, 0.0, 0.3])

    def target(t):
        return np.array([0.4 + 0.1 * t, 0.1]), np.array([0.1, 0.0])

    t, hist, targets = run_tracker(tracker, start[None], target, 4.0)
    err = np.linalg.norm(tracker.lookahead_point(hist[:, 0]) - targets[:, 0], axis=-1)
    e0 = np.linalg.norm(tracker.lookahead_point(start) - target(0.0)[0])
    # q' is held over each 20 ms step: discrete decay (1 - k dt)^n, close to exp(-k t)
    np.testing.assert_allclose(err, e0 * (1 - DT) ** np.round(t / DT), rtol=0.01)


def test_tracker_stops_at_a_still_target_and_saturates_far_away():
    p = DiffDriveParams(max_linear=0.5)
    tracker = UnicycleTracker(p)
    start = np.array([[0.0, 0.0, 0.0]])
    v, _ = tracker.command(start, np.array([[10.0, 0.0]]), np.zeros((1, 2)))
    assert v[0] == pytest.approx(0.5)
    t, hist, _ = run_tracker(
        tracker, start, lambda t: (np.array([[3.0, 1.0]]), np.zeros((1, 2))), 20.0
    )
    final = tracker.lookahead_point(hist[-1])
    np.testing.assert_allclose(final, [[3.0, 1.0]], atol=1e-4)
    step = np.linalg.norm(hist[-1] - hist[-2])
    assert step < 1e-5


def test_bad_inputs_raise():
    with pytest.raises(ControlParameterError, match="lookahead and gain must be > 0"):
        UnicycleTracker(lookahead=0.0)
    with pytest.raises(ControlShapeError, match="pose must have shape"):
        unicycle_derivatives(np.zeros(2), 1.0, 0.0)
