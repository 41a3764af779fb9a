kind: automaton
name: Lamp
description: The same lamp with two typos.
events:
  - {name: turn_on, controllable: true}
  - {name: turn_off, controllable: false}
states:
  - {name: dark, initial: true, marked: true}
  - {name: lit}
transitions:
  - {from: dark, event: turn_onn, to: lit}
  - {from: lit, event: turn_off, to: drak}
