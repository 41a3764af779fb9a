"""PyBullet bodies: the quadrotor hovers where commanded through the paper's mixer; the
differential drive follows a commanded unicycle twist."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("pybullet", reason="the sim extra is not installed")

from hshc.control import (  # noqa: E402
    DiffDriveParams,
    QuadrotorController,
    QuadrotorParams,
    state_from_enu,
    unicycle_step,
    wheel_speeds,
)
from hshc.control.quadrotor import NED_TO_ENU  # noqa: E402
from hshc.sim._pb import pybullet as p  # noqa: E402
from hshc.sim.world.bodies import AttitudeLoop, DiffDrive, Quadrotor  # noqa: E402


@pytest.fixture
def client():
    c = p.connect(p.DIRECT)
    p.setTimeStep(1 / 250, physicsClientId=c)
    p.setGravity(0, 0, -9.81, physicsClientId=c)
    p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c), physicsClientId=c)
    yield c
    p.disconnect(c)


@pytest.mark.parametrize("vehicle", ["agricultural", "crazyflie"])
def test_quadrotor_takes_off_and_hovers_at_the_commanded_height(client, vehicle):
    par = QuadrotorParams.agricultural() if vehicle == "agricultural" else QuadrotorParams()
    q = Quadrotor(client, par, (0.0, 0.0, 0.0))
    att, ctl = AttitudeLoop(par), QuadrotorController(par)
    ref = np.array([0.5, -0.3, 2.0])
    heights = []
    for tick in range(50 * 8):  # 8 s, position loop at 50 Hz
        pos, orn = p.getBasePositionAndOrientation(q.id, physicsClientId=client)
        lin, ang = p.getBaseVelocity(q.id, physicsClientId=client)
        rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        x = state_from_enu(
            np.array(pos) - [0, 0, q.half_height], np.array(lin), rot, rot.T @ np.array(ang)
        )
        a = ctl.desired_force(x, NED_TO_ENU @ ref, np.zeros(3), None, 0.02)
        force = tuple(NED_TO_ENU @ a)
        for k in range(5):
            if k % 2 == 0:
                orn = p.getBasePositionAndOrientation(q.id, physicsClientId=client)[1]
                ang = p.getBaseVelocity(q.id, physicsClientId=client)[1]
                w = att.rotor_speeds(p.getMatrixFromQuaternion(orn), ang, force, 0.0)
                assert all(0.0 <= wi <= par.max_rotor_speed for wi in w)
            q.apply_rotor_speeds(w)
            p.stepSimulation(physicsClientId=client)
        if tick >= 50 * 6:
            heights.append(pos[2] - q.half_height)
    pos = np.array(p.getBasePositionAndOrientation(q.id, physicsClientId=client)[0])
    pos[2] -= q.half_height
    assert np.linalg.norm(pos - ref) < 0.03
    assert max(abs(h - ref[2]) for h in heights) < 0.03  # steady over the last 2 s


def test_rotor_wrench_is_the_mixer_of_the_rotor_speeds(client):
    """A body at rest in zero gravity gets exactly the mixer's thrust and torques."""
    p.setGravity(0, 0, 0, physicsClientId=client)
    par = QuadrotorParams.agricultural()
    q = Quadrotor(client, par, (0.0, 0.0, 5.0))
    w = (520.0, 480.0, 510.0, 470.0)
    q.apply_rotor_speeds(w)
    p.stepSimulation(physicsClientId=client)
    lin, ang = p.getBaseVelocity(q.id, physicsClientId=client)
    dt = 1 / 250
    thrust = par.kappa * sum(x * x for x in w)
    assert lin[2] == pytest.approx(thrust / par.mass * dt, rel=1e-6)
    roll = par.arm_length * par.kappa * (w[3] ** 2 - w[1] ** 2)
    pitch = par.arm_length * par.kappa * (w[0] ** 2 - w[2] ** 2)
    yaw = par.beta * (w[0] ** 2 - w[1] ** 2 + w[2] ** 2 - w[3] ** 2)
    j = par.inertia
    # FRD torques -> FLU angular accelerations (x, -y, -z)
    assert ang[0] == pytest.approx(roll / j[0] * dt, rel=1e-3)
    assert ang[1] == pytest.approx(-pitch / j[1] * dt, rel=1e-3)
    assert ang[2] == pytest.approx(-yaw / j[2] * dt, rel=1e-3)


def test_diff_drive_follows_a_commanded_twist(client):
    par = DiffDriveParams()
    bot = DiffDrive(client, par, (0.0, 0.0, 0.3))
    v, w = 0.4, 0.35
    wl, wr = wheel_speeds(np.array(v), np.array(w), par)
    bot.drive(float(wl), float(wr))
    for _ in range(250 * 8):
        p.stepSimulation(physicsClientId=client)
    ideal = unicycle_step(np.array([0.0, 0.0, 0.3]), np.array(v), np.array(w), 8.0)
    pose = bot.pose()
    assert np.linalg.norm(pose[:2] - ideal[:2]) < 0.1  # 3.2 m driven
    assert abs(math.remainder(pose[2] - ideal[2], 2 * math.pi)) < 0.05


@settings(max_examples=300, deadline=None)
@given(
    euler=st.tuples(*[st.floats(-0.6, 0.6)] * 3),
    omega=st.tuples(*[st.floats(-3, 3)] * 3),
    acc=st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(2.0, 25)),
    yaw=st.floats(-3.0, 3.0),
    agricultural=st.booleans(),
)
def test_attitude_loop_is_the_controllers_inner_loop(euler, omega, acc, yaw, agricultural):
    """The scalar ENU/FLU attitude loop equals QuadrotorController's geometric PD and
    unmix (NED/FRD) for the same desired force: one law, two frames.  The position loop
    never asks for less than 0.2 g upwards, hence the range of the vertical part."""
    from hshc.control.quadrotor import QuadrotorController, state_from_enu

    prm = QuadrotorParams.agricultural() if agricultural else QuadrotorParams()
    rot = np.array(p.getMatrixFromQuaternion(p.getQuaternionFromEuler(euler))).reshape(3, 3)
    omega_world = np.array(omega)
    force_enu = prm.mass * np.array(acc)
    state = state_from_enu(np.zeros(3), np.zeros(3), rot, rot.T @ omega_world)
    ctl = QuadrotorController(prm)
    ctl.desired_force = lambda *_a, **_k: NED_TO_ENU @ force_enu  # type: ignore[method-assign]
    want = ctl.update(state, np.zeros(3), np.zeros(3), 0.004, yaw_ref=np.pi / 2 - yaw)
    got = AttitudeLoop(prm).rotor_speeds(
        tuple(rot.ravel()), tuple(omega_world), tuple(force_enu), yaw
    )
    np.testing.assert_allclose(got, want, rtol=1e-7, atol=1e-6 * prm.max_rotor_speed)


def test_importing_pybullet_prints_no_banner():
    """PyBullet's "build time" line is kept off stderr (hshc.sim._pb)."""
    import subprocess
    import sys

    r = subprocess.run(
        [sys.executable, "-c", "import hshc.sim._pb; print('ok')"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert r.stdout == "ok\n"
    assert r.stderr == ""


def test_lidar_gives_one_obstacle_point_per_obstacle_in_range(client):
    """O_i of eq. uo: a scan among three cubes (two in range of u^o, one farther) gives
    three obstacle points, each the nearest return of its cube, nearest first."""
    from hshc.sim.world.sensors import Lidar2D, obstacle_clusters

    box = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.3, 0.3, 0.3], physicsClientId=client)
    for x, y in ((1.2, 0.0), (-0.2, -1.5), (0.0, 3.5)):
        p.createMultiBody(0, box, basePosition=[x, y, 0.3], physicsClientId=client)
    lidar = Lidar2D(client, 360, 5.0, set())
    ranges, pts = lidar.scan(0.0, 0.0, 0.15, 0.0)
    obs = obstacle_clusters(ranges, pts, 5.0)
    assert len(obs) == 3
    assert np.allclose(obs[0], (0.9, 0.0), atol=1e-6)  # the near face of each
    assert np.allclose(obs[1], (0.0, -1.2), atol=0.02)  # its nearest point
    assert np.allclose(obs[2], (0.0, 3.2), atol=0.02)
    d = [math.hypot(*o) for o in obs]
    assert d == sorted(d) and math.isclose(d[0], float(ranges.min()), abs_tol=1e-6)
    assert obstacle_clusters(np.full(360, 5.0), pts, 5.0) == []  # nothing in range


def _model_param(name: str) -> float:
    import yaml

    root = __import__("pathlib").Path(__file__).resolve().parents[1]
    doc = yaml.safe_load((root / "models" / "ugv.yaml").read_text())
    return float(doc["parameters"][name]["value"])


def test_the_ugv_hull_lies_within_half_d_min_of_its_virtual_point(client):
    """The VP law keeps two VPs at least d_min apart; that keeps the hulls apart only if
    each hull lies within d_min / 2 of its VP (the look-ahead point, ell ahead of the
    axle) whatever the headings.  The first hull reached 0.30 m behind the axle, 0.45 m
    (= d_min / 2) behind the VP: two UGVs backing towards each other touched with their
    VPs 0.94 m apart (ten UGVs on case 1)."""
    d_min, ell = _model_param("d_min"), _model_param("ell")
    body = DiffDrive(client, DiffDriveParams(), (0.0, 0.0, 0.0))
    far = 0.0
    for link in (-1, 0, 1, 2):
        lo, hi = p.getAABB(body.id, link, physicsClientId=client)
        for x in (lo[0], hi[0]):
            for y in (lo[1], hi[1]):
                far = max(far, math.hypot(x - ell, y))
    # Bullet pads each box by its collision margin (some mm): the bound holds with room
    assert far < 0.5 * d_min - 0.01, far
