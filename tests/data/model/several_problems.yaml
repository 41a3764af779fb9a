kind: automaton
name: UAV
evnets_extra: 1
events:
  - {name: takeoff, controllable: true}
  - {name: land, controllable: true}
  - {name: land, controllable: false}
states:
  - {name: ground, initial: true, marked: true}
  - {name: air, initial: true}
transitions:
  - {from: ground, event: takeof, to: air}
  - {from: air, event: land, to: grund}
  - {from: air, event: land, to: ground}
