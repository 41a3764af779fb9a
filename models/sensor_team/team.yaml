# yaml-language-server: $schema=../../schemas/system.schema.json
#
# The scalability case (Ju & Son, Sec. 5.3, 6): a robot of a new kind joins the field team
# with YAML only -- n_sensor ground sensor stations (sensor.yaml) and two specifications
# for them (h_c1.yaml, h_c2.yaml), next to the paper's six, unchanged.  Two groups of
# identical instances (UGVs and sensors) are reduced by the symmetry method at once.
# See docs/paper-models.md, "Scaling".
kind: system
name: field_team_sensors
description: "Ju & Son's field team plus n_sensor ground sensors (a robot of a new kind)."
parameters: {n_ugv: 2, n_sensor: 2}
policies: policies.yaml
instances:
  - {name: uav, model: ../uav.yaml}
  - {name: "ugv{i}", model: ../ugv.yaml, count: n_ugv}
  - {name: "sensor{i}", model: sensor.yaml, count: n_sensor}
shared_events: []
specifications:
  - {name: H_A1, file: ../../specs/h_a1.yaml, bind: {uav: uav}}
  - {name: H_A2, file: ../../specs/h_a2.yaml, bind: {uav: uav}}
  - {name: H_A3, file: ../../specs/h_a3.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B1, file: ../../specs/h_b1.yaml, bind: {uav: uav, ugv: all}}
  - {name: H_B2, file: ../../specs/h_b2.yaml, bind: {ugv: all}}
  - {name: H_B3, file: ../../specs/h_b3.yaml, bind: {ugv: all}}
  - {name: H_C1, file: h_c1.yaml, bind: {sensor: all, ugv: all}}
  - {name: H_C2, file: h_c2.yaml, bind: {sensor: all, ugv: all}}
synthesis: {mode: modular}
