# yaml-language-server: $schema=../schemas/system.schema.json
#
# The field team of models/field_team.yaml with its observation written out (issue 27):
# which of the other robots' events each robot receives, and over which link.  Every robot
# observes its own events; everything else reaches it as a message over the radio graph C
# (comm.range, comm.latency, comm.packet_loss of the scenario), hop by hop.
#
# The lists are what the localized supervisors need (`hshc synth models/field_team.yaml
# --localize`, report "events each robot must receive"), written per group so they hold
# for any n_ugv: the UAV (S_A3, S_B1) counts the UGVs' starts and finishes; each UGV hears
# the UAV's landing and mission events (S_A3, S_B1) and its teammates' mission,
# avoidance and network events (S_B2, S_B3).  A UGV hearing a teammate's event that none
# of its local controllers needs is listed by `--localize` as "hears, not needed" (with
# n_ugv 2, ugv2 does not need ugv1's network events); taking one out of a robot that
# needs it makes `--localize` say "does not hear" and `hshc simulate --supervisors local`
# refuse the system.
kind: system
name: field_team_observed
description: "Ju & Son's field team with each robot's observation declared: what it hears from the others, over the radio."
parameters: {n_ugv: 2}
policies: ../specs/policies.yaml
instances:
  - {name: uav, model: uav.yaml}
  - {name: "ugv{i}", model: ugv.yaml, count: n_ugv}
specifications:
  - {name: H_A1, file: ../specs/h_a1.yaml, bind: {uav: uav}}
  - {name: H_A2, file: ../specs/h_a2.yaml, bind: {uav: uav}}
  - {name: H_A3, file: ../specs/h_a3.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B1, file: ../specs/h_b1.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B2, file: ../specs/h_b2.yaml, bind: {ugv: all}}
  - {name: H_B3, file: ../specs/h_b3.yaml, bind: {ugv: all}}
synthesis: {mode: modular}
observation:
  - {robot: uav, hears: [ugv.start_mission, ugv.finish_mission], link: radio}
  - robot: ugv
    link: radio
    hears: [uav.land, uav.start_mission, uav.receive_mission, uav.finish_mission,
            uav.clear_mission, ugv.start_mission, ugv.detect_obstacle, ugv.detect_free,
            ugv.keep_avoiding, ugv.network_connected, ugv.network_disconnected,
            ugv.receive_mission, ugv.finish_mission, ugv.clear_mission, ugv.break_formation]
