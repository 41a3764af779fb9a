# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_A^2 -- obstacle avoidance of the UAV (Ju & Son, Sec. 4.3, Fig. spec_2): POL8.
# Text: "if obstacles are found in o1 while the robot is in motion, the state transitions
# to o2; then the obstacle avoidance control alpha27 is allowed; while avoiding, the
# transitions o2 -> o3 are repeated before free space alpha26 occurs."
#
# Reconstruction choices:
#  * o2 = obstacle detected, avoidance not yet commanded: ONLY keep_avoiding may be
#    commanded (priority, POL8): keep_mission / keep_hovering are disabled.
#  * o3 = avoiding; a new detection (alpha24, which A5 can repeat) goes back to o2, so
#    o2 -> o3 repeats until free space.
#  * an avoidance episode ends by free space (alpha26) or is abandoned by the time-out
#    (alpha22) -- both uncontrollable.  Until then the mission may not (re)start:
#    start_mission is not allowed in o2/o3 ("avoidance is ... guaranteed").
#  * marked: o1 only (no episode open).
# Finding: K_A2 is NOT controllable w.r.t. G_A.  Shortest witness:
#   arm take_off start_mission detect_obstacle return_home, then start_mission (alpha14, X):
# return_home (alpha11, not in the alphabet) leaves Avoiding without closing the episode,
# the UAV hovers and its autopilot may start the mission, which o2 forbids.  The UGV has no
# such exit from Safety, which is why K_B2 is controllable.  supcon(G_A, K_A2) (6 states,
# 26 transitions) disables return_home in A5: avoidance is not interrupted by RTH.
kind: specification
name: H_A2
description: "UAV obstacle avoidance has priority and is not interrupted (POL8)."
policies: [POL8]
events:
  - uav.detect_obstacle
  - uav.detect_free
  - uav.keep_avoiding
  - uav.time_out
  - uav.start_mission
  - uav.keep_mission
  - uav.keep_hovering
states:
  - {name: o1, initial: true, marked: true, description: "moving / no obstacle episode open"}
  - {name: o2, description: "obstacle detected: avoidance must be commanded first"}
  - {name: o3, description: "avoiding (alpha27 commanded)"}
transitions:
  - {from: o1, event: uav.detect_obstacle, to: o2}
  - {from: o1, event: uav.start_mission, to: o1}
  - {from: o1, event: uav.keep_mission, to: o1}
  - {from: o1, event: uav.keep_hovering, to: o1}
  - {from: o1, event: uav.time_out, to: o1}
  - {from: o2, event: uav.detect_obstacle, to: o2}
  - {from: o2, event: uav.keep_avoiding, to: o3, description: "POL8: avoidance control first"}
  - {from: o2, event: uav.detect_free, to: o1}
  - {from: o2, event: uav.time_out, to: o1}
  - {from: o3, event: uav.keep_avoiding, to: o3}
  - {from: o3, event: uav.detect_obstacle, to: o2, description: "o2 -> o3 repeats until free space"}
  - {from: o3, event: uav.detect_free, to: o1}
  - {from: o3, event: uav.time_out, to: o1}
