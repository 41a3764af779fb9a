# yaml-language-server: $schema=../schemas/hybrid_automaton.schema.json
#
# F_B -- the fault subplant of one UGV (issue 16; the paper names failure diagnosis as the
# next step, Sec. 5.3 and 6).  It is a separate automaton per UGV, synchronized with G_B in
# the system file models/field_team_faults.yaml, so that G_A and G_B stay exactly as the
# paper gives them (4 states, 13 transitions, 12 events) and the composition shows the
# scalability of the modular approach: adding a failure mode adds a component and a
# specification, not states to the robot's automaton.
#
# Two uncontrollable fault events, raised by guards over the UGV's own health signals:
#   sensor_fault -- the lidar reports a failure (lidar.ok false: no returns any more);
#   link_lost    -- the UGV's radio is dead (radio.ok false: no map, no neighbours).
# and their recoveries sensor_restored / link_restored (the guard's signal is true again).
# A recovery is possible but never forced: in DES terms it keeps a marked state reachable
# (nonblocking), in the simulator a failure without end (no `duration`) makes the mission
# impossible and the run ends stalled in a safe state (end_reason in summary.json).
#
# The subplant has no body: its instance (ugv1_faults) is attached to the robot its name
# starts with (ugv1) and reads that robot's quantities; its modes declare no flow.
kind: hybrid_automaton
name: UGV_FAULTS
description: >-
  F_B, the fault subplant of one UGV: lidar failure and radio link loss as uncontrollable
  events (issue 16).
signals:
  - {name: lidar_ok, type: bool, source: lidar.ok, description: "the lidar delivers returns (false after a lidar failure)"}
  - {name: link_ok, type: bool, source: radio.ok, description: "the UGV's radio works (false after a link loss)"}
events:
  - {name: sensor_fault, controllable: false, priority: 0, description: "Lidar failure detected"}
  - {name: link_lost, controllable: false, priority: 1, description: "Radio link lost"}
  - {name: sensor_restored, controllable: false, priority: 2, description: "Lidar works again"}
  - {name: link_restored, controllable: false, priority: 3, description: "Radio link works again"}
states:
  - {name: F_ok, initial: true, marked: true, description: "healthy"}
  - {name: F_lidar, description: "lidar failed"}
  - {name: F_link, description: "radio link lost"}
  - {name: F_both, description: "lidar failed and radio link lost"}
transitions:
  - {from: F_ok, event: sensor_fault, to: F_lidar, guard: "not lidar_ok"}
  - {from: F_ok, event: link_lost, to: F_link, guard: "not link_ok"}
  - {from: F_lidar, event: link_lost, to: F_both, guard: "not link_ok"}
  - {from: F_link, event: sensor_fault, to: F_both, guard: "not lidar_ok"}
  - {from: F_lidar, event: sensor_restored, to: F_ok, guard: "lidar_ok"}
  - {from: F_both, event: sensor_restored, to: F_link, guard: "lidar_ok"}
  - {from: F_link, event: link_restored, to: F_ok, guard: "link_ok"}
  - {from: F_both, event: link_restored, to: F_lidar, guard: "link_ok"}
