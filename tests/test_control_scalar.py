"""The scalar fast paths used by the 50 Hz simulation loop agree with the numpy laws.

The runner calls ``derivative_plain``, ``command_plain`` and ``desired_force_plain`` once per
robot per tick instead of the vectorised functions; these tests pin that both forms
compute the same law on random inputs (to rounding).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hshc.control.potentials import FormationPotential, ObstaclePotential
from hshc.control.quadrotor import QuadrotorController, QuadrotorParams
from hshc.control.ugv import DiffDriveParams, UnicycleTracker

coord = st.floats(-20.0, 20.0, allow_nan=False)
speed = st.floats(-3.0, 3.0, allow_nan=False)


def _same(a: float, b: float) -> bool:
    if math.isinf(a) or math.isinf(b):
        return a == b
    return math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-12)


@settings(max_examples=300, deadline=None)
@given(
    d=st.floats(0.0, 3.0),
    lo=st.floats(0.0, 0.9),
    gap=st.floats(0.05, 1.0),
    gain=st.floats(1e-3, 2.0),
)
def test_formation_derivative_at_matches_vectorised(d, lo, gap, gain):
    f = FormationPotential(lo + gap, lo, lo + 2 * gap, gain=gain)
    assert _same(f.derivative_plain(d), float(f.derivative(d)))


@settings(max_examples=300, deadline=None)
@given(rho=st.floats(-1.0, 3.0), infl=st.floats(0.1, 2.5), gain=st.floats(1e-3, 1.0))
def test_obstacle_derivative_at_matches_vectorised(rho, infl, gain):
    o = ObstaclePotential(infl, gain)
    assert _same(o.derivative_plain(rho), float(o.derivative(rho)))


@settings(max_examples=300, deadline=None)
@given(
    x=coord,
    y=coord,
    psi=st.floats(-7.0, 7.0),
    tx=coord,
    ty=coord,
    tvx=speed,
    tvy=speed,
    ell=st.floats(0.05, 0.5),
    k=st.floats(0.1, 3.0),
)
def test_tracker_command_one_matches_vectorised(x, y, psi, tx, ty, tvx, tvy, ell, k):
    trk = UnicycleTracker(DiffDriveParams(max_linear=0.5), lookahead=ell, gain=k)
    v, w = trk.command(np.array([x, y, psi]), np.array([tx, ty]), np.array([tvx, tvy]))
    v1, w1 = trk.command_plain(x, y, psi, tx, ty, tvx, tvy)
    assert math.isclose(v1, float(v), rel_tol=1e-9, abs_tol=1e-9)
    assert math.isclose(w1, float(w), rel_tol=1e-9, abs_tol=1e-9)


@settings(max_examples=200, deadline=None)
@given(
    p=st.tuples(coord, coord, coord),
    v=st.tuples(speed, speed, speed),
    r=st.tuples(coord, coord, coord),
    rv=st.tuples(speed, speed, speed),
    steps=st.integers(1, 5),
)
def test_desired_force_ned_matches_state_form(p, v, r, rv, steps):
    """Same force and the same integral state after several calls, small errors included
    (the conditional integral only runs within 0.1 m)."""
    prm = QuadrotorParams()
    a, b = QuadrotorController(prm), QuadrotorController(prm)
    state = np.zeros(18)
    state[0:3], state[3:6], state[6:15] = p, v, np.eye(3).ravel()
    near = tuple(x + 0.05 for x in p)
    for ref in [r, near] * steps:
        fa = a.desired_force(state, np.array(ref), np.array(rv), None, 0.02)
        fb = b.desired_force_plain(p, v, ref, rv, 0.02)
        np.testing.assert_allclose(fa, fb, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(a.integral, b.integral)
    assert np.any(a.integral != 0)


# centimetre grid: distances are 0 or >= 1 cm (numpy's norm underflows to 0 below about
# 1e-154 where math.hypot does not, a difference of no physical meaning)
cm = st.integers(-300, 300).map(lambda k: k / 100)
pts2 = st.lists(st.tuples(cm, cm), min_size=1, max_size=6)


@settings(max_examples=200, deadline=None)
@given(
    vps=pts2, data=st.data(), ki=st.floats(0, 1), kd=st.floats(0, 0.5), vmax=st.floats(0.05, 3.0)
)
def test_tracking_rows_matches_tracking_input(vps, data, ki, kd, vmax):
    from hshc.control.swarm import PIDGains, SwarmController

    n = len(vps)
    ramp = data.draw(st.sampled_from([0.0, 0.03, 1.0]))
    a = SwarmController(pid=PIDGains(kp=1.5, ki=ki, kd=kd, kp_ramp=ramp), max_tracking_speed=vmax)
    b = SwarmController(pid=PIDGains(kp=1.5, ki=ki, kd=kd, kp_ramp=ramp), max_tracking_speed=vmax)
    for _ in range(3):
        tg = data.draw(
            st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), min_size=n, max_size=n)
        )
        tv = data.draw(st.lists(st.tuples(speed, speed), min_size=n, max_size=n))
        ua = a.tracking_input(np.array(vps, float), np.array(tg, float), 0.02, np.array(tv, float))
        ub = b.tracking_plain(vps, tg, 0.02, tv)
        np.testing.assert_allclose(ua, ub, rtol=1e-9, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(vps=pts2, data=st.data(), cap=st.floats(0.1, 10.0))
def test_formation_rows_matches_formation_field(vps, data, cap):
    from hshc.control.potentials import formation_field
    from hshc.control.swarm import formation_plain

    n = len(vps)
    adj = np.array(
        data.draw(
            st.lists(st.lists(st.booleans(), min_size=n, max_size=n), min_size=n, max_size=n)
        ),
        bool,
    ).reshape(n, n)
    f = FormationPotential(1.0, 0.6, 1.6, gain=0.5)
    edges = [(i, j) for i in range(n) for j in range(n) if adj[i, j]]
    ua = formation_field(np.array(vps, float), adj, f, cap)
    ub = formation_plain(vps, edges, f, cap)
    np.testing.assert_allclose(ua, ub, rtol=1e-9, atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(vps=st.lists(st.tuples(cm, cm), min_size=2, max_size=5))
def test_pair_margin_matches_pair_margins(vps):
    from hshc.control.swarm import SwarmController

    ctl = SwarmController()
    n = len(vps)
    adj = ~np.eye(n, dtype=bool)
    want = ctl._pair_margins(np.array(vps, float), adj)
    got = [
        min(ctl.pair_margin(math.dist(vps[i], vps[j])) for j in range(n) if j != i)
        for i in range(n)
    ]
    np.testing.assert_allclose(want, got, rtol=1e-12, atol=1e-12)


def _controller_pair(pid, hull_guard=0.0):
    """Two identical swarm controllers (one per form of the law compared)."""
    from hshc.control.swarm import SwarmController

    return [
        SwarmController(
            FormationPotential(1.0, 0.6, 1.6, gain=0.05),
            ObstaclePotential(1.0, 0.1),
            pid,
            comm_range=2.0,
            max_speed=0.6,
            max_tracking_speed=0.5,
            shape_gain=0.8,
            shape_cap=0.3,
            hull_guard=hull_guard,
        )
        for _ in range(2)
    ]


@settings(max_examples=150, deadline=None)
@given(
    vps=st.lists(st.tuples(cm, cm), min_size=1, max_size=5),
    data=st.data(),
    dim3=st.booleans(),
    ramp=st.sampled_from([0.0, 0.05, 1.0]),
)
def test_step_terms_rows_matches_step_terms(vps, data, dim3, ramp):
    """The simulator's per-tick VP law is the vectorised law, term switches included:
    K_P(t), tracked reference points, u^o summed over several obstacle points, the
    formation's shape term."""
    from hshc.control.swarm import PIDGains

    n = len(vps)
    dim = 3 if dim3 else 2
    pts = [tuple(v) + ((0.5,) if dim3 else ()) for v in vps]
    ctl = _controller_pair(PIDGains(kp=1.5, ki=0.2, kp_ramp=ramp))
    state_a = np.array(pts, float)
    state_b = list(pts)
    coord = st.floats(-3, 3)
    point = st.tuples(*[coord] * dim)
    for _ in range(3):
        tg = [tuple(data.draw(coord) for _ in range(dim)) for _ in range(n)]
        tv = [tuple(data.draw(speed) for _ in range(dim)) for _ in range(n)]
        on = data.draw(st.lists(st.booleans(), min_size=n, max_size=n))
        refs = data.draw(st.none() | st.lists(point, min_size=n, max_size=n))
        obs = [data.draw(st.lists(point, max_size=3)) for _ in range(n)]
        pairs = [(i, j) for i in range(n) for j in range(n) if i != j]
        edges = data.draw(st.lists(st.sampled_from(pairs), unique=True)) if pairs else []
        lim = data.draw(st.lists(st.sampled_from(pairs), unique=True)) if pairs else []
        unit = st.sampled_from([(1.0, 0.0), (0.0, 1.0), (-0.6, 0.8), (0.0, -1.0)])
        bear = (
            [
                (i, j, b + ((0.0,) if dim3 else ()))
                for (i, j), b in data.draw(st.lists(st.tuples(st.sampled_from(pairs), unit)))
            ]
            if pairs
            else []
        )
        m = max([len(o) for o in obs] + [1])
        obs_a = np.full((n, m, dim), np.nan)
        for k, o in enumerate(obs):
            if o:
                obs_a[k, : len(o)] = o
        new_a, vel_a = ctl[0].step_terms(
            state_a,
            np.array(tg),
            np.array(tv),
            np.array(on),
            obs_a,
            np.array(edges, int).reshape(-1, 2),
            np.array(lim, int).reshape(-1, 2),
            0.02,
            None if refs is None else np.array(refs),
            bear,
        )
        new_b, vel_b = ctl[1].step_terms_plain(
            state_b, tg, tv, on, obs, edges, lim, 0.02, refs, bear
        )
        np.testing.assert_allclose(new_a, np.array(new_b), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(vel_a, np.array(vel_b), rtol=1e-9, atol=1e-9)
        state_a, state_b = new_a, new_b


@settings(max_examples=150, deadline=None)
@given(
    path=st.lists(st.tuples(cm, cm), min_size=1, max_size=6),
    data=st.data(),
    speed=st.floats(0.05, 3.0),
    lead=st.none() | st.floats(0.1, 2.0),
)
def test_scalar_path_follower_matches_path_follower(path, data, speed, lead):
    from hshc.control.planning import PathFollower, ScalarPathFollower

    a = PathFollower(np.array(path, float), speed, lead)
    b = ScalarPathFollower(path, speed, lead)
    for _ in range(6):
        tracked = data.draw(st.none() | st.tuples(cm, cm))
        dt = data.draw(st.floats(0.01, 2.0))
        pa, va = a.step(dt, None if tracked is None else np.array(tracked))
        pb, vb = b.step(dt, tracked)
        np.testing.assert_allclose(pa, pb, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(va, vb, rtol=1e-9, atol=1e-9)
        assert a.done == b.done


@settings(max_examples=200, deadline=None)
@given(
    vps=st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), min_size=1, max_size=4),
    data=st.data(),
)
def test_planar_step_terms_plain_is_the_general_code_bit_for_bit(vps, data):
    """The unrolled planar path of ``step_terms_plain`` (tracking, formation, shape,
    obstacle term, reflex, hull term and step limits) gives exactly the floats of the
    general code on the same inputs, so the simulator's traces do not depend on which one
    runs."""
    from hshc.control import swarm
    from hshc.control.swarm import PIDGains

    n = len(vps)
    ctl = _controller_pair(PIDGains(kp=1.5, ki=0.2, kd=0.05, kp_ramp=0.05), hull_guard=0.6)
    c = st.floats(-3, 3)
    state = [list(vps), list(vps)]
    pairs = [(i, j) for i in range(n) for j in range(n) if i != j]
    for _ in range(3):
        tg = [(data.draw(c), data.draw(c)) for _ in range(n)]
        tv = [(data.draw(speed), data.draw(speed)) for _ in range(n)]
        on = data.draw(st.lists(st.booleans(), min_size=n, max_size=n))
        refs = data.draw(st.none() | st.lists(st.tuples(c, c), min_size=n, max_size=n))
        obs = [data.draw(st.lists(st.tuples(c, c), max_size=3)) for _ in range(n)]
        edges = data.draw(st.lists(st.sampled_from(pairs), unique=True)) if pairs else []
        lim = data.draw(st.lists(st.sampled_from(pairs), unique=True)) if pairs else []
        unit = st.sampled_from([(1.0, 0.0), (0.0, 1.0), (-0.6, 0.8), (0.0, -1.0)])
        bear = data.draw(st.lists(st.tuples(st.sampled_from(pairs), unit))) if pairs else []
        bear = [(i, j, b) for (i, j), b in bear]
        reflex = data.draw(
            st.none() | st.lists(st.none() | st.floats(0.01, 1.5), min_size=n, max_size=n)
        )
        body = st.tuples(st.tuples(c, c), st.floats(0.01, 1.0))
        hull = data.draw(st.none() | st.lists(st.none() | body, min_size=n, max_size=n))
        out = []
        for k, unroll in enumerate((True, False)):
            swarm.UNROLL_PLANAR = unroll
            try:
                out.append(
                    ctl[k].step_terms_plain(
                        state[k], tg, tv, on, obs, edges, lim, 0.02, refs, bear, reflex, hull
                    )
                )
            finally:
                swarm.UNROLL_PLANAR = True
        assert out[0] == out[1]
        assert ctl[0].row_integral == ctl[1].row_integral
        state = [out[0][0], out[1][0]]


def test_the_hull_term_pushes_the_vp_away_from_what_the_body_nears():
    """Below ``hull_guard`` the VP is pushed as the obstacle potential would push the body
    at its measured clearance, along the direction from the obstacle point nearest the
    body to the body; at or above the guard, or with the guard off, nothing changes."""
    from hshc.control.swarm import PIDGains

    ctl = _controller_pair(PIDGains(kp=1.0, ki=0.0), hull_guard=0.5)[0]
    off = _controller_pair(PIDGains(kp=1.0, ki=0.0))[0]
    # both points are beyond D_o = 1 m of the VP: no u^o on the VP itself
    vp, pts = [(1.0, 0.0)], [[(0.0, 2.0), (1.0, 1.2)]]
    body = [((0.6, 0.8), 0.3)]  # the body lags; it is 0.3 m from what it sees
    args = (vp, [(1.0, 0.0)], [(0.0, 0.0)], [False], pts, [], [], 0.02)
    still = off.step_terms_plain(*args, hull=body)
    assert still[0] == vp and still[1] == [(0.0, 0.0)]
    moved, vel = ctl.step_terms_plain(*args, hull=body)
    # the nearest point to the body is (1.0, 1.2): pushed along (0.6-1.0, 0.8-1.2)
    assert vel[0][0] < 0 and vel[0][1] < 0
    assert abs(vel[0][0] - vel[0][1]) < 1e-12
    assert math.isclose(math.hypot(*vel[0]), ctl.max_speed)  # saturated at 0.3 m: strong
    far = ctl.step_terms_plain(*args, hull=[((0.6, 0.8), 0.5)])
    assert far[1] == [(0.0, 0.0)]  # at the guard: off
