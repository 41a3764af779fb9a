"""A robot on the bus without hshc: it reports events to ``hshc serve`` and prints the
answers (docs/deploy.md, section 3).  Needs only the ``eclipse-zenoh`` package.

Usage::

    python examples/deploy/robot.py tcp/127.0.0.1:7447 hshc/field_team uav uav.arm uav.take_off

For every event: the event, ``accepted`` or ``refused``, and the robot's enabled events
after it.  tests/test_deploy.py runs this file against a serve process.
"""

import json
import sys
import threading

import zenoh

endpoint, prefix, robot, *events = sys.argv[1:]

conf = zenoh.Config()
conf.insert_json5("mode", '"peer"')
conf.insert_json5("scouting/multicast/enabled", "false")
conf.insert_json5("listen/endpoints", '["tcp/127.0.0.1:0"]')
conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
session = zenoh.open(conf)

last = {}
changed = threading.Condition()


def on_enabled(sample):
    """Keep the latest message of this robot's enabled key."""
    with changed:
        last.clear()
        last.update(json.loads(sample.payload.to_bytes()))
        changed.notify_all()


sub = session.declare_subscriber(f"{prefix}/robot/{robot}/enabled", on_enabled)
token = session.liveliness().declare_token(f"{prefix}/alive/{robot}")  # connected
with changed:  # the process saw the token: this robot is no longer stale
    if not changed.wait_for(lambda: last.get("stale") is False, timeout=30):
        sys.exit(f"no answer from hshc serve at {endpoint}")

for ident, event in enumerate(events, start=1):
    msg = {"robot": robot, "event": event, "id": ident}
    session.put(f"{prefix}/robot/{robot}/event", json.dumps(msg))

    def answered(ident=ident):
        after = last.get("after") or {}
        return after.get("robot") == robot and after.get("id") == ident

    with changed:
        if not changed.wait_for(answered, timeout=30):
            sys.exit(f"no answer to {event}")
        verdict = "accepted" if last["after"]["accepted"] else "refused"
        print(event, verdict, " ".join(last["enabled"]), flush=True)

token.undeclare()
session.close()
