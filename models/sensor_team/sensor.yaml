# yaml-language-server: $schema=../../schemas/automaton.schema.json
kind: automaton
name: G_SENSOR
description: >-
  A ground sensor station of the orchard (a robot of a new kind for the scalability case
  of Ju & Son, Sec. 5.3/6): it samples the soil on command, and its data must be uploaded
  before the UGVs plan their mission.  It may fail while sampling and is then reset.
events:
  - {name: start_sampling, controllable: true, label: "γ1", description: "start a measurement"}
  - {name: sample_done, controllable: false, label: "γ2", description: "the measurement is complete"}
  - {name: upload, controllable: true, label: "γ3", description: "send the data to the team"}
  - {name: fault, controllable: false, label: "γ4", description: "the probe failed while sampling"}
  - {name: reset, controllable: true, label: "γ5", description: "reset the failed probe"}
states:
  - {name: C1, initial: true, marked: true, description: "idle"}
  - {name: C2, description: "sampling"}
  - {name: C3, description: "data ready, not uploaded"}
  - {name: C4, description: "failed"}
transitions:
  - {from: C1, event: start_sampling, to: C2}
  - {from: C2, event: sample_done, to: C3}
  - {from: C2, event: fault, to: C4}
  - {from: C3, event: upload, to: C1}
  - {from: C4, event: reset, to: C1}
