# yaml-language-server: $schema=../../schemas/hybrid_automaton.schema.json
#
# G_SENSOR -- a ground sensor station (a robot of a new kind, Ju & Son Sec. 5.3/6).  The
# discrete part (events, states, transitions) is what the supervisors are synthesized on;
# the rest makes it executable on a `static` body (hshc simulate): the station stands where
# the scenario puts it, its mode clock `tau` times the measurement, and its event generator
# asks to sample every T_period s and to upload as soon as data is ready.  Whether it may
# is the supervisors' decision alone (S_C1: the UGVs wait for an upload; S_C2: no sampling
# while a UGV is on the road).  Choices, since the paper gives no sensor model:
# - sampling takes T_sample (sample_done is the uncontrollable end of the measurement);
# - `fault` is a watchdog: a measurement that has not completed after T_fault has failed
#   (never nominally, since T_sample < T_fault); `reset` is then asked for at once;
# - the station has no mission of its own (no event declares a mission effect), so the
#   run's completion does not wait for it, only for its automaton to rest in a marked mode.
kind: hybrid_automaton
name: G_SENSOR
description: >-
  A ground sensor station of the orchard (a robot of a new kind for the scalability case
  of Ju & Son, Sec. 5.3/6): it samples the soil on command, and its data must be uploaded
  before the UGVs plan their mission.  It may fail while sampling and is then reset.
variables:
  # tau starts at T_period: the first measurement is asked for at once
  - {name: tau, unit: s, initial: 60.0, source: clock, description: "mode clock of the measurement (d tau/dt = 1)"}
parameters:
  T_sample: {value: 4.0, min: 0, unit: s, description: "duration of one measurement"}
  T_fault: {value: 30.0, min: 0, unit: s, description: "watchdog: a measurement not done after this long has failed"}
  T_period: {value: 60.0, min: 0, unit: s, description: "the station asks to sample again this long after its last upload"}
events:
  - {name: start_sampling, controllable: true, label: "γ1", description: "start a measurement"}
  - {name: sample_done, controllable: false, label: "γ2", priority: 0, description: "the measurement is complete"}
  - {name: upload, controllable: true, label: "γ3", description: "send the data to the team"}
  - {name: fault, controllable: false, label: "γ4", priority: 1, description: "the probe failed while sampling"}
  - {name: reset, controllable: true, label: "γ5", description: "reset the failed probe"}
states:
  - {name: C1, initial: true, marked: true, description: "idle", flow: {controller: station}}
  - {name: C2, description: "sampling", flow: {controller: station}, invariant: "tau <= T_fault + 1"}
  - {name: C3, description: "data ready, not uploaded", flow: {controller: station}}
  - {name: C4, description: "failed", flow: {controller: station}}
transitions:
  - {from: C1, event: start_sampling, to: C2, reset: {tau: 0}}
  - {from: C2, event: sample_done, to: C3, guard: "tau >= T_sample"}
  - {from: C2, event: fault, to: C4, guard: "tau >= T_fault"}
  - {from: C3, event: upload, to: C1, reset: {tau: 0}}
  - {from: C4, event: reset, to: C1, reset: {tau: 0}}
generator:
  - {event: upload, in: [C3], priority: 0, description: "share the data at once"}
  - {event: reset, in: [C4], priority: 1}
  - {event: start_sampling, in: [C1], when: "tau >= T_period", priority: 2}
