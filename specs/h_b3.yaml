# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_B^3 -- mission management of the UGVs (Ju & Son, Sec. 4.3, Fig. spec_6): POL9, POL10.
# Text: "the state s1 that receives the mission transitions to s2 when the mission begins.
# In s2 the mission is performed according to the controllable event beta15.  s2
# transitions to s4 when the mission is completed, and to s3 when the mission is cleared.
# In s3 and s4, when a new mission is received, the state transitions to s1."
#
# Reconstruction choices:
#  * initial state s3 (no mission / cleared); marked: s3 and s4 (mission over, POL10).
#  * role `ugv` bound to all UGVs: one team mission.  The first UGV to receive takes the
#    team to s1; the others receiving the same mission is not a new one (POL9: no
#    duplicates), so receive is a self-loop in s1 and s2; the first start takes s1 -> s2,
#    the others join; the first finish takes s2 -> s4 and the others may still finish
#    there (and in s1, if a new mission arrives before they do).
#  * POL10: in s4 (over) no UGV may start until a new mission is received.
#  * the spec does not foresee a UGV finishing a *cleared* mission: finish is not allowed
#    in s3.
# Finding: K_B3 is NOT controllable w.r.t. G_B^1 || ... || G_B^N (N >= 2).  Shortest witness
# (N = 2): ugv1.receive_mission ugv1.start_mission ugv1.network_connected
# ugv2.start_mission ugv2.clear_mission, then ugv1.finish_mission (beta20, X) is possible
# in the plant but not in s3.  supcon (N = 2: 30 states, 160 transitions) allows a UGV to
# clear the mission only when no other UGV is on the road.  With a single UGV (N = 1) the
# spec is controllable -- the paper's team has N = 2.
kind: specification
name: H_B3
description: "UGV mission management: one team mission at a time, wait for the next one when it is over (POL9, POL10)."
policies: [POL9, POL10]
events:
  - ugv.receive_mission
  - ugv.start_mission
  - ugv.finish_mission
  - ugv.keep_mission
  - ugv.clear_mission
states:
  - {name: s1, description: "mission received"}
  - {name: s2, description: "mission in progress (beta15 performs it)"}
  - {name: s3, initial: true, marked: true, description: "mission cleared / no mission"}
  - {name: s4, marked: true, description: "mission completed"}
transitions:
  - {from: s3, event: ugv.receive_mission, to: s1}
  - {from: s1, event: ugv.receive_mission, to: s1, description: "POL9: the same mission, not a new one"}
  - {from: s1, event: ugv.start_mission, to: s2}
  - {from: s1, event: ugv.finish_mission, to: s1, description: "a UGV still finishing the previous mission"}
  - {from: s1, event: ugv.keep_mission, to: s1}
  - {from: s2, event: ugv.start_mission, to: s2}
  - {from: s2, event: ugv.keep_mission, to: s2, description: "Sec. 4.3: the mission is performed by beta15"}
  - {from: s2, event: ugv.receive_mission, to: s2}
  - {from: s2, event: ugv.finish_mission, to: s4}
  - {from: s2, event: ugv.clear_mission, to: s3}
  - {from: s4, event: ugv.receive_mission, to: s1, description: "POL10: the next mission"}
  - {from: s4, event: ugv.finish_mission, to: s4}
  - {from: s4, event: ugv.keep_mission, to: s4}
