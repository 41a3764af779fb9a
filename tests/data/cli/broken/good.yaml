kind: automaton
name: Lamp
description: A lamp that is switched on and off.
events:
  - {name: turn_on, controllable: true}
  - {name: turn_off, controllable: false}
states:
  - {name: dark, initial: true, marked: true}
  - {name: lit}
transitions:
  - {from: dark, event: turn_on, to: lit}
  - {from: lit, event: turn_off, to: dark}
