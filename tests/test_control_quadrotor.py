"""UAV model, mixer and cascaded controller (hshc.control.quadrotor) on the numpy plant."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hshc.control import ControlParameterError, ControlShapeError
from hshc.control.quadrotor import (
    E3,
    QuadrotorController,
    QuadrotorGains,
    QuadrotorParams,
    hover_rotor_speed,
    hover_state,
    mix,
    mixer_matrix,
    quadrotor_derivatives,
    rk4_step,
    rotor_loads_flu,
    rotor_positions_frd,
    state_from_enu,
    state_to_enu,
    unmix,
)

DT = 1.0 / 250.0
VEHICLES = {"crazyflie": QuadrotorParams(), "agricultural": QuadrotorParams.agricultural()}


def simulate(plant, ctl, reference, duration, dt=DT, x0=None):
    """Closed loop at 1/dt Hz, RK4 plant with zero-order-hold rotor speeds.

    Returns times, positions and reference positions.
    """
    p0, _ = reference(0.0)
    x = hover_state(p0) if x0 is None else x0
    n = int(round(duration / dt))
    pos, ref = np.empty((n, 3)), np.empty((n, 3))
    for k in range(n):
        pr, vr = reference(k * dt)
        w = ctl.update(x, pr, vr, dt)
        x = rk4_step(x, w, plant, dt)
        pos[k], ref[k] = x[:3], reference((k + 1) * dt)[0]
    return np.arange(1, n + 1) * dt, pos, ref, x


def circle(radius=1.0, speed=0.5, altitude=1.0):
    om = speed / radius

    def ref(t):
        c, s = np.cos(om * t), np.sin(om * t)
        return np.array([radius * c, radius * s, -altitude]), np.array([-speed * s, speed * c, 0])

    return ref


# --- mixer -------------------------------------------------------------------------------


@pytest.mark.parametrize("name", VEHICLES)
@settings(max_examples=60, deadline=None)
@given(frac=st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4))
def test_mixer_round_trip(name, frac):
    p = VEHICLES[name]
    w = np.asarray(frac) * p.max_rotor_speed
    thrust, torque = mix(w, p)
    np.testing.assert_allclose(unmix(thrust, torque, p), w, atol=1e-6 * p.max_rotor_speed)


def test_mixer_matches_rotor_forces_at_arm_positions():
    p = QuadrotorParams()
    w = np.array([1500.0, 1700.0, 1300.0, 1600.0])
    thrust, torque = mix(w, p)
    forces = -p.kappa * w[:, None] ** 2 * E3  # thrust points up = -e3 in FRD
    arm_torque = np.cross(rotor_positions_frd(p), forces).sum(axis=0)
    np.testing.assert_allclose(thrust, p.kappa * np.sum(w**2))
    np.testing.assert_allclose(torque[:2], arm_torque[:2], rtol=1e-12)
    np.testing.assert_allclose(torque[2], p.beta * (w[0] ** 2 - w[1] ** 2 + w[2] ** 2 - w[3] ** 2))
    np.testing.assert_allclose(mixer_matrix(p) @ w**2, [thrust, *torque])


@settings(max_examples=80, deadline=None)
@given(
    thrust_frac=st.floats(0.0, 1.5),
    tq=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
)
def test_unmix_saturates_and_drops_yaw_first(thrust_frac, tq):
    p = QuadrotorParams()
    w_max2 = p.max_rotor_speed**2
    thrust = thrust_frac * 4 * p.kappa * w_max2
    torque = np.asarray(tq) * np.array([p.arm_length * p.kappa, p.arm_length * p.kappa, p.beta])
    torque = torque * w_max2
    w = unmix(thrust, torque, p)
    assert np.all(w >= 0) and np.all(w <= p.max_rotor_speed * (1 + 1e-12))
    base = np.linalg.solve(mixer_matrix(p), [thrust, torque[0], torque[1], 0.0])
    if np.all((base >= 0) & (base <= w_max2)):  # roll/pitch/thrust feasible: kept exactly
        got_thrust, got_torque = mix(w, p)
        np.testing.assert_allclose(got_thrust, thrust, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(got_torque[:2], torque[:2], rtol=1e-7, atol=1e-12)
        yaw_scale = p.beta * w_max2
        assert abs(got_torque[2]) <= abs(torque[2]) + 1e-9 * yaw_scale
        assert got_torque[2] * np.sign(torque[2]) >= -1e-9 * yaw_scale


def test_bad_params_and_shapes_raise():
    with pytest.raises(ControlParameterError, match="arm_length must be > 0"):
        QuadrotorParams(arm_length=0.0)
    with pytest.raises(ControlParameterError, match="cannot lift"):
        QuadrotorParams(max_rotor_speed=100.0)
    with pytest.raises(ControlParameterError, match="integral_zone must be >= 0"):
        QuadrotorGains(integral_zone=-0.1)
    with pytest.raises(ControlShapeError, match=r"rotor_speeds must have shape \(4,\)"):
        mix(np.ones(3), QuadrotorParams())
    with pytest.raises(ControlShapeError, match=r"state must have shape \(18,\)"):
        quadrotor_derivatives(np.zeros(12), np.ones(4), QuadrotorParams())


# --- rigid body ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", VEHICLES)
def test_hover_is_an_equilibrium(name):
    p = VEHICLES[name]
    x = hover_state(np.array([0.3, -0.2, -1.5]), yaw=0.7)
    w = np.full(4, hover_rotor_speed(p))
    np.testing.assert_allclose(quadrotor_derivatives(x, w, p), 0.0, atol=1e-12)
    for _ in range(250):
        x = rk4_step(x, w, p, DT)
    np.testing.assert_allclose(x[:3], [0.3, -0.2, -1.5], atol=1e-9)


def test_torque_gives_euler_angular_acceleration_and_rotation_stays_orthonormal():
    p = QuadrotorParams()
    w_h = hover_rotor_speed(p)
    w = np.array([w_h, w_h * 0.99, w_h, w_h * 1.01])  # positive roll torque
    d = quadrotor_derivatives(hover_state(np.zeros(3)), w, p)
    _, torque = mix(w, p)
    np.testing.assert_allclose(d[15:], torque / np.asarray(p.inertia))
    assert d[15] > 0
    x = hover_state(np.zeros(3))
    x[15:] = [3.0, -2.0, 5.0]  # tumbling, torque-free: energy and |J w| conserved
    jw0 = np.linalg.norm(np.asarray(p.inertia) * x[15:])
    for _ in range(500):
        x = rk4_step(x, np.full(4, w_h), p, DT)
    rot = x[6:15].reshape(3, 3)
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
    assert np.linalg.norm(np.asarray(p.inertia) * x[15:]) == pytest.approx(jw0, rel=1e-6)


def test_enu_conversions_round_trip_and_loads_agree_with_mixer():
    rng = np.random.default_rng(7)
    p = QuadrotorParams()
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    x = np.concatenate([rng.normal(size=6), q.ravel(), rng.normal(size=3)])
    np.testing.assert_allclose(state_from_enu(*state_to_enu(x)), x, atol=1e-12)
    pos, vel, _, _ = state_to_enu(x)
    np.testing.assert_allclose(pos, [x[1], x[0], -x[2]])  # east, north, up
    w = rng.uniform(1000, 2000, size=4)
    positions, forces, yaw = rotor_loads_flu(w, p)
    thrust, torque = mix(w, p)
    assert forces[:, 2].sum() == pytest.approx(thrust)
    flu = np.cross(positions, forces).sum(axis=0) + yaw
    np.testing.assert_allclose(flu, np.diag([1.0, -1.0, -1.0]) @ torque, rtol=1e-12)


# --- closed loop ------------------------------------------------------------------------


@pytest.mark.parametrize("name", VEHICLES)
def test_step_response_settles(name):
    p = VEHICLES[name]
    start, goal = np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, -1.5])

    def ref(t):
        return (goal if t > 0 else start), np.zeros(3)

    t, pos, _, x = simulate(p, QuadrotorController(p), ref, 6.0)
    err = np.linalg.norm(pos - goal, axis=1)
    overshoot = np.max(pos[:, 0] - goal[0])
    assert overshoot < 0.05  # about critically damped: < 5 % of the 1 m step
    assert err[t >= 3.0].max() < 0.02
    assert err[-1] < 0.002
    np.testing.assert_allclose(x[3:6], 0.0, atol=0.01)


@pytest.mark.parametrize("name", VEHICLES)
def test_circle_tracking_one_metre_at_half_metre_per_second(name):
    """Documented bound: 0.02 m after a 5 s transient (measured 0.0143 m)."""
    p = VEHICLES[name]
    t, pos, ref, _ = simulate(p, QuadrotorController(p), circle(), 8.0)
    err = np.linalg.norm(pos - ref, axis=1)
    assert err[t >= 5.0].max() < 0.02
    assert abs(pos[t >= 5.0, 2] + 1.0).max() < 0.005  # altitude held


def test_acceleration_feedforward_removes_circle_lag():
    p = QuadrotorParams()
    ctl = QuadrotorController(p)
    ref = circle()
    x, errs = hover_state(ref(0)[0]), []
    for k in range(int(8 / DT)):
        t = k * DT
        pr, vr = ref(t)
        acc = -0.25 * np.array([np.cos(0.5 * t), np.sin(0.5 * t), 0.0])
        x = rk4_step(x, ctl.update(x, pr, vr, DT, acc_ref=acc), p, DT)
        errs.append(np.linalg.norm(x[:3] - ref(t + DT)[0]))
    assert max(errs[int(5 / DT) :]) < 0.005


@pytest.mark.parametrize("ki", [0.0, 8.0])
def test_integral_removes_offset_of_a_heavier_plant(ki):
    nominal = QuadrotorParams()
    plant = replace(nominal, mass=nominal.mass * 1.1)
    ctl = QuadrotorController(nominal, QuadrotorGains(pos_integral=ki))
    hold = np.array([0.0, 0.0, -1.0])
    t, pos, _, _ = simulate(plant, ctl, lambda _t: (hold, np.zeros(3)), 6.0)
    sag = pos[-1, 2] - hold[2]  # positive = below the reference (down is +z)
    if ki == 0:
        expected = 0.1 * 9.81 / 12.0  # P-D only: (m_plant / m_model - 1) g / w_p^2
        assert sag == pytest.approx(expected, rel=0.05)
    else:
        assert abs(sag) < 0.01


def test_yaw_reference_is_reached():
    p = QuadrotorParams()
    ctl = QuadrotorController(p)
    x = hover_state(np.array([0.0, 0.0, -1.0]))
    for _ in range(int(3 / DT)):
        x = rk4_step(
            x, ctl.update(x, x[:3] * 0 + [0, 0, -1.0], np.zeros(3), DT, yaw_ref=0.8), p, DT
        )
    rot = x[6:15].reshape(3, 3)
    assert np.arctan2(rot[1, 0], rot[0, 0]) == pytest.approx(0.8, abs=0.01)
