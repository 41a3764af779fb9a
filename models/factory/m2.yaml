# yaml-language-server: $schema=../../schemas/hybrid_automaton.schema.json
kind: hybrid_automaton
name: M2
description: >-
  Machine 2: takes a part from the buffer and works on it.  Modelled as a hybrid
  automaton to show the continuous layer: 'progress' grows at rate 1/work_time while
  working and the machine finishes when it reaches 1.
variables:
  - {name: progress, unit: "1", initial: 0.0, description: "fraction of the job done"}
parameters:
  work_time: {value: 4.0, unit: s, description: "time one job takes"}
  rate_gain: 1.0
signals:
  - {name: part_present, type: bool, description: "a part is in the buffer slot"}
events:
  - {name: start, controllable: true, label: "α2", description: "take a part from the buffer"}
  - {name: finish, controllable: false, label: "β2", description: "part done and removed"}
states:
  - name: idle
    initial: true
    marked: true
    description: waiting for a part
    flow: {controller: hold}
    invariant: "progress == 0"
  - name: working
    description: working on a part
    flow: {controller: integrate, params: {rate: "rate_gain / work_time"}}
    invariant: "0 <= progress <= 1"
transitions:
  - {from: idle, event: start, to: working, guard: "part_present"}
  - {from: working, event: finish, to: idle, guard: "progress >= 1", reset: {progress: "0"}}
