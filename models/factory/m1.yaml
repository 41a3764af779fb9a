# yaml-language-server: $schema=../../schemas/automaton.schema.json
kind: automaton
name: M1
description: >-
  Machine 1 of the small factory (Wonham & Cai's "small factory"): takes a raw part,
  works on it and puts it into the buffer; it may break down while working.
events:
  - {name: start, controllable: true, label: "α1", description: "take a raw part and start"}
  - {name: finish, controllable: false, label: "β1", description: "put the part into the buffer"}
  - {name: breakdown, controllable: false, label: "λ1", description: "machine fails while working"}
  - {name: repair, controllable: true, label: "μ1", description: "machine repaired"}
states:
  - {name: idle, initial: true, marked: true, description: "waiting for a raw part"}
  - {name: working, description: "working on a part"}
  - {name: down, description: "broken, waiting for repair"}
transitions:
  - {from: idle, event: start, to: working}
  - {from: working, event: finish, to: idle}
  - {from: working, event: breakdown, to: down}
  - {from: down, event: repair, to: idle}
