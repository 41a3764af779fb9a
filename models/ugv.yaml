# yaml-language-server: $schema=../schemas/hybrid_automaton.schema.json
#
# G_B -- hybrid automaton of one UGV (Ju & Son, Sec. 4.2, Fig. `fig:ugv`, Table `table_ev`).
#
# The figure is missing; reconstruction.  Fixed by the text: modes B1 Stationary, B2
# Navigation, B3 Safety, B4 Formation; initial B1, marked {B1, B4}; the 12 beta events of
# Table table_ev; 4 states, 13 transitions, 12 events; "in B4, beta4 (detect obstacle)
# leads to B3" (Sec. 4.2); "B2 -> B3 when an obstacle is detected" (Sec. 5.2.2); formation
# after the network connects (Sec. 5.2.3).
# 12 events and 13 transitions: every event labels exactly one transition except one; the
# text names two for beta4 (from B2 and from B4), so all other events label one transition
# each.  Their placement follows the event names; see docs/paper-models.md.
#
# Continuous part: unicycle (eq. ugv_kine) x, y, psi with linear/angular speed v, w; the VP
# d = (dx, dy) it tracks and the VP velocity u = (ux, uy) = d-dot of the swarm controller.
#
# Run time (see models/uav.yaml and docs/paper-models.md "Execution"): `source` names what the
# simulator measures; `control` lists the terms of d' = u^u + u^f + u^o a control event
# switches on (u_tracking: follow the planned route; u_formation: the formation potential
# with the neighbours N_i; u_obstacle: the obstacle potential); `flow.terms` are the terms on
# entering a mode by an event without `control`.  The generator asks to start as soon as the
# UGV holds a mission: that it must wait for the UAV's map (POL5) is S_B1's decision.
kind: hybrid_automaton
name: UGV
description: >-
  G_B, one UGV of Ju & Son (Sec. 4.2): Stationary, Navigation, Safety, Formation;
  4 states, 13 transitions, 12 events (Table table_ev).  Reconstructed; see
  docs/paper-models.md.
variables:
  - {name: x, unit: m, source: body.x, description: "position x_i (frame U)"}
  - {name: y, unit: m, source: body.y, description: "position y_i"}
  - {name: psi, unit: rad, source: body.yaw, description: "heading psi_i"}
  - {name: v, unit: m/s, initial: 0.0, source: body.speed, description: "linear speed nu_i (||R_i-dot||)"}
  - {name: w, unit: rad/s, initial: 0.0, source: body.yaw_rate, description: "angular speed omega_i"}
  - {name: dx, unit: m, source: vp.x, description: "virtual point d_i, x"}
  - {name: dy, unit: m, source: vp.y, description: "virtual point d_i, y"}
  - {name: ux, unit: m/s, initial: 0.0, source: vp.vx, description: "VP velocity d_i-dot, x"}
  - {name: uy, unit: m/s, initial: 0.0, source: vp.vy, description: "VP velocity d_i-dot, y"}
  - {name: tau, unit: s, initial: 0.0, source: clock, description: "mode clock for the settling bound of Stationary (d tau/dt = 1)"}
parameters:
  D_o: {value: 1.0, min: 0, unit: m, description: "obstacle threshold D_o (eq. uo): Safety below it"}
  D_hyst: {value: 0.3, min: 0, unit: m, description: "free space only beyond D_o + D_hyst"}
  D_f: {value: 1.0, min: 0, unit: m, description: "desired inter-robot distance D_f (Sec. 5.2.3: 1 m)"}
  d_min: {value: 0.9, min: 0, unit: m, description: "lower asymptote of Phi^f (Sec. 5.2.3: 0.9 m)"}
  d_max: {value: 1.1, min: 0, unit: m, description: "upper asymptote of Phi^f (Sec. 5.2.3: 1.1 m)"}
  v_eps: {value: 0.02, min: 0, unit: m/s, description: "stopped when |v| <= v_eps"}
  v_max: {value: 0.5, min: 0, unit: m/s, description: "speed limit"}
  k_u: {value: 1.5, min: 0, unit: 1/s, description: "proportional gain K_P of the tracking PID u^u"}
  k_i: {value: 0.2, min: 0, unit: 1/s^2, description: "integral gain K_I of the tracking PID u^u"}
  T_P: {value: 1.0, min: 0, unit: s, description: "ramp of the gain schedule K_P(t) = k_u min(1, t_on / T_P) after u^u switches on (docs/control.md)"}
  k_b: {value: 2.0, min: 0, unit: 1/s, description: "turn rate of the formation's shape term (column or line abreast, docs/control.md)"}
  v_b: {value: 0.2, min: 0, unit: m/s, description: "largest speed the shape term gives a VP (the robots follow the turn)"}
  k_f: {value: 0.01, min: 0, unit: m/s, description: "gain of the formation potential Phi^f"}
  k_o: {value: 0.08, min: 0, unit: m^3/s, description: "gain eta of the obstacle potential Phi^o"}
  ell: {value: 0.15, min: 0, unit: m, description: "look-ahead of the unicycle tracker (the VP is held this far ahead)"}
  k_psi: {value: 1.5, min: 0, unit: 1/s, description: "gain of the unicycle tracker"}
  D_h: {value: 0.5, min: 0, unit: m, description: "hull guard: below this clearance of the body (its lidar), u^o also pushes the VP away from the obstacle point nearest the body (the body, which tracks the VP from behind, can cut a corner the VP goes round; its half diagonal is 0.27 m)"}
  goal_tol: {value: 0.3, min: 0, unit: m, description: "mission finished within this distance of the target"}
  T_stop: {value: 3.0, min: 0, unit: s, description: "settling bound: a UGV entering Stationary has stopped within this time (case 1: 0.45 s from 0.40 m/s)"}
signals:
  - {name: obstacle_distance, unit: m, source: lidar.min_range, description: "distance ||d_i - d^o_j|| to the nearest obstacle (lidar)"}
  # network.connected (hshc/sim/world/network.py): this UGV is in the UAV's connected component of the
  # radio graph C (edges: robots within comm.range, multi-hop) and, with more than one UGV, has
  # a UGV of N_i within comm.formation_range (a formation neighbour).
  - {name: network_connected, type: bool, source: network.connected, description: "in the UAV's component of the radio graph C, with a formation neighbour in N_i"}
  - {name: mission_uploaded, type: bool, source: mission.uploaded, description: "the ground station has sent a mission that is not received yet"}
  - {name: mission_loaded, type: bool, source: mission.loaded, description: "a received mission that is not started yet"}
  - {name: goal_distance, unit: m, source: mission.goal_distance, description: "distance still to go to the mission target: the shared target's remaining route (it stops where the column's head is at the target) plus the distance of the centre of the UGV's connected formation to the mean of its members' places there; a member whose mission finished counts as arrived (docs/simulation.md)"}
  - {name: drive_ok, type: bool, source: drive.ok, description: "the wheels turn as commanded (the drive reports no stall: motor current, encoders)"}
events:
  - {name: start_mission, controllable: true, label: "β1", effect: mission.start, description: "Start mission"}
  - {name: detect_obstacle, controllable: false, label: "β4", priority: 0, description: "Detect obstacles"}
  - {name: detect_free, controllable: false, label: "β6", priority: 1, description: "Detect free space"}
  - {name: keep_avoiding, controllable: true, label: "β7", control: [u_tracking, u_obstacle], description: "Keep avoiding: obstacle-avoidance control input"}
  - {name: network_connected, controllable: false, label: "β10", priority: 3, description: "Network connected"}
  - {name: network_disconnected, controllable: false, label: "β12", priority: 2, description: "Network disconnected"}
  - {name: keep_formation, controllable: true, label: "β13", control: [u_tracking, u_formation], description: "Keep formation: formation control input (Sec. 5.2.3)"}
  - {name: keep_mission, controllable: true, label: "β15", control: [u_tracking], description: "Keep mission: path-following control input"}
  - {name: receive_mission, controllable: false, label: "β18", priority: 7, effect: mission.receive, description: "Receive mission"}
  - {name: finish_mission, controllable: false, label: "β20", priority: 5, effect: mission.finish, description: "Finish mission"}
  - {name: clear_mission, controllable: true, label: "β21", effect: mission.clear, description: "Clear mission (abort: stop and drop the mission)"}
  - {name: break_formation, controllable: true, label: "β23", description: "Break formation"}
states:
  - name: B1
    description: "Stationary: stopped, waiting for / holding a mission"
    initial: true
    marked: true
    flow: {controller: park}
    # stopped -- or stopping for at most T_stop after the jump into B1 (which resets tau)
    invariant: "abs(v) <= v_eps or tau < T_stop"
  - name: B2
    description: "Navigation: the VP follows the planned path (u^u), obstacle-free"
    flow: &drive {controller: drive, params: {speed_limit: "v_max", tracking_gain: "k_u", tracking_integral: "k_i", tracking_ramp: "T_P", shape_gain: "k_b", shape_speed: "v_b", spacing: "D_f", spacing_min: "d_min", spacing_max: "d_max", formation_gain: "k_f", obstacle_range: "D_o", obstacle_gain: "k_o", lookahead: "ell", heading_gain: "k_psi", hull_guard: "D_h"}}
    invariant: "obstacle_distance >= D_o"
  - name: B3
    description: "Safety: obstacle avoidance (u^o dominates)"
    flow: {controller: drive, terms: [u_obstacle], params: {speed_limit: "v_max", tracking_gain: "k_u", tracking_integral: "k_i", tracking_ramp: "T_P", shape_gain: "k_b", shape_speed: "v_b", spacing: "D_f", spacing_min: "d_min", spacing_max: "d_max", formation_gain: "k_f", obstacle_range: "D_o", obstacle_gain: "k_o", lookahead: "ell", heading_gain: "k_psi", hull_guard: "D_h"}}
    # Sec. 4.2: ||R_i-dot|| > 0, ||d_i-dot|| > 0 and ||d_i - d^o_j|| < D_o (we allow the
    # hysteresis band up to D_o + D_hyst, where free space is declared).  A UGV whose
    # wheels are stuck (its drive reports the stall: drive_ok false) does not move, and
    # holds its VP (which would otherwise run ahead of the body): the model claims motion
    # only of a working drive (issue 16, docs/paper-models.md).
    invariant: "(not drive_ok or (abs(v) > 0 and norm(ux, uy) > 0)) and obstacle_distance < D_o + D_hyst"
  - name: B4
    description: "Formation: formation control u^f with the team, following the path"
    marked: true
    flow: {controller: drive, terms: [u_tracking], params: {speed_limit: "v_max", tracking_gain: "k_u", tracking_integral: "k_i", tracking_ramp: "T_P", shape_gain: "k_b", shape_speed: "v_b", spacing: "D_f", spacing_min: "d_min", spacing_max: "d_max", formation_gain: "k_f", obstacle_range: "D_o", obstacle_gain: "k_o", lookahead: "ell", heading_gain: "k_psi", hull_guard: "D_h"}}
    invariant: "network_connected and obstacle_distance >= D_o"
transitions:
  # ---- B1 Stationary (2): POL5, mission received and started while stopped
  - {from: B1, event: receive_mission, to: B1, guard: "mission_uploaded",
     description: "POL5: the mission is received while stopped (self-loop)"}
  - {from: B1, event: start_mission, to: B2,
     description: "POL5: the UGV starts from Stationary"}
  # ---- B2 Navigation (4)
  - {from: B2, event: keep_mission, to: B2,
     description: "Sec. 4.3: 'in s2 the mission is performed according to beta15' (path following)"}
  - {from: B2, event: detect_obstacle, to: B3, guard: "obstacle_distance < D_o",
     description: "Sec. 5.2.2: B2 -> B3 when an obstacle is detected"}
  - {from: B2, event: network_connected, to: B4, guard: "network_connected",
     description: "Sec. 5.2.3 / POL4: the formation is formed after the network connects"}
  - {from: B2, event: clear_mission, to: B1, reset: {tau: 0},
     description: "choice: clearing the mission during navigation stops the UGV (H_B3: s2 -> s3)"}
  # ---- B3 Safety (2)
  - {from: B3, event: keep_avoiding, to: B3,
     description: "Sec. 4.2: in B3 the avoidance event beta7 is allowed by the supervisor"}
  - {from: B3, event: detect_free, to: B2, guard: "obstacle_distance > D_o + D_hyst",
     description: "free space (with hysteresis) -> back to navigation; B3 has no other exit"}
  # ---- B4 Formation (5)
  - {from: B4, event: keep_formation, to: B4,
     description: "formation control input (Sec. 5.2.3)"}
  - {from: B4, event: detect_obstacle, to: B3, guard: "obstacle_distance < D_o",
     description: "given in Sec. 4.2: in B4, beta4 leads to B3"}
  - {from: B4, event: network_disconnected, to: B2, guard: "not network_connected",
     description: "formation lost with the network -> plain navigation"}
  - {from: B4, event: break_formation, to: B2,
     description: "commanded end of the formation -> plain navigation"}
  - {from: B4, event: finish_mission, to: B1, guard: "goal_distance < goal_tol", reset: {tau: 0},
     description: "choice: the mission ends in formation (POL6), then the UGV stops (POL7)"}
# The UGV's event generator (Sec. 5.3): its own mode and signals only.
generator:
  - {event: keep_avoiding, in: [B3], priority: 0, description: "avoid at once (POL8)"}
  - {event: start_mission, in: [B1], when: "mission_loaded", priority: 1,
     description: "start as soon as a mission is held; S_B1 makes it wait for the UAV's map"}
  - {event: keep_formation, in: [B4], priority: 2}
  - {event: keep_mission, in: [B2], priority: 3}
