# yaml-language-server: $schema=../schemas/specification.schema.json
#
# H_B^1 -- navigation of the UGVs (Ju & Son, Sec. 4.3, Fig. spec_4): POL3 to POL7.  The
# paper names no states; ours are n1..n4.  Role `ugv` is bound to all UGVs (each `ugv.x`
# transition is one transition per UGV instance, same source and target): one spec for
# the whole team, as the paper's G_B^1, G_B^2 share one H_B1.
#
# Sec. 5.1.2: "A UAV first navigates ... and then shares the built map with the UGVs",
# Sec. 5.2.1: the UAV hovers while the UGVs' missions are in progress and lands when they
# are completed.  Hence:
#  n1 waiting for the UAV's map (marked)     UAV finish_mission -> n2
#  n2 map shared: the UGVs may start (marked) POL5: start (from Stationary) -> n3
#  n3 UGVs navigating                        POL7/POL3: the UAV may NOT land (keeps hovering);
#                                            POL6: break_formation disabled (missions are
#                                            performed in formation; POL4 -- formation as soon
#                                            as the network connects -- is the plant's B2->B4)
#  n4 a UGV completed                        POL7: the UGVs remain stopped (no start);
#                                            POL3: the UAV lands -> n1
# Only controllable events are restricted (start, land, break_formation); the uncontrollable
# ones of its alphabet (UAV and UGV finish_mission) are allowed everywhere.  Finding:
# K_B1 is controllable and nonblocking w.r.t. its local plant G_A || G_B^1 || ... || G_B^N
# and is used directly as S_B1.
kind: specification
name: H_B1
description: "UGV navigation: start after the UAV's map, keep the formation during the mission, stay stopped after it; the UAV hovers meanwhile (POL3-POL7)."
policies: [POL3, POL4, POL5, POL6, POL7]
events:
  - uav.finish_mission
  - uav.land
  - ugv.start_mission
  - ugv.finish_mission
  - ugv.break_formation
states:
  - {name: n1, initial: true, marked: true, description: "waiting for the UAV's map"}
  - {name: n2, marked: true, description: "map shared, UGVs may start"}
  - {name: n3, description: "UGVs navigating (UAV hovers)"}
  - {name: n4, description: "a UGV completed; UGVs stay stopped until the UAV has landed"}
transitions:
  - {from: n1, event: uav.finish_mission, to: n2}
  - {from: n1, event: uav.land, to: n1}
  - {from: n1, event: ugv.finish_mission, to: n1}
  - {from: n1, event: ugv.break_formation, to: n1}
  - {from: n2, event: ugv.start_mission, to: n3, description: "POL5"}
  - {from: n2, event: uav.finish_mission, to: n2}
  - {from: n2, event: uav.land, to: n1, description: "the UAV landed before the UGVs started: wait for a new map"}
  - {from: n2, event: ugv.finish_mission, to: n2}
  - {from: n2, event: ugv.break_formation, to: n2}
  - {from: n3, event: ugv.start_mission, to: n3, description: "the other UGVs start too"}
  - {from: n3, event: ugv.finish_mission, to: n4}
  - {from: n3, event: uav.finish_mission, to: n3}
  - {from: n4, event: uav.land, to: n1, description: "POL3"}
  - {from: n4, event: ugv.finish_mission, to: n4}
  - {from: n4, event: uav.finish_mission, to: n4}
  - {from: n4, event: ugv.break_formation, to: n4}
