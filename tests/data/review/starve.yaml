# A spec that conflicts with Buffer (tests/test_review.py): no part may reach the buffer
# before an M2 machine has started, and the task is only complete once one has.  Alone it
# is fine (M2 may start at once); with Buffer, which lets M2 start only on a full buffer,
# the team deadlocks in its initial state, which this spec does not mark.
kind: specification
name: Starve
description: M2 must start before M1 may put a part into the buffer.
policies: [POL1]
events: [m1.finish, m2.start]
states:
  - {name: waiting, initial: true}
  - {name: started, marked: true}
transitions:
  - {from: waiting, event: m2.start, to: started}
  - {from: started, event: m2.start, to: started}
  - {from: started, event: m1.finish, to: started}
