# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_B^2 -- obstacle avoidance of the UGVs (Ju & Son, Sec. 4.3, Fig. spec_5): POL8.
# Same shape as H_A2 (v1, v2, v3 for o1, o2, o3): a detection (beta4) leads v1 -> v2, where
# only the avoidance control beta7 may be commanded (priority: keep_mission beta15 and
# keep_formation beta13 are disabled); beta7 leads to v3; a new detection goes back to v2
# ("v2 -> v3 repeated before free space beta6"); free space returns to v1.
# Role `ugv` is bound to all UGVs: the state is the team's -- v2 means "some UGV has an
# unanswered detection", so the team's next command is an avoidance command.  Because of
# that v1 and v3 also allow beta6/beta7 of a UGV that is still in Safety after another
# UGV's free space closed the episode.
# Finding: K_B2 is controllable and nonblocking w.r.t. G_B^1 || ... || G_B^N (beta4 and beta6
# are allowed in every state; Safety has no exit but free space), so S_B2 = K_B2.
kind: specification
name: H_B2
description: "UGV obstacle avoidance has priority over path following and formation keeping (POL8)."
policies: [POL8]
events:
  - ugv.detect_obstacle
  - ugv.detect_free
  - ugv.keep_avoiding
  - ugv.keep_mission
  - ugv.keep_formation
states:
  - {name: v1, initial: true, marked: true, description: "moving, no unanswered detection"}
  - {name: v2, description: "obstacle detected: avoidance first"}
  - {name: v3, marked: true, description: "avoiding"}
transitions:
  - {from: v1, event: ugv.detect_obstacle, to: v2}
  - {from: v1, event: ugv.detect_free, to: v1}
  - {from: v1, event: ugv.keep_avoiding, to: v1}
  - {from: v1, event: ugv.keep_mission, to: v1}
  - {from: v1, event: ugv.keep_formation, to: v1}
  - {from: v2, event: ugv.detect_obstacle, to: v2}
  - {from: v2, event: ugv.keep_avoiding, to: v3, description: "POL8: avoidance control first"}
  - {from: v2, event: ugv.detect_free, to: v1}
  - {from: v3, event: ugv.keep_avoiding, to: v3}
  - {from: v3, event: ugv.detect_obstacle, to: v2, description: "v2 -> v3 repeats until free space"}
  - {from: v3, event: ugv.detect_free, to: v1}
  - {from: v3, event: ugv.keep_mission, to: v3}
  - {from: v3, event: ugv.keep_formation, to: v3}
