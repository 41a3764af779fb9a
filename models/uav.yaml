# yaml-language-server: $schema=../schemas/hybrid_automaton.schema.json
#
# G_A -- hybrid automaton of the UAV (Ju & Son, Sec. 4.2, Fig. `fig:uav`, Table `table_ev`).
#
# The paper's figure is missing; this is a reconstruction.  What the text fixes:
#   * modes A1 Idle ("Ideal" in the source), A2 Arming, A3 Hovering, A4 Flying, A5 Avoiding;
#     initial A1, marked {A1, A3};
#   * the 15 events of Table `table_ev` with their labels and controllability;
#   * 5 states, 23 transitions, 15 events;
#   * "if alpha5 occurs in A2 the state transitions to A3";
#   * Sec. 5.2.1 / 5.2.2 mission run: A1 -> A2 (mission assigned while arming) -> A3 (take off,
#     hover) -> A4 (mission) -> A3 (mission finished, hover while the UGVs work) -> A2 (land)
#     -> A1 (mission cleared).
# Everything else (which transition each remaining event labels) is our choice; each choice
# is explained next to the transition and in docs/paper-models.md.  The 23 transitions were
# checked with libFAUDES and the hshc engine against every finding of Sec. 4.4
# (tests/test_paper_models.py).
#
# Continuous part (Sec. 2 and 4.2): p = (px, py, h) position of the robot R_i (h = height),
# v = (vx, vy, vz) its velocity, d = (dx, dy, dz) the virtual point (VP) it follows and
# u = (ux, uy, uz) = d-dot, the VP velocity produced by the distributed swarm controller
# u^f + u^o + u^u (eq. pit).  Initial continuous state: h = 0, p-dot = 0, d-dot = 0.
# `tau` is a mode clock (reset to 0 by every jump that needs it) used by the time-out guards
# and by the settling bounds of the invariants.
#
# Run time (Sec. 4.2, 5.3; docs/paper-models.md "Execution"): every variable and signal names
# the quantity the simulator measures for it (`source`).  Controllable events are control
# inputs: `control` lists the terms of the VP law d' = u^u + u^f + u^o the UAV runs after the
# event (u_station: hold the mission route's current point; u_tracking: advance along the
# route; u_home: the home point at cruise height; u_descend: straight down; u_obstacle: the
# obstacle potential); a mode's `flow.terms` are the terms on entering it by an event without
# `control`.  `effect` is the step of the mission life cycle an event performs.  The
# `generator` is the UAV's own event generator: it asks for what its mission wants from its
# own mode and signals, never from another robot's; the supervisors decide.
kind: hybrid_automaton
name: UAV
description: >-
  G_A, the UAV of Ju & Son (Sec. 4.2): Idle, Arming, Hovering, Flying, Avoiding;
  5 states, 23 transitions, 15 events (Table table_ev).  Reconstructed; see
  docs/paper-models.md.
variables:
  - {name: px, unit: m, source: body.x, description: "position of the UAV, north (R_i)"}
  - {name: py, unit: m, source: body.y, description: "position of the UAV, east"}
  - {name: h, unit: m, initial: 0.0, source: body.z, description: "height h_i above ground"}
  - {name: vx, unit: m/s, source: body.vx, description: "velocity of the UAV (R_i-dot), x"}
  - {name: vy, unit: m/s, source: body.vy, description: "velocity, y"}
  - {name: vz, unit: m/s, source: body.vz, description: "velocity, vertical"}
  - {name: dx, unit: m, source: vp.x, description: "virtual point d_i, x"}
  - {name: dy, unit: m, source: vp.y, description: "virtual point d_i, y"}
  - {name: dz, unit: m, source: vp.z, description: "virtual point d_i, height"}
  - {name: ux, unit: m/s, initial: 0.0, source: vp.vx, description: "VP velocity d_i-dot = u^f + u^o + u^u, x"}
  - {name: uy, unit: m/s, initial: 0.0, source: vp.vy, description: "VP velocity, y"}
  - {name: uz, unit: m/s, initial: 0.0, source: vp.vz, description: "VP velocity, vertical"}
  - {name: tau, unit: s, initial: 0.0, source: clock, description: "mode clock for the time-out guards and settling bounds (d tau/dt = 1)"}
parameters:
  D_o: {value: 1.5, min: 0, unit: m, description: "obstacle threshold D_o of u^o (eq. uo): detect obstacle below it"}
  D_hyst: {value: 0.3, min: 0, unit: m, description: "hysteresis: free space only beyond D_o + D_hyst (no chattering)"}
  h_hover: {value: 3.0, min: 0, unit: m, description: "hover / take-off height"}
  h_eps: {value: 0.05, min: 0, unit: m, description: "on the ground when h <= h_eps"}
  v_eps: {value: 0.15, min: 0, unit: m/s, description: "'velocity close to zero' (Sec. 4.2, state A3)"}
  v_max: {value: 2.0, min: 0, unit: m/s, description: "VP speed limit (saturation of d-dot)"}
  v_land: {value: 0.8, min: 0, unit: m/s, description: "descent speed of the VP after land"}
  k_u: {value: 1.5, min: 0, unit: 1/s, description: "proportional gain of the tracking term u^u"}
  k_o: {value: 0.2, min: 0, unit: m^3/s, description: "gain eta of the obstacle potential Phi^o"}
  goal_tol: {value: 0.3, min: 0, unit: m, description: "mission finished when the last waypoint is this close"}
  T_arm: {value: 10.0, min: 0, unit: s, description: "auto-disarm when armed this long without taking off"}
  T_mission: {value: 300.0, min: 0, unit: s, description: "mission time limit in Flying"}
  T_avoid: {value: 30.0, min: 0, unit: s, description: "an avoidance manoeuvre is abandoned after this long"}
  T_land: {value: 8.0, min: 0, unit: s, description: "settling bound: after land the UAV is on the ground within this time (case 1: 3.7 s from 3 m to touch-down)"}
  T_settle: {value: 10.0, min: 0, unit: s, description: "settling bound: after a commanded move into Hovering the velocity is close to zero within this time (climb to h_hover, stop at the relay point, flight home)"}
  v_gust: {value: 0.5, min: 0, unit: m/s, description: "disturbance bound in Hovering: the velocity under a horizontal gust force up to F_gust stays below this (station keeping, peak 0.106 m/s per N measured)"}
  D_hold: {value: 0.25, min: 0, unit: m, description: "disturbance bound in Hovering: under a gust up to F_gust the UAV stays this close to its VP (peak 0.05 m per N measured)"}
  F_gust: {value: 4.0, min: 0, unit: N, description: "largest horizontal gust force the Hovering invariant claims (27 % of the 1.5 kg UAV's weight, 39 % of its 35-degree tilt authority); documentation of the v_gust / D_hold bound, not read by an expression"}
signals:
  - {name: obstacle_distance, unit: m, source: lidar.min_range, description: "distance ||d_i - d^o_j|| from the VP to the nearest obstacle (lidar)"}
  - {name: mission_uploaded, type: bool, source: mission.uploaded, description: "the ground station has sent a mission that is not received yet"}
  - {name: mission_loaded, type: bool, source: mission.loaded, description: "a received mission is stored on board and not yet flown"}
  - {name: mission_active, type: bool, source: mission.active, description: "this UAV's own mission is started and not finished"}
  - {name: mission_finished, type: bool, source: mission.finished, description: "this UAV's own mission is finished and not cleared"}
  - {name: goal_distance, unit: m, source: mission.goal_distance, description: "distance from the UAV to the last waypoint of its mission"}
  - {name: control_active, type: bool, source: control.active, description: "a control command is input to the VP (at least one term of d-dot runs)"}
events:
  # Table table_ev; odd label = controllable (O), even = uncontrollable (X).
  - {name: arm, controllable: true, label: "α1", description: "Arm"}
  - {name: disarm, controllable: true, label: "α3", description: "Disarm"}
  - {name: take_off, controllable: true, label: "α5", control: [u_station], description: "Take off: climb to the mission route's start at cruise height"}
  - {name: land, controllable: true, label: "α7", control: [u_descend], description: "Land: descend where the UAV is"}
  - {name: keep_hovering, controllable: true, label: "α9", control: [u_station], description: "Keep hovering: (re)select the hover controller"}
  - {name: return_home, controllable: true, label: "α11", control: [u_home], description: "Return to home"}
  - {name: start_mission, controllable: false, label: "α14", priority: 6, effect: mission.start, description: "Start mission (the autopilot starts the loaded mission)"}
  - {name: keep_mission, controllable: true, label: "α15", control: [u_tracking], description: "Keep mission: (re)select the VP-tracking mission controller"}
  - {name: receive_mission, controllable: false, label: "α18", priority: 7, effect: mission.receive, description: "Receive mission"}
  - {name: finish_mission, controllable: false, label: "α20", priority: 5, effect: mission.finish, description: "Finish mission"}
  - {name: time_out, controllable: false, label: "α22", priority: 4, description: "Time out"}
  - {name: detect_obstacle, controllable: false, label: "α24", priority: 0, description: "Detect obstacles"}
  - {name: detect_free, controllable: false, label: "α26", priority: 1, description: "Detect free space"}
  - {name: keep_avoiding, controllable: true, label: "α27", control: [u_tracking, u_obstacle], description: "Keep avoiding: (re)select the obstacle-avoidance controller"}
  # alpha29 "Clear mission": the table marks it X (uncontrollable) but it is odd-numbered and
  # the text says "odd-numbered events are controllable".  We follow the parity rule:
  #  (1) the rule is stated in the text and holds for all other 26 events;
  #  (2) the seed tool TCT *derives* controllability from the parity of the event code, so
  #      in the authors' own TCT model alpha29 cannot have been uncontrollable;
  #  (3) the UGV's "Clear mission" beta21 is controllable (O);
  #  (4) Sec. 5.2.1: the experiment ends when the mission is cleared -- a decision taken
  #      by the mission logic, i.e. a command, not an observation.
  # Every finding of Sec. 4.4 holds under both readings (tests/test_paper_models.py
  # re-checks them with alpha29 uncontrollable).
  - {name: clear_mission, controllable: true, label: "α29", effect: mission.clear, description: "Clear mission (table: X; parity rule and TCT: controllable -- see comment)"}
states:
  - name: A1
    description: "Idle ('Ideal' in the source): on the ground, motors off"
    initial: true
    marked: true
    flow: {controller: motors_off}
    invariant: "h <= h_eps and norm(vx, vy, vz) <= v_eps and norm(ux, uy, uz) == 0"
  - name: A2
    description: "Arming: on the ground, motors armed; the mission is assigned here (POL2)"
    flow: &fly {controller: quadrotor, params: {cruise_height: "h_hover", speed_limit: "v_max", tracking_gain: "k_u", obstacle_range: "D_o", obstacle_gain: "k_o", landing_speed: "v_land"}}
    # On the ground -- or, after `land` (which resets tau), settling onto it for at most
    # T_land: the descent that `land` commands happens in A2 (execution, docs/paper-models.md).
    invariant: "(h <= h_eps and norm(vx, vy, vz) <= v_eps) or tau < T_land"
  - name: A3
    description: "Hovering: airborne, velocity close to zero, VP commanded (Sec. 4.2)"
    marked: true
    # entered by an uncontrollable event (mission finished, time-out) the autopilot holds
    # the route's current point; alpha9 / alpha11 select hover / return home explicitly
    flow: {controller: quadrotor, terms: [u_station], params: {cruise_height: "h_hover", speed_limit: "v_max", tracking_gain: "k_u", obstacle_range: "D_o", obstacle_gain: "k_o", landing_speed: "v_land"}}
    # Sec. 4.2: h_i > 0, velocity close to zero, ||d_i-dot|| > 0 ("a control command is input
    # to the VP": control_active).  Every jump into A3 resets tau; the velocity is close to zero
    # once the commanded move (climb, stop at the relay point, flight home) has settled.
    # Under a disturbance (issue 16: a wind gust, a horizontal force up to F_gust) the
    # station-keeping loop cannot keep the velocity below v_eps -- a 3 N step gives 0.32 m/s
    # for about 0.3 s, at the onset and again at the end of the gust, whatever the gains the
    # attitude loop allows -- but it holds the station: the UAV stays within D_hold of its VP
    # and slower than v_gust.  That is what Hovering claims (docs/paper-models.md, "Hovering
    # under a disturbance"); a stronger gust breaks the invariant (tests/test_sim_faults.py).
    invariant: "control_active and (tau < T_settle or (h > h_eps and (norm(vx, vy, vz) <= v_eps or (norm(px - dx, py - dy, h - dz) <= D_hold and norm(vx, vy, vz) <= v_gust))))"
  - name: A4
    description: "Flying: the VP tracks the mission path (u^u) with formation and obstacle terms"
    # entered by alpha14 (the autopilot starts the mission) or free space, the mission route
    # is flown at once: Flying's invariant (the VP moves) holds whatever the executive does
    flow: {controller: quadrotor, terms: [u_tracking], params: {cruise_height: "h_hover", speed_limit: "v_max", tracking_gain: "k_u", obstacle_range: "D_o", obstacle_gain: "k_o", landing_speed: "v_land"}}
    invariant: "h > 0 and norm(ux, uy, uz) > 0 and obstacle_distance >= D_o"
  - name: A5
    description: "Avoiding: the obstacle potential u^o dominates the VP velocity"
    flow: {controller: quadrotor, terms: [u_obstacle], params: {cruise_height: "h_hover", speed_limit: "v_max", tracking_gain: "k_u", obstacle_range: "D_o", obstacle_gain: "k_o", landing_speed: "v_land"}}
    invariant: "h > 0 and norm(ux, uy, uz) > 0 and obstacle_distance < D_o + D_hyst"
transitions:
  # ---- A1 Idle (2)
  - {from: A1, event: arm, to: A2, reset: {tau: 0},
     description: "POL1: arming comes first"}
  - {from: A1, event: clear_mission, to: A1,
     description: "choice: a stored mission can also be cleared when idle (no mode change)"}
  # ---- A2 Arming (5)
  - {from: A2, event: disarm, to: A1, guard: "h <= h_eps and norm(vx, vy, vz) <= v_eps",
     description: "Sec. 5.2.1 run ends in A1; disarm is the commanded way back (motors off at rest on the ground only)"}
  - {from: A2, event: take_off, to: A3, reset: {tau: 0},
     description: "given in Sec. 4.2: alpha5 in A2 leads to A3"}
  - {from: A2, event: receive_mission, to: A2, guard: "mission_uploaded",
     description: "Sec. 5.2.2 / POL2: the mission is assigned while arming (self-loop)"}
  - {from: A2, event: time_out, to: A1, guard: "tau >= T_arm and h <= h_eps and norm(vx, vy, vz) <= v_eps",
     description: "choice: armed too long on the ground without take-off -> automatic disarm (autopilot failsafe)"}
  - {from: A2, event: clear_mission, to: A1, guard: "h <= h_eps and norm(vx, vy, vz) <= v_eps",
     description: "Sec. 5.2.1: 'if the mission is cleared, the UAV state changes to A1' (at rest on the ground)"}
  # ---- A3 Hovering (5)
  - {from: A3, event: land, to: A2, reset: {tau: 0},
     description: "Sec. 5.2.1: land takes the UAV from hovering to arming; the arming
       clock restarts, so A2's time-out counts from touch-down and clear_mission (not
       time_out) ends the mission, in the paper's order"}
  - {from: A3, event: keep_hovering, to: A3,
     description: "hover controller stays selected (self-loop)"}
  - {from: A3, event: return_home, to: A3, reset: {tau: 0},
     description: "choice: return to the home point in hover mode"}
  - {from: A3, event: start_mission, to: A4, guard: "(mission_loaded or mission_active) and h >= h_hover - h_eps",
     reset: {tau: 0}, description: "POL2: the mission is performed (started) from hovering; the
       autopilot also restarts a mission that is still on board after a pause or a return
       home (H_A1 t2 -> t3, H_A3 m3 self-loop)"}
  - {from: A3, event: keep_mission, to: A4,
     description: "choice: resume the mission controller from hover (pair of A4 -keep_hovering-> A3)"}
  # ---- A4 Flying (6)
  - {from: A4, event: keep_mission, to: A4,
     description: "VP-tracking mission controller stays selected (self-loop)"}
  - {from: A4, event: keep_hovering, to: A3, reset: {tau: 0},
     description: "choice: switch to the hover controller, i.e. pause the mission"}
  - {from: A4, event: return_home, to: A3, reset: {tau: 0},
     description: "choice: abort the mission, fly home and hover there"}
  - {from: A4, event: finish_mission, to: A3, guard: "goal_distance < goal_tol", reset: {tau: 0},
     description: "Sec. 5.2.1: after the mission the UAV hovers (POL7)"}
  - {from: A4, event: time_out, to: A3, guard: "tau >= T_mission", reset: {tau: 0},
     description: "choice: mission time limit -> stop and hover"}
  - {from: A4, event: detect_obstacle, to: A5, guard: "obstacle_distance < D_o", reset: {tau: 0},
     description: "nearest obstacle closer than D_o"}
  # ---- A5 Avoiding (5)
  - {from: A5, event: keep_avoiding, to: A5,
     description: "Sec. 4.3: alpha27, the avoidance control, is allowed while avoiding"}
  - {from: A5, event: detect_obstacle, to: A5, guard: "obstacle_distance < D_o",
     description: "a further obstacle is detected while avoiding (makes H_A2's o3 -> o2 repeatable)"}
  - {from: A5, event: detect_free, to: A4, guard: "obstacle_distance > D_o + D_hyst",
     description: "free space (with hysteresis) -> resume the mission"}
  - {from: A5, event: return_home, to: A3, reset: {tau: 0},
     description: "choice: return to home is possible in flight, also while avoiding (S_A2 disables it)"}
  - {from: A5, event: time_out, to: A3, guard: "tau >= T_avoid", reset: {tau: 0},
     description: "choice: an avoidance that does not succeed is abandoned; the UAV hovers"}
# The UAV's event generator (Sec. 5.3): what the UAV asks for, from its own mode and signals
# only.  It asks to land as soon as its own survey is finished; that it must wait for the
# UGVs (POL3) is S_A3's decision, not the generator's.
generator:
  - {event: keep_avoiding, in: [A5], priority: 0, description: "avoid at once (POL8)"}
  - {event: land, in: [A3], when: "mission_finished", priority: 1}
  - {event: clear_mission, when: "mission_finished", priority: 2}
  - {event: arm, in: [A1], when: "mission_uploaded or mission_loaded", priority: 3}
  - {event: take_off, in: [A2], when: "mission_loaded", priority: 4}
  - {event: keep_mission, in: [A4], priority: 5}
  - {event: keep_hovering, in: [A3], priority: 6}
