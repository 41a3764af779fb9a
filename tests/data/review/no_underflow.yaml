# Half of Buffer (tests/test_review.py, a split spec): an M2 may not start on an empty
# buffer; M1 may finish at any time.  With no_overflow.yaml it is Buffer again.
kind: specification
name: NoUnderflow
description: An M2 machine may start only when the buffer holds a part.
policies: [POL1]
events: [m1.finish, m2.start]
states:
  - {name: empty, initial: true, marked: true}
  - {name: full}
transitions:
  - {from: empty, event: m1.finish, to: full}
  - {from: full, event: m1.finish, to: full}
  - {from: full, event: m2.start, to: empty}
