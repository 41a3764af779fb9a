"""Potentials and distributed swarm control of virtual points (Sec. 2.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from hshc.control import ControlParameterError, ControlShapeError
from hshc.control.potentials import (
    FormationPotential,
    ObstaclePotential,
    formation_field,
    obstacle_clearance,
    obstacle_field,
    pairwise,
)
from hshc.control.swarm import PIDGains, SwarmController, neighbours

NO_OBSTACLES = np.empty((0, 2))


@st.composite
def formations(draw):
    d_min = draw(st.floats(0.1, 2.0))
    desired = d_min + draw(st.floats(0.05, 2.0))
    d_max = desired + draw(st.floats(0.05, 2.0))
    return FormationPotential(desired, d_min, d_max, gain=draw(st.floats(0.01, 2.0)))


def numeric_gradient(fun, x, h=1e-6):
    grad = np.zeros_like(x)
    for idx in np.ndindex(x.shape):
        e = np.zeros_like(x)
        e[idx] = h
        grad[idx] = (fun(x + e) - fun(x - e)) / (2 * h)
    return grad


# --- potentials ---------------------------------------------------------------------------


@settings(max_examples=150, deadline=None)
@given(f=formations(), frac=st.floats(0.02, 0.98))
def test_formation_derivative_matches_finite_difference_and_has_the_paper_signs(f, frac):
    d = f.d_min + frac * (f.d_max - f.d_min)
    h = 1e-7 * (f.d_max - f.d_min)
    fd = (f.value(d + h) - f.value(d - h)) / (2 * h)
    assert f.derivative(d) == pytest.approx(fd, rel=1e-4, abs=1e-6 * f.gain)
    assert f.value(d) >= 0
    if abs(d - f.desired) > 1e-9 * (f.d_max - f.d_min):
        assert np.sign(f.derivative(d)) == np.sign(d - f.desired)  # repel below, attract above


@given(f=formations())
def test_formation_potential_has_two_vertical_asymptotes_and_null_force_at_desired(f):
    span = f.d_max - f.d_min
    assert f.value(f.desired) == 0.0 and f.derivative(f.desired) == 0.0
    for eps in (1e-3, 1e-5):
        assert f.value(f.d_min + eps * span) > f.value(f.d_min + 10 * eps * span)
        assert f.value(f.d_max - eps * span) > f.value(f.d_max - 10 * eps * span)
    assert -f.derivative(f.d_min + 1e-6 * span) > 1e4 * f.gain
    assert f.derivative(f.d_max - 1e-6 * span) > 1e4 * f.gain
    assert np.isinf(f.value(f.d_min)) and np.isinf(f.value(f.d_max + 1.0))


@settings(max_examples=100, deadline=None)
@given(influence=st.floats(0.2, 3.0), gain=st.floats(0.01, 1.0), frac=st.floats(0.02, 1.5))
def test_obstacle_potential_is_c1_zero_beyond_influence_and_repulsive_inside(influence, gain, frac):
    o = ObstaclePotential(influence, gain)
    rho = frac * influence
    h = 1e-7 * influence
    fd = (o.value(rho + h) - o.value(rho - h)) / (2 * h)
    assert o.derivative(rho) == pytest.approx(fd, rel=1e-4, abs=1e-6 * gain / influence**2)
    assert o.derivative(rho) <= 0
    if rho >= influence:
        assert o.value(rho) == 0.0 and o.derivative(rho) == 0.0
    # C1 at D_o and unbounded at the surface
    assert o.value(influence * (1 - 1e-6)) < 1e-10 * gain / influence**2
    assert -o.derivative(influence * (1 - 1e-6)) < 1e-4 * gain / influence**2
    assert -o.derivative(1e-4 * influence) > 1e7 * gain / influence**2


points2d = st.lists(
    st.tuples(st.floats(-2.0, 2.0), st.floats(-2.0, 2.0)), min_size=2, max_size=5
).map(np.array)


@settings(max_examples=80, deadline=None)
@given(pts=points2d)
def test_formation_field_is_minus_the_gradient_of_the_total_potential(pts):
    f = FormationPotential(1.0, 0.4, 2.0, gain=0.5)
    _, dist = pairwise(pts)
    adj = f.inside(dist) & ~np.eye(len(pts), dtype=bool)
    margin = np.min(np.where(adj, np.minimum(dist - f.d_min, f.d_max - dist), np.inf))
    assume(adj.any() and margin > 1e-3)

    def total(x):
        _, d = pairwise(x)
        return 0.5 * np.sum(np.where(adj, f.value(np.where(adj, d, 1.0)), 0.0))

    np.testing.assert_allclose(
        formation_field(pts, adj, f), -numeric_gradient(total, pts), rtol=1e-4, atol=1e-5
    )


@settings(max_examples=80, deadline=None)
@given(
    pts=points2d,
    obs=st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), min_size=1, max_size=3),
    radius=st.floats(0.0, 0.3),
)
def test_obstacle_field_is_minus_the_gradient_of_the_total_potential(pts, obs, radius):
    o = ObstaclePotential(influence=1.0, gain=0.05)
    obs = np.array(obs)
    rho, _ = obstacle_clearance(pts, obs, radius)
    assume(rho.min() > 0.05)

    def total(x):
        r, _ = obstacle_clearance(x, obs, radius)
        return np.sum(o.value(r))

    np.testing.assert_allclose(
        obstacle_field(pts, obs, o, radius), -numeric_gradient(total, pts), rtol=1e-4, atol=1e-5
    )


def test_clearance_for_speed_inverts_the_repulsion():
    o = ObstaclePotential(influence=1.5, gain=0.2)
    for speed in (0.05, 0.8, 50.0):
        rho = o.clearance_for_speed(speed)
        assert 0 < rho < 1.5
        assert -o.derivative(rho) == pytest.approx(speed, rel=1e-9)


# --- graph and controller -----------------------------------------------------------------


@settings(max_examples=50, deadline=None)
@given(pts=points2d, comm=st.floats(0.1, 3.0))
def test_neighbours_is_the_symmetric_range_graph(pts, comm):
    adj = neighbours(pts, comm)
    brute = np.array(
        [
            [i != j and np.linalg.norm(a - b) <= comm for j, b in enumerate(pts)]
            for i, a in enumerate(pts)
        ]
    )
    np.testing.assert_array_equal(adj, brute)
    np.testing.assert_array_equal(adj, adj.T)


def hold_step(ctl, vps, n, dt, obstacles=NO_OBSTACLES):
    """Steps with each target equal to the VP itself (u^u = 0): only the potentials act."""
    hist = [vps]
    for _ in range(n):
        vps = ctl.step(vps, vps, obstacles, dt)
        hist.append(vps)
    return np.array(hist)


@pytest.mark.parametrize("start", [0.91, 0.97, 1.05, 1.099, 1.3])
def test_two_vps_settle_at_the_desired_distance(start):
    ctl = SwarmController(comm_range=1.5)
    hist = hold_step(ctl, np.array([[0.0, 0.0], [start, 0.0]]), 500, 0.02)
    dist = np.linalg.norm(hist[:, 0] - hist[:, 1], axis=1)
    assert dist[-1] == pytest.approx(1.0, abs=1e-3)
    np.testing.assert_allclose(hist[-1].mean(axis=0), [start / 2, 0.0], atol=1e-12)  # symmetric


def test_three_vps_form_an_equilateral_triangle():
    ctl = SwarmController(comm_range=1.5)
    start = np.array([[0.0, 0.0], [1.05, 0.0], [0.5, 0.8]])
    final = hold_step(ctl, start, 800, 0.02)[-1]
    _, dist = pairwise(final)
    np.testing.assert_allclose(dist[np.triu_indices(3, 1)], 1.0, atol=1e-3)


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(2, 4),
    gaps=st.lists(st.floats(0.905, 1.095), min_size=3, max_size=3),
    goals=st.lists(st.floats(-30.0, 30.0), min_size=8, max_size=8),
    dt=st.floats(0.005, 5.0),
    kp=st.floats(0.5, 20.0),
)
def test_pairs_never_cross_d_min_or_d_max_even_with_huge_steps(n, gaps, goals, dt, kp):
    """A chain on a line, pulled apart by far targets with stiff gains and steps up to 5 s."""
    f = FormationPotential()
    ctl = SwarmController(f, pid=PIDGains(kp=kp, ki=1.0), comm_range=1.5, max_speed=5.0)
    ctl.max_tracking_speed = 5.0
    vps = np.zeros((n, 2))
    vps[1:, 0] = np.cumsum(gaps[: n - 1])
    connected = neighbours(vps, ctl.comm_range)
    targets = np.array(goals[: 2 * n]).reshape(n, 2)
    for _ in range(60):
        vps = ctl.step(vps, targets, NO_OBSTACLES, dt)
        _, dist = pairwise(vps)
        off = ~np.eye(n, dtype=bool)
        assert np.all(dist[off] > f.d_min)
        assert np.all(dist[connected] < f.d_max)


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    rows=st.integers(1, 3),
    cols=st.integers(2, 3),
    dt=st.floats(0.01, 5.0),
)
def test_no_pair_ever_collides_in_random_formations_with_huge_steps(seed, rows, cols, dt):
    """Jittered grids (spacing 1.2 m): neighbours inside and outside (d_min, d_max) and
    pairs beyond comm range, all chasing random targets."""
    rng = np.random.default_rng(seed)
    f = FormationPotential()
    ctl = SwarmController(f, pid=PIDGains(kp=5.0, ki=1.0), comm_range=1.5, max_speed=5.0)
    ctl.max_tracking_speed = 5.0
    grid = np.stack(np.meshgrid(np.arange(cols), np.arange(rows)), -1).reshape(-1, 2) * 1.2
    vps = grid + rng.uniform(-0.1, 0.1, grid.shape)
    _, dist0 = pairwise(vps)
    inside0 = f.inside(dist0)
    targets = rng.uniform(-10.0, 10.0, vps.shape)
    off = ~np.eye(len(vps), dtype=bool)
    for k in range(60):
        if k % 20 == 0:
            targets = rng.uniform(-10.0, 10.0, vps.shape)
        vps = ctl.step(vps, targets, NO_OBSTACLES, dt)
        _, dist = pairwise(vps)
        assert np.all(dist[off] > f.d_min)
        assert np.all(dist[inside0] < f.d_max)


def test_vps_not_yet_neighbours_cannot_jump_through_each_other():
    """Regression: two VPs just beyond comm range swap targets with a 2 s step."""
    ctl = SwarmController(pid=PIDGains(kp=5.0), comm_range=1.5, max_speed=5.0)
    vps = np.array([[0.0, 0.0], [1.6, 0.0]])
    targets = vps[::-1].copy()
    dists = []
    for _ in range(30):
        vps = ctl.step(vps, targets, NO_OBSTACLES, 2.0)
        dists.append(np.linalg.norm(vps[1] - vps[0]))
    assert min(dists) > ctl.formation.d_min
    assert vps[1, 0] > vps[0, 0]  # never passed each other


def test_without_step_limiting_explicit_euler_would_cross():
    """The property above is not vacuous: one raw Euler step jumps over d_max."""
    ctl = SwarmController(comm_range=1.5, max_speed=5.0, max_tracking_speed=5.0)
    vps = np.array([[0.0, 0.0], [1.09, 0.0]])
    targets = np.array([[-10.0, 0.0], [10.0, 0.0]])
    vel, _ = ctl.velocities(vps, targets, NO_OBSTACLES, 1.0)
    ctl.reset()
    raw = vps + vel * 1.0
    assert np.linalg.norm(raw[1] - raw[0]) > 1.1
    limited = ctl.step(vps, targets, NO_OBSTACLES, 1.0)
    assert 1.09 < np.linalg.norm(limited[1] - limited[0]) < 1.1


@settings(max_examples=25, deadline=None)
@given(
    angle=st.floats(0.0, 2 * np.pi),
    start=st.floats(1.5, 4.0),
    dt=st.floats(0.04, 2.0),
    radius=st.floats(0.0, 0.5),
    through=st.floats(-0.3, 0.3),
)
def test_obstacle_clearance_never_drops_below_the_bound(angle, start, dt, radius, through):
    """A VP is driven at an obstacle (target behind or at it); its clearance stays above
    max(rho* - v_max dt, (1 - s) rho*), rho* = the clearance where repulsion equals |u^u|."""
    ctl = SwarmController(obstacle=ObstaclePotential(1.0, 0.1), comm_range=2.0)
    rho_star = ctl.obstacle.clearance_for_speed(ctl.max_tracking_speed)
    bound = max(rho_star - ctl.max_speed * dt, (1 - ctl.step_fraction) * rho_star)
    direction = np.array([np.cos(angle), np.sin(angle)])
    vp = (radius + start) * direction[None, :]
    target = -2.0 * direction[None, :] + through * direction[::-1][None, :]
    obstacle = np.zeros((1, 2))
    lowest = np.inf
    for _ in range(int(np.clip(6.0 / dt, 30, 150))):  # long enough to reach the obstacle
        vp = ctl.step(vp, target, obstacle, dt, radii=radius)
        lowest = min(lowest, float(obstacle_clearance(vp, obstacle, radius)[0].min()))
    assert lowest >= bound - 1e-12
    assert lowest < ctl.obstacle.influence  # the VP did get into the repulsive zone


def test_vp_pushed_into_an_obstacle_rests_at_the_predicted_clearance():
    ctl = SwarmController(obstacle=ObstaclePotential(1.0, 0.1), comm_range=2.0)
    vp, obstacle = np.array([[2.0, 0.0]]), np.array([[0.0, 0.0]])
    for _ in range(1500):
        vp = ctl.step(vp, obstacle.copy(), obstacle, 0.02, radii=0.3)  # target = centre
    rho = obstacle_clearance(vp, obstacle, 0.3)[0][0, 0]
    assert rho == pytest.approx(ctl.obstacle.clearance_for_speed(ctl.max_tracking_speed), rel=1e-3)


def circle_target(t, radius=1.0, speed=0.5):
    om = speed / radius
    pos = radius * np.array([[np.cos(om * t), np.sin(om * t)]])
    return pos, speed * np.array([[-np.sin(om * t), np.cos(om * t)]])


def run_pid(ctl, duration, dt, feedforward):
    vp, errs = circle_target(0.0)[0] + np.array([[0.3, -0.2]]), []
    for k in range(int(round(duration / dt))):
        tgt, tvel = circle_target(k * dt)
        vp = ctl.step(vp, tgt, NO_OBSTACLES, dt, target_velocities=tvel if feedforward else None)
        errs.append(np.linalg.norm(vp - circle_target((k + 1) * dt)[0]))
    return np.array(errs)


def test_pid_follows_a_target_on_a_circle_as_linear_theory_predicts():
    """e/T = s^2 / (s^2 + kp s + ki) for d' = kp e + ki int e: at w = 0.5 rad/s, R = 1 m."""
    dt = 0.04
    ctl = SwarmController(pid=PIDGains(kp=2.0, ki=0.5), comm_range=2.0)
    errs = run_pid(ctl, 40.0, dt, feedforward=False)
    w = 0.5
    predicted = w**2 / abs(0.5 - w**2 + 1j * 2.0 * w)
    steady = errs[int(25 / dt) :]
    assert steady.max() == pytest.approx(predicted, rel=0.03)
    assert steady.max() - steady.min() < 0.01 * predicted  # constant-radius lag
    dt = 0.02
    ff = run_pid(SwarmController(comm_range=2.0), 20.0, dt, feedforward=True)
    assert ff[int(15 / dt) :].max() < 3e-3 and ff[-1] < 1.5e-3  # O(dt) residual lag


def test_bad_parameters_raise():
    with pytest.raises(ControlParameterError, match="need 0 <= d_min < desired < d_max"):
        FormationPotential(1.0, 1.2, 1.5)
    with pytest.raises(ControlParameterError, match="comm_range 1.0 < d_max 1.1"):
        SwarmController(comm_range=1.0)
    with pytest.raises(ControlShapeError, match="vps and targets must have equal shape"):
        SwarmController().step(np.zeros((2, 2)), np.zeros((3, 2)), NO_OBSTACLES, 0.1)
    with pytest.raises(ControlShapeError, match=r"obstacles must have shape \(M, 2\)"):
        SwarmController().step(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((2, 3)), 0.1)
    with pytest.raises(ControlParameterError, match="dt must be > 0"):
        SwarmController().step(np.zeros((1, 2)), np.zeros((1, 2)), NO_OBSTACLES, 0.0)


def test_kp_schedule_ramps_the_tracking_gain_from_switch_on():
    """K_P(t) = kp min(1, t_on / T_P): the first step of u^u after a switch-on is soft,
    full gain after T_P; switching the term off restarts the schedule."""
    ctl = SwarmController(pid=PIDGains(kp=2.0, ki=0.0, kp_ramp=1.0), max_tracking_speed=10.0)
    first = ctl.tracking_plain([[0.0, 0.0]], [[1.0, 0.0]], 0.1)[0][0]
    for _ in range(20):
        late = ctl.tracking_plain([[0.0, 0.0]], [[1.0, 0.0]], 0.1)[0][0]
    assert math.isclose(first, 0.2) and math.isclose(late, 2.0)
    ctl.tracking_plain([[0.0, 0.0]], [[1.0, 0.0]], 0.1, active=[False])
    assert math.isclose(ctl.tracking_plain([[0.0, 0.0]], [[1.0, 0.0]], 0.1)[0][0], 0.2)


def test_shape_term_turns_a_pair_without_changing_its_spacing():
    """The formation's shape term is tangential: a pair side by side is turned into a
    column along b about its midpoint while u^f keeps the distance at D_f."""
    from hshc.control.swarm import shape_plain

    f = FormationPotential(1.0, 0.9, 1.1, gain=0.01)
    ctl = SwarmController(
        f, pid=PIDGains(kp=0.0, ki=0.0), comm_range=1.5, max_speed=1.0, shape_gain=1.0
    )
    vps = [(0.0, 0.5), (0.0, -0.5)]  # side by side, 1 m apart
    b = (1.0, 0.0)  # wanted: d_0 - d_1 along +x (a column)
    bear = [(0, 1, b), (1, 0, (-1.0, 0.0))]
    dists = []
    for _ in range(500):
        vps, _ = ctl.step_terms_plain(
            vps,
            vps,
            [(0.0, 0.0)] * 2,
            [False, False],
            [None, None],
            [(0, 1), (1, 0)],
            [(0, 1), (1, 0)],
            0.02,
            bearings=bear,
        )
        dists.append(math.dist(*vps))
    off = (vps[0][0] - vps[1][0], vps[0][1] - vps[1][1])
    assert off[0] > 0.999 and abs(off[1]) < 1e-3  # a column along b
    assert min(dists) > 0.9 and max(dists) < 1.1  # the spacing held
    assert abs(vps[0][0] + vps[1][0]) < 1e-9 and abs(vps[0][1] + vps[1][1]) < 1e-9
    u = shape_plain([(1.0, 0.0), (0.0, 0.0)], [(0, 1, (1.0, 0.0))], 1.0)
    assert u == [[0.0, 0.0], [0.0, 0.0]]  # aligned: no push
