# yaml-language-server: $schema=../../schemas/specification.schema.json
kind: specification
name: Buffer
description: >-
  A one-slot buffer between M1 and the M2 machines: M1 may not finish into a full
  buffer (no overflow) and an M2 may not start on an empty one (no underflow).
policies: [POL1, POL2]
events: [m1.finish, m2.start]
states:
  - {name: empty, initial: true, marked: true}
  - {name: full}
transitions:
  - {from: empty, event: m1.finish, to: full}
  - {from: full, event: m2.start, to: empty}
