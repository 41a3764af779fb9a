# Half of Buffer (tests/test_review.py, a split spec): M1 may not finish into a full
# buffer; an M2 may start at any time.  With no_underflow.yaml it is Buffer again.
kind: specification
name: NoOverflow
description: M1 may not put a part into a full buffer.
policies: [POL2]
events: [m1.finish, m2.start]
states:
  - {name: empty, initial: true, marked: true}
  - {name: full, marked: true}
transitions:
  - {from: empty, event: m1.finish, to: full}
  - {from: empty, event: m2.start, to: empty}
  - {from: full, event: m2.start, to: empty}
