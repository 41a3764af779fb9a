# yaml-language-server: $schema=../../schemas/specification.schema.json
#
# H_C2 -- quiet sampling (POL12): no sensor starts sampling while a UGV is on the road.
# "On the road" is tracked per team (the spec cannot count UGVs): a UGV starting opens the
# road (q2), the first UGV finishing closes it (q1).  Only start_sampling (controllable)
# is restricted.
kind: specification
name: H_C2
description: "Sensors do not start sampling while the UGVs are on the road (POL12)."
policies: [POL12]
events:
  - sensor.start_sampling
  - ugv.start_mission
  - ugv.finish_mission
states:
  - {name: q1, initial: true, marked: true, description: "no UGV mission running"}
  - {name: q2, marked: true, description: "UGVs on the road"}
transitions:
  - {from: q1, event: sensor.start_sampling, to: q1}
  - {from: q1, event: ugv.start_mission, to: q2}
  - {from: q1, event: ugv.finish_mission, to: q1}
  - {from: q2, event: ugv.start_mission, to: q2}
  - {from: q2, event: ugv.finish_mission, to: q1}
