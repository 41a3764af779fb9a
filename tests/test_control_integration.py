"""The whole low-level stack on numpy plants: path -> target -> swarm VP -> robot tracker.

Scenario 2 / case 4 of the paper (straight path, no obstacles): the UAV leads at 2 m
altitude, two UGVs follow in formation, and the UGV distance is kept in 0.9-1.1 m
(Sec. 5.2.3, Fig. ``fig:rel_dist``).
"""

from __future__ import annotations

import numpy as np
import pytest

from hshc.control import (
    PathFollower,
    QuadrotorController,
    QuadrotorParams,
    SwarmController,
    UnicycleTracker,
    hover_state,
    rk4_step,
    unicycle_step,
)
from hshc.control.potentials import pairwise

CONTROL_DT = 0.02  # 50 Hz supervisor/log loop
SUBSTEPS = 5  # 250 Hz UAV control and physics
PATH = np.array([[0.0, 0.0], [6.0, 0.0]])  # 15 s at 0.4 m/s
DURATION = 18.0


def drive_ugv_pair(half_gap):
    """Two UGVs whose targets sit +/- half_gap beside one moving point; returns histories."""
    follow = PathFollower(PATH, speed=0.4, max_lead=0.5)
    offsets = np.array([[0.0, half_gap], [0.0, -half_gap]])
    tracker, swarm = UnicycleTracker(), SwarmController(comm_range=2.0)
    ugvs = np.array([[-0.15, 0.47, 0.0], [-0.15, -0.47, 0.0]])
    vps = tracker.lookahead_point(ugvs)  # d_i(0) = R_i(0), the tracked point
    vp_dist, robot_dist = [], []
    for _ in range(int(DURATION / CONTROL_DT)):
        centre, cvel = follow.step(CONTROL_DT, tracked=vps.mean(axis=0))
        targets, tvel = centre + offsets, np.tile(cvel, (2, 1))
        vps = swarm.step(vps, targets, np.empty((0, 2)), CONTROL_DT, target_velocities=tvel)
        v, w = tracker.command(ugvs, vps, swarm.velocity)
        ugvs = unicycle_step(ugvs, v, w, CONTROL_DT)
        vp_dist.append(pairwise(vps)[1][0, 1])
        robot_dist.append(np.linalg.norm(ugvs[0, :2] - ugvs[1, :2]))
    t = np.arange(1, len(vp_dist) + 1) * CONTROL_DT
    assert follow.done
    return t, np.array(vp_dist), np.array(robot_dist), ugvs


@pytest.mark.parametrize("half_gap", [0.5, 0.65])
def test_two_ugvs_keep_the_formation_band_on_a_straight_path(half_gap):
    """At half_gap 0.65 the targets are 1.3 m apart: only u^f keeps the pair within 1.1 m."""
    t, vp_dist, robot_dist, ugvs = drive_ugv_pair(half_gap)
    assert np.all((vp_dist > 0.9) & (vp_dist < 1.1))  # guaranteed by the step limiter
    late = robot_dist[t > 2.0]
    assert np.all((late >= 0.9) & (late <= 1.1))
    if half_gap == 0.5:
        assert abs(robot_dist[-1] - 1.0) < 0.01
        np.testing.assert_allclose(ugvs[:, :2], [[5.85, 0.5], [5.85, -0.5]], atol=0.02)
    else:
        assert 1.0 < robot_dist[-1] < 1.1


def test_uav_follows_its_swarm_vp_through_cruise_and_stop():
    follow = PathFollower(np.array([[1.0, 0.0], [5.0, 0.0]]), speed=0.4)  # 10 s, then stop
    swarm, quad = SwarmController(comm_range=2.0), QuadrotorParams()
    vp = np.array([[1.0, 0.0, -2.0]])  # NED, 2 m up
    ctl, uav = QuadrotorController(quad), hover_state(vp[0])
    err = []
    for _ in range(int(13.0 / CONTROL_DT)):
        lead, lvel = follow.step(CONTROL_DT)
        vp = swarm.step(vp, np.array([[*lead, -2.0]]), np.empty((0, 3)), CONTROL_DT, [[*lvel, 0]])
        for _ in range(SUBSTEPS):
            rotors = ctl.update(uav, vp[0], swarm.velocity[0], CONTROL_DT / SUBSTEPS)
            uav = rk4_step(uav, rotors, quad, CONTROL_DT / SUBSTEPS)
        err.append(np.linalg.norm(uav[:3] - vp[0]))
    t, err = np.arange(1, len(err) + 1) * CONTROL_DT, np.array(err)
    assert follow.done
    assert err[(t > 3.0) & (t < 10.0)].max() < 0.02  # cruise at 0.4 m/s
    assert err[t >= 10.0].max() < 0.08 and err[-1] < 0.015  # abrupt stop of the VP
    np.testing.assert_allclose(uav[:3], [5.0, 0.0, -2.0], atol=0.015)
