# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_A^1 -- flying procedure of the UAV (Ju & Son, Sec. 4.3, Fig. spec_1): POL1, POL2, POL7.
# States from the text: t1 the UAV is stopped; t2 the arming state "where the UAV operates
# and is assigned a desired goal" (we read "operates" as: armed, on the ground or hovering);
# t3 the UAV is driven along the given mission; t4 the UAV avoids obstacles.
#
# Reconstruction choices:
#  * t2 covers Arming and Hovering: take-off/landing do not change the phase, the mission
#    is assigned here (receive_mission only in t2: POL2) and it may only *start* from here
#    (start_mission t2 -> t3: "performed while the UAV is hovering", POL2).
#  * t3 is left only by the events that end a mission run: finish (POL7: the UAV then
#    remains hovering, t2), time-out, return to home -- or by an obstacle (t4).
#  * keep_mission (alpha15) and keep_hovering (alpha9) are not in the alphabet: the spec
#    does not restrict the controller-selection events.
# Finding (Sec. 4.4): K_A1 = L(H_A1 || G_A) is NOT controllable w.r.t. G_A.  Shortest
# witness: arm take_off keep_mission, after which the plant can finish_mission (alpha20, X;
# also time_out or detect_obstacle) which t2 does not allow: alpha15 in A3 (resume) lets
# the UAV fly without the spec's start_mission, so the spec still believes it hovers.  supcon(G_A, K_A1) (5 states,
# 21 transitions) disables keep_mission in A3 and keep_hovering in A4 (the pause/resume
# pair that bypasses start/finish) and keeps everything else.
kind: specification
name: H_A1
description: "UAV flying procedure: arm before take-off, mission assigned while arming and started from hover, hover after the mission (POL1, POL2, POL7)."
policies: [POL1, POL2, POL7]
events:
  - uav.arm
  - uav.disarm
  - uav.take_off
  - uav.land
  - uav.return_home
  - uav.start_mission
  - uav.receive_mission
  - uav.finish_mission
  - uav.time_out
  - uav.detect_obstacle
  - uav.detect_free
  - uav.keep_avoiding
  - uav.clear_mission
states:
  - {name: t1, initial: true, marked: true, description: "the UAV is stopped (Idle)"}
  - {name: t2, marked: true, description: "armed and operating (on the ground or hovering); goal assigned here"}
  - {name: t3, description: "driven along the given mission"}
  - {name: t4, description: "avoiding obstacles"}
transitions:
  - {from: t1, event: uav.arm, to: t2, description: "POL1: arming first"}
  - {from: t1, event: uav.clear_mission, to: t1}
  - {from: t2, event: uav.receive_mission, to: t2, description: "POL2: mission assigned while arming"}
  - {from: t2, event: uav.disarm, to: t1}
  - {from: t2, event: uav.clear_mission, to: t1}
  - {from: t2, event: uav.time_out, to: t1, description: "automatic disarm (plant A2 -> A1)"}
  - {from: t2, event: uav.take_off, to: t2, description: "POL1: take-off only when armed (t2)"}
  - {from: t2, event: uav.land, to: t2}
  - {from: t2, event: uav.return_home, to: t2}
  - {from: t2, event: uav.start_mission, to: t3, description: "POL2: performed while hovering"}
  - {from: t3, event: uav.finish_mission, to: t2, description: "POL7: at the end of the mission the UAV hovers"}
  - {from: t3, event: uav.time_out, to: t2}
  - {from: t3, event: uav.return_home, to: t2}
  - {from: t3, event: uav.detect_obstacle, to: t4}
  - {from: t4, event: uav.detect_obstacle, to: t4}
  - {from: t4, event: uav.keep_avoiding, to: t4}
  - {from: t4, event: uav.detect_free, to: t3}
  - {from: t4, event: uav.time_out, to: t2}
  - {from: t4, event: uav.return_home, to: t2}
