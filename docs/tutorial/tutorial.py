# ---
# jupyter:
#   jupytext:
#     formats: py:percent,ipynb
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Tutorial: a team of your own, from an empty folder to a simulated run
#
# This tutorial builds a small team that is not the paper's: **two rovers** (a ground
# robot of a new kind, modelled here) and a **gate station** between their yard and the
# field.  Two rules, written as specifications: the gate lets *one rover through at a
# time*, and *no rover drives before the gate is open*.  We validate the files,
# synthesize the supervisors that enforce the rules, and run the team in PyBullet.
#
# Start in an empty folder with hshc installed (`pip install 'hshc[sim]'`).  Every step
# is one file or one command; in a shell the commands are `hshc validate .`,
# `hshc synth team.yaml --out out`, `hshc simulate run.yaml --out sim --no-plots`.  This
# page is `docs/tutorial/tutorial.py` (a Jupytext script, paired with
# `tutorial.ipynb`); the test suite executes it as a notebook in an empty folder, so
# every step on it works.
#
# Two helpers: `write` writes a file, `hshc` runs a command as the shell would and stops
# the tutorial when the command fails.

# %%
import csv
import json
import subprocess
import sys
from pathlib import Path


def write(name, text):
    Path(name).write_text(text.lstrip(), encoding="utf-8")
    print(f"wrote {name}")


def hshc(*args):
    cmd = [sys.executable, "-c", "from hshc.cli import main; main()", *args]
    run = subprocess.run(cmd, capture_output=True, text=True)
    print(run.stdout + run.stderr)
    run.check_returncode()


# %% [markdown]
# ## 1. The rover: a hybrid automaton
#
# A rover is `parked` or `driving`.  It receives its mission while parked (`receive`,
# uncontrollable: the ground station sends it), starts when a supervisor lets it (`go`,
# controllable: the only decision a supervisor can take about a rover) and arrives on
# its own (`arrive`, uncontrollable, when its mission's goal is near).
#
# The run-time keys make the model executable (see [the model
# language](model-language.md#run-time-keys)): `source` names what the simulator
# measures for each variable and signal ([sources](reference/sources.md)); each mode's
# `flow` names a controller for the rover's body (`park`, `drive` for a `unicycle`;
# [controllers](reference/controllers.md): `drive` needs all its parameters); `go` is a
# control input that switches on `u_tracking` (follow the route); `effect` steps the
# mission life cycle; `priority` orders the uncontrollable events; `generator` says what
# the rover asks for: to go as soon as it holds a mission.  Whether it may is the
# supervisors' decision.

# %%
write("rover.yaml", """
kind: hybrid_automaton
name: Rover
description: A small ground rover that drives one route and parks.
variables:
  - {name: v, unit: m/s, source: body.speed, description: linear speed}
parameters:
  v_max: {value: 0.5, min: 0, unit: m/s, description: speed limit}
  goal_tol: {value: 0.3, min: 0, unit: m, description: arrived within this distance}
signals:
  - {name: mission_uploaded, type: bool, source: mission.uploaded}
  - {name: mission_loaded, type: bool, source: mission.loaded}
  - {name: goal_distance, unit: m, source: mission.goal_distance}
events:
  - {name: receive, controllable: false, priority: 1, effect: mission.receive}
  - {name: go, controllable: true, effect: mission.start, control: [u_tracking]}
  - {name: arrive, controllable: false, priority: 0, effect: mission.finish}
states:
  - {name: parked, initial: true, marked: true, flow: {controller: park}}
  - name: driving
    flow:
      controller: drive
      terms: [u_tracking]
      params: {speed_limit: v_max, tracking_gain: 1.5, tracking_integral: 0.2,
               spacing: 1.0, spacing_min: 0.9, spacing_max: 1.1, formation_gain: 0.01,
               obstacle_range: 1.0, obstacle_gain: 0.08, lookahead: 0.15, heading_gain: 1.5}
transitions:
  - {from: parked, event: receive, to: parked, guard: mission_uploaded}
  - {from: parked, event: go, to: driving}
  - {from: driving, event: arrive, to: parked, guard: "goal_distance < goal_tol"}
generator:
  - {event: go, in: [parked], when: mission_loaded}
""")

# %% [markdown]
# ## 2. The gate: a station
#
# A robot of a second kind, on a `static` body (the `station` controller: it does not
# move).  It opens once, after a warm-up measured by a `clock` variable; its generator
# asks to open when the warm-up is over.

# %%
write("gate.yaml", """
kind: hybrid_automaton
name: Gate
description: A gate station between the yard and the field; it opens once, after a warm-up.
variables:
  - {name: t, unit: s, source: clock, description: time since the start}
parameters:
  T_open: {value: 2.0, min: 0, unit: s, description: warm-up before the gate opens}
events:
  - {name: open, controllable: true}
states:
  - {name: closed, initial: true, marked: true, flow: {controller: station}}
  - {name: opened, marked: true, flow: {controller: station}}
transitions:
  - {from: closed, event: open, to: opened}
generator:
  - {event: open, in: [closed], when: "t >= T_open"}
""")

# %% [markdown]
# ## 3. The rules: policies and specifications
#
# A specification is an automaton over the plants' events, written with *roles*
# (`rover.go`) that the system binds to instances.  `one_at_a_time.yaml`: after a rover
# goes, no rover may go until one arrives.  `gate_first.yaml`: no rover goes before the
# gate opens.  Both cite a policy of `policies.yaml`.

# %%
write("policies.yaml", """
kind: policies
name: courier_policies
policies:
  - {id: GATE, text: "The gate between the yard and the field lets one rover through at a time."}
  - {id: OPEN, text: "No rover drives before the gate is open."}
""")
write("one_at_a_time.yaml", """
kind: specification
name: OneAtATime
description: At most one rover drives through the shared gate at a time.
policies: [GATE]
events: [rover.go, rover.arrive]
states:
  - {name: free, initial: true, marked: true}
  - {name: taken}
transitions:
  - {from: free, event: rover.go, to: taken}
  - {from: taken, event: rover.arrive, to: free}
""")
write("gate_first.yaml", """
kind: specification
name: GateFirst
description: No rover drives before the gate is open.
policies: [OPEN]
events: [gate.open, rover.go]
states:
  - {name: closed, initial: true, marked: true}
  - {name: opened, marked: true}
transitions:
  - {from: closed, event: gate.open, to: opened}
  - {from: opened, event: rover.go, to: opened}
""")

# %% [markdown]
# ## 4. The team: a system
#
# One gate and `n_rover` rovers (`rover1`, `rover2`: a counted family is a group named
# `rover`).  A role bound to `all` stands for every member of the group: each
# transition on `rover.go` becomes one on `rover1.go` and one on `rover2.go`, so *any*
# rover's `go` takes the gate, and the rule holds for any number of rovers.

# %%
write("team.yaml", """
kind: system
name: couriers
description: Two rovers that share one gate, and the gate station.
parameters: {n_rover: 2}
policies: policies.yaml
instances:
  - {name: gate, model: gate.yaml}
  - {name: "rover{i}", model: rover.yaml, count: n_rover}
specifications:
  - {name: GATE, file: one_at_a_time.yaml, bind: {rover: all}}
  - {name: OPEN, file: gate_first.yaml, bind: {gate: gate, rover: all}}
""")

# %% [markdown]
# ## 5. Validate
#
# `hshc validate` checks every file of the folder at once: shape, names, guards,
# bindings, controller parameters.  A mistake is reported as `file:line:column:
# message`.

# %%
hshc("validate", ".")

# %% [markdown]
# ## 6. Synthesize the supervisors
#
# `hshc synth` computes one supervisor per specification (modular synthesis), checks
# that they do not conflict and that together they allow exactly what the centralized
# supervisor allows, and writes `report.txt`, `synthesis.json` and each supervisor.

# %%
hshc("synth", "team.yaml", "--out", "out")
report = json.loads(Path("out/synthesis.json").read_text())
print("nonconflicting:", report["nonconflicting"])
assert report["nonconflicting"] and report["modular_equals_centralized"]

# %% [markdown]
# The same from Python, with [the API](api/index.md):

# %%
from hshc.api import load_system, runnable_supervisors, synthesize  # noqa: E402

team = load_system("team.yaml")
print(team.instances, [s.name for s in team.specs])
for sup in runnable_supervisors(synthesize(team)):
    print(sup.name, sup.n_states, "states")

# %% [markdown]
# ## 7. The scenario, and a run
#
# A scenario places the robots (the body of each instance), gives the rovers their
# routes and bounds the run.  The map is given (`known: true`), so no UAV has to
# survey.  `--no-plots` writes the trace, the telemetry and `summary.json` only.

# %%
write("run.yaml", """
kind: scenario
name: couriers
description: Two rovers cross the gate one after the other.
system: team.yaml
world:
  bounds: [0.0, -4.0, 10.0, 4.0]
map: {known: true}
robots:
  - {instance: gate, body: static, start: [3.0, 2.5, 0.0]}
  - {instance: rover1, body: unicycle, start: [1.0, -1.0, 0.0]}
  - {instance: rover2, body: unicycle, start: [1.0, 1.0, 0.0]}
missions:
  - kind: path
    robots: [rover1]
    path: {kind: straight, start: [1.5, -1.0], end: [4.5, -1.0]}
    speed: 0.4
  - kind: path
    robots: [rover2]
    path: {kind: straight, start: [1.5, 1.0], end: [4.5, 1.0]}
    speed: 0.4
mission: {max_time: 40.0}
""")
hshc("validate", "run.yaml")
hshc("simulate", "run.yaml", "--out", "sim", "--no-plots")

# %% [markdown]
# ## 8. What happened
#
# The trace lists every executed event.  Both rovers wanted to go at once; the
# supervisors held both until the gate opened, then let `rover1` go, and `rover2` only
# after `rover1` arrived.

# %%
with open("sim/trace.csv", newline="") as f:
    trace = list(csv.DictReader(f))
for row in trace:
    print(f"{float(row['time']):6.2f} s  {row['robot']:7} {row['event']:8} -> {row['state']}")
summary = json.loads(Path("sim/summary.json").read_text())
print({k: summary[k] for k in ("mission_complete", "spec_violations", "collisions")})

order = [(r["robot"], r["event"]) for r in trace if r["event"] in ("open", "go", "arrive")]
assert order == [
    ("gate", "open"),
    ("rover1", "go"),
    ("rover1", "arrive"),
    ("rover2", "go"),
    ("rover2", "arrive"),
]
assert summary["mission_complete"] and summary["spec_violations"] == 0

# %% [markdown]
# ## 9. Without the supervisors
#
# `--supervision off` runs the same robots with no supervisor: each rover goes as soon
# as it holds its mission, before the gate opens and together, and the specification
# monitor counts the violations.

# %%
hshc("simulate", "run.yaml", "--out", "sim_off", "--no-plots", "--supervision", "off")
off = json.loads(Path("sim_off/summary.json").read_text())
print("spec_violations without supervisors:", off["spec_violations"])
assert off["spec_violations"] > 0

# %% [markdown]
# ## Where next
#
# * Change `n_rover` to 3 in `team.yaml` (and add a robot and a mission to `run.yaml`):
#   the specifications follow, since `rover` is bound to the whole group.
# * Every key of every file kind: [the language reference](reference/index.md).
# * The paper's team, the same language at full size: `models/uav.yaml`,
#   `models/ugv.yaml`, [the paper's models](paper-models.md).
