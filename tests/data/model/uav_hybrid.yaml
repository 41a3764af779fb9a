# yaml-language-server: $schema=../../../schemas/hybrid_automaton.schema.json
kind: hybrid_automaton
name: UAV
description: A tiny UAV used by the expression tests.
variables:
  - {name: h, unit: m, initial: 0.0, description: height}
  - {name: v, unit: m/s}
parameters:
  D_o: 1.5
  h_ref: {value: 2.0, unit: m, description: hover height}
signals:
  - {name: obstacle_distance, unit: m}
  - {name: network_connected, type: bool}
events:
  - {name: takeoff, controllable: true, label: "α5"}
  - {name: detect_obstacle, controllable: false, label: "α24"}
  - {name: land, controllable: true, label: "α7"}
states:
  - name: ground
    initial: true
    marked: true
    flow: {controller: hold}
    invariant: "h == 0"
  - name: flying
    flow: {controller: track, params: {gain: 1.5, height: "h_ref", avoid: false}}
    invariant: "0 <= h <= 2 * h_ref and obstacle_distance >= D_o"
  - name: avoiding
    flow: {controller: avoid, params: {safe: "max(D_o, 1)"}}
transitions:
  - {from: ground, event: takeoff, to: flying, guard: "network_connected"}
  - {from: flying, event: detect_obstacle, to: avoiding, guard: "obstacle_distance < D_o"}
  - {from: flying, event: land, to: ground, reset: {h: 0, v: "0.0 * v"}}
