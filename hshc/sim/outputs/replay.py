"""``replay.html``: one self-contained page that replays a run on a time slider.

The page holds everything it needs (inline CSS, JavaScript, SVG and the run's data as
JSON; it loads nothing at view time): a time slider and a play button; the world from
above (trees, cubes, the planned paths, the shared map, the robots moving, a readout of
every robot's position and mode); each supervisor's diagram with its current state
highlighted and the events it disables in that state marked; the event log scrolling in
step.

Diagrams are those of :func:`hshc.export.dot.to_dot`, drawn by Graphviz (``dot -Tsvg``)
when it is installed, otherwise by a simple built-in layout (states on a circle).  A
supervisor *disables* in a state the controllable events of its alphabet that have no
transition there.  :func:`replay_html` is a pure function of the run (and of the
Graphviz version), so the same run gives the same bytes.
"""

from __future__ import annotations

import html
import json
import math
import re
from typing import Any

import numpy as np

from hshc.des import Automaton
from hshc.export.dot import to_dot
from hshc.sim.outputs.recording import drawable, robot_series, supervisor_timeline
from hshc.sim.result import RunResult

__all__ = ["replay_html", "supervisor_svg", "disabled_events", "replay_data"]

ROBOT_COLORS = [
    "#d62728",
    "#1f77b4",
    "#17becf",
    "#9467bd",
    "#2ca02c",
    "#bcbd22",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#000080",
    "#008080",
]


def disabled_events(A: Automaton) -> list[list[str]]:
    """Per state, the controllable events of ``A``'s alphabet it has no transition on.

    >>> S = Automaton.from_lists("S", ["a", "b"], ["x", "y", "u"], [("a", "x", "b"),
    ...     ("b", "y", "a")], "a", ["a"], controllable=["x", "y"])
    >>> disabled_events(S)
    [['y'], ['x']]

    Parameters
    ----------
    A : Automaton
        An automaton.
    """
    d = A.delta()
    return [
        [e for j, e in enumerate(A.events) if A.controllable[j] and d[i, j] < 0]
        for i in range(A.n_states)
    ]


#: Seconds each Graphviz layout of one supervisor may take (``dot``, then ``sfdp``; past
#: both the built-in layout is used), as ``hshc synth --svg-budget`` does for drawings.
LAYOUT_BUDGET = 4.0


def _graphviz_svg(dot_text: str) -> str | None:
    """SVG text laid out within :data:`LAYOUT_BUDGET` (``dot``, else the fast ``sfdp``
    layout), or None when Graphviz is missing, fails or runs over."""
    from hshc.export import DotRenderError, has_graphviz, render_within

    if not has_graphviz():
        return None
    try:
        data, _prog = render_within(dot_text, "svg", LAYOUT_BUDGET)
    except DotRenderError:
        return None
    svg = data.decode("utf-8", "replace")
    k = svg.find("<svg")
    return _strip_ids(svg[k:]) if k >= 0 else None


def _strip_ids(svg: str) -> str:
    """Drop Graphviz's ``id="node3"`` attributes (they would repeat across diagrams)."""
    return re.sub(r' id="(graph|node|edge)\d+"', "", svg)


def _svg_edge(pos: list, a: int, b: int, evs: list[str]) -> str:
    """One edge of :func:`_builtin_svg`: a line (a loop above the state for a
    self-loop) from state ``a`` to ``b`` with its events."""
    (x0, y0), (x1, y1) = pos[a], pos[b]
    label = html.escape(", ".join(evs))
    title = f"s{a}&#45;&gt;s{b}"
    if a == b:
        path = f'<circle cx="{x0:.1f}" cy="{y0 - 38:.1f}" r="14" fill="none" stroke="black"/>'
        tx, ty = x0, y0 - 56
    else:
        path = (
            f'<line x1="{x0:.1f}" y1="{y0:.1f}" x2="{x1:.1f}" y2="{y1:.1f}" '
            'stroke="black" marker-end="url(#arrow)"/>'
        )
        tx, ty = x0 + 0.6 * (x1 - x0), y0 + 0.6 * (y1 - y0)
    return (
        f'<g class="edge"><title>{title}</title>{path}<text text-anchor="middle" '
        f'x="{tx:.1f}" y="{ty:.1f}" font-size="10">{label}</text></g>'
    )


def _builtin_svg(A: Automaton) -> str:
    """States on a circle, one straight edge per (source, target) with its events.

    The same structure as Graphviz's SVG (``g.node``/``g.edge`` with a ``title`` of
    ``s<i>`` or ``s<i>->s<j>``), so the page treats both alike.
    """
    n = max(A.n_states, 1)
    r = 60 + 22 * n
    cx = cy = r + 70
    pos = [
        (
            cx + r * math.cos(2 * math.pi * i / n - math.pi / 2),
            cy + r * math.sin(2 * math.pi * i / n - math.pi / 2),
        )
        for i in range(n)
    ]
    edges: dict[tuple[int, int], list[str]] = {}
    for a, e, b in zip(A.src, A.evt, A.dst, strict=True):
        edges.setdefault((int(a), int(b)), []).append(A.events[e])
    parts = [
        f'<svg width="{2 * cx:.0f}pt" height="{2 * cy:.0f}pt" '
        f'viewBox="0 0 {2 * cx:.0f} {2 * cy:.0f}" xmlns="http://www.w3.org/2000/svg">',
        f'<g class="graph"><title>{html.escape(A.name)}</title>',
    ]
    parts += [_svg_edge(pos, a, b, evs) for (a, b), evs in sorted(edges.items())]
    for i in range(A.n_states):
        x, y = pos[i]
        ring = (
            f'<ellipse fill="none" stroke="black" cx="{x:.1f}" cy="{y:.1f}" rx="26" ry="26"/>'
            if A.marked[i]
            else ""
        )
        parts.append(
            f'<g class="node"><title>s{i}</title><ellipse fill="white" stroke="black" '
            f'cx="{x:.1f}" cy="{y:.1f}" rx="22" ry="22"/>{ring}<text '
            f'text-anchor="middle" x="{x:.1f}" y="{y + 4:.1f}" font-size="11">'
            f"{html.escape(A.state_name(i))}</text></g>"
        )
    parts.insert(
        1,
        '<defs><marker id="arrow" viewBox="0 0 10 10" refX="30" refY="5" '
        'markerWidth="6" markerHeight="6" orient="auto"><path d="M0,0 L10,5 L0,10 z"/>'
        "</marker></defs>",
    )
    parts.append("</g></svg>")
    return "".join(parts)


def supervisor_svg(A: Automaton, graphviz: bool = True) -> tuple[str, str]:
    """``(svg, layout)`` of a supervisor: ``layout`` is ``"graphviz"`` or ``"builtin"``.

    Parameters
    ----------
    A : Automaton
        An automaton.
    graphviz : bool, optional
        Whether Graphviz's dot program may be used.
    """
    if graphviz:
        svg = _graphviz_svg(to_dot(A))
        if svg is not None:
            return svg, "graphviz"
    return _builtin_svg(A), "builtin"


def _r(a, nd: int = 3) -> list:
    return [round(float(v), nd) for v in np.asarray(a, float).ravel()]


def replay_data(res: RunResult, graphviz: bool = True) -> dict:
    """Everything the page shows, as plain JSON-ready data.

    Parameters
    ----------
    res : RunResult
        The run's result.
    graphviz : bool, optional
        Whether Graphviz's dot program may be used.
    """
    series = robot_series(res)
    o = res.obstacles
    init, steps = supervisor_timeline(res)
    return {
        "scenario": res.scenario,
        "bounds": _r(res.bounds),
        "t": _r(series[res.robots[0]]["t"]) if res.robots else [],
        "robots": _robots(res, series),
        "trees": [[*_r(p), round(o.trunk_radius, 3), round(o.canopy_radius, 3)] for p in o.trunks],
        "cubes": [[*_r(c), round(float(s), 3)] for c, s in zip(o.cubes, o.cube_sizes, strict=True)],
        "survey": [_r(p[:2]) for p in np.asarray(res.survey, float)],
        "path": [] if res.planned_path is None else [_r(p[:2]) for p in res.planned_path],
        "map": _map(res),
        "supervisors": [_panel(sup, init, steps, graphviz) for sup in res.supervisors],
        "events": _events(res),
        "initial_modes": dict(res.initial_modes),
        "stall": _stall(res.summary),
        "messages": _messages(res),
    }


def _robots(res: RunResult, series: dict) -> list[dict]:
    """Per robot: name, body kind, colour, its path (x, y, z) and mode at every tick."""
    out = []
    for k, name in enumerate(res.robots):
        s = series[name]
        out.append(
            {
                "name": name,
                "kind": res.kinds[name],
                "color": ROBOT_COLORS[k % len(ROBOT_COLORS)],
                "x": _r(s["xyz"][:, 0]),
                "y": _r(s["xyz"][:, 1]),
                "z": _r(s["xyz"][:, 2]),
                "mode": s["mode"],
            }
        )
    return out


def _events(res: RunResult) -> list[dict]:
    """The executed events in order, with the mode after each and who decided it."""
    return [
        {
            "t": round(float(tt), 3),
            "robot": fz.robot,
            "event": fz.event,
            "team_event": fz.team_event,
            "mode": fz.mode,
            "controllable": bool(fz.controllable),
            "deciders": list(fz.deciders),
        }
        for tt, fz in res.firings
    ]


def _map(res: RunResult) -> list[Any] | dict[str, Any]:
    """The occupied cells of the team's shared map at the end (empty without a map)."""
    if res.map_occupied is None:
        return []
    nx, ny = res.map_occupied.shape
    x0, y0, x1, y1 = res.bounds
    cw, ch = (x1 - x0) / nx, (y1 - y0) / ny
    cells = [
        [round(x0 + i * cw, 3), round(y0 + j * ch, 3)]
        for i, j in zip(*np.nonzero(res.map_occupied), strict=True)
    ]
    return {"cells": cells, "w": round(cw, 4), "h": round(ch, 4)}


def _panel(sup, init: dict[str, str], steps: list, graphviz: bool) -> dict:
    """One supervisor's panel: its graph, states, disabled events per state and the state
    after every event.  A symmetric supervisor is drawn as its quotient (states are
    counts of members per local state, events ``group.event@state``); a supervisor held
    as guards has no graph, only its states as they were visited."""
    a = drawable(sup)
    if a is None:
        seen = list(dict.fromkeys([init[sup.name], *(s.states[sup.name] for s in steps)]))
        pos = {q: i for i, q in enumerate(seen)}
        return {
            "name": sup.name,
            "svg": "<p>(held as guards: no graph)</p>",
            "layout": "guards",
            "states": seen,
            "disabled": [[] for _ in seen],
            "timeline": [pos[init[sup.name]], *(pos[s.states[sup.name]] for s in steps)],
        }
    svg, layout = supervisor_svg(a, graphviz)
    if a is not sup:
        layout += ", symmetry quotient"
    idx = {a.state_name(i): i for i in range(a.n_states)}
    return {
        "name": a.name,
        "svg": svg,
        "layout": layout,
        "states": [a.state_name(i) for i in range(a.n_states)],
        "disabled": disabled_events(a),
        "timeline": [idx[init[a.name]], *(idx[s.states[a.name]] for s in steps)],
    }


def _messages(res: RunResult) -> list[dict]:
    """The event messages of a distributed run (``--supervisors local``), as sent."""
    return [
        {
            "sender": m.sender,
            "receiver": m.receiver,
            "event": m.event,
            "sent": m.sent,
            "delivered": m.delivered,
            "attempts": m.attempts,
            "rejected": bool(m.rejected),
        }
        for m in (res.messages or [])
    ]


def _stall(s: dict) -> dict | None:
    """A run that did not complete: the one-line reason and where each robot was left
    (the page marks them on the map and at the event that left them there)."""
    if not s or s.get("mission_complete", True):
        return None
    from hshc.sim.result import unfinished_text

    return {
        "text": unfinished_text(s),
        "robots": [
            {"robot": u["robot"], "mode": u["mode"], "since_s": u["since_s"], "at": u["at"]}
            for u in s.get("unfinished", [])
        ],
    }


CSS = """
body{font-family:system-ui,sans-serif;margin:0;background:#fafafa;color:#222}
#stall{color:#b00;font-weight:bold}
tr.stall-at td{color:#b00;font-weight:bold}
header{position:sticky;top:0;background:#fff;border-bottom:1px solid #ccc;padding:6px 10px;
  display:flex;gap:10px;align-items:center;z-index:2}
#slider{flex:1}
#time{font-variant-numeric:tabular-nums;min-width:7em}
main{display:grid;grid-template-columns:minmax(380px,1fr) minmax(380px,1fr);gap:8px;padding:8px}
section{background:#fff;border:1px solid #ddd;border-radius:4px;padding:6px;min-width:0}
h2{font-size:14px;margin:2px 0 6px}
#world{width:100%;height:auto;background:#eef3e6}
table{border-collapse:collapse;font-size:12px}
td,th{padding:1px 6px;text-align:left}
#readout td{font-variant-numeric:tabular-nums}
#sups{max-height:80vh;overflow:auto}
.sup{border-top:1px solid #eee;padding:4px 0}
.sup .svgbox{overflow:auto;max-height:340px}
.sup svg{max-width:100%;height:auto}
.sup .now{font-size:12px}
.sup summary{cursor:pointer}
.sup summary h2{display:inline;font-size:13px}
.dis{color:#c62828}
g.node.current ellipse{fill:#ffd54f;fill-opacity:.65;stroke:#d32f2f;stroke-width:3}
g.edge text.disabled-now{fill:#c62828;text-decoration:line-through}
#logbox{max-height:260px;overflow:auto;grid-column:1 / span 2}
#log tr.future{color:#aaa}
#log tr.current{background:#fff3c4}
#log .u{color:#6a1b9a}
#msgbox{max-height:220px;overflow:auto;grid-column:1 / span 2}
#msgs tr.future{color:#aaa}
#msgs tr.inflight{background:#e3f2fd;font-weight:bold}
#msgs tr.rejected td{color:#b00}
"""

JS = r"""
const D = JSON.parse(document.getElementById('data').textContent);
const $ = (id) => document.getElementById(id);
const NS = 'http://www.w3.org/2000/svg';
const slider = $('slider');
slider.max = D.t.length - 1;
const fmt = (v) => v.toFixed(2);
// every text from a model, a file name or a scenario goes into markup through esc()
const esc = (v) => String(v).replace(/[&<>"']/g,
  (c) => ({'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;'})[c]);
function el(tag, attrs, parent) {
  const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}
// ---- world from above (y up: the group is flipped)
const [x0, y0, x1, y1] = D.bounds, pad = 1.0;
const world = $('world');
world.setAttribute('viewBox', `${x0 - pad} ${-(y1 + pad)} ${x1 - x0 + 2 * pad} ${y1 - y0 + 2 * pad}`);
const g = el('g', {transform: 'scale(1,-1)'}, world);
el('rect', {x: x0, y: y0, width: x1 - x0, height: y1 - y0, fill: 'none', stroke: '#999',
            'stroke-width': 0.03}, g);
if (D.map && D.map.cells) for (const [cx, cy] of D.map.cells)
  el('rect', {x: cx, y: cy, width: D.map.w, height: D.map.h, fill: '#555', 'fill-opacity': 0.35,
              class: 'mapcell'}, g);
for (const [x, y, tr, cr] of D.trees) {
  el('circle', {cx: x, cy: y, r: cr, fill: 'green', 'fill-opacity': 0.18}, g);
  el('circle', {cx: x, cy: y, r: tr, fill: 'saddlebrown', class: 'tree'}, g);
}
for (const [x, y, yaw, s] of D.cubes)
  el('rect', {x: x - s / 2, y: y - s / 2, width: s, height: s, fill: 'goldenrod', class: 'cube',
              transform: `rotate(${yaw * 180 / Math.PI} ${x} ${y})`}, g);
const line = (pts, attrs) => el('polyline', Object.assign({points: pts.map(p => p.join(',')).join(' '),
  fill: 'none'}, attrs), g);
if (D.survey.length) line(D.survey, {stroke: '#d62728', 'stroke-width': 0.05, 'stroke-dasharray': '0.15 0.15'});
if (D.path.length) line(D.path, {stroke: '#777', 'stroke-width': 0.05, 'stroke-dasharray': '0.3 0.15'});
const marks = {}, trails = {};
for (const r of D.robots) {
  trails[r.name] = el('polyline', {fill: 'none', stroke: r.color, 'stroke-width': 0.06}, g);
  marks[r.name] = el('circle', {r: r.kind === 'uav' ? 0.3 : 0.25, fill: r.color, stroke: '#000',
                                'stroke-width': 0.03, id: 'robot-' + r.name}, g);
  const tr = document.createElement('tr');
  tr.innerHTML = `<td style="color:${esc(r.color)}">&#9679; ${esc(r.name)}</td>` +
                 `<td id="pos-${esc(r.name)}"></td><td id="mode-${esc(r.name)}"></td>`;
  $('readout').appendChild(tr);
}
// ---- a run that did not complete: the reason, where each robot was left and since when
if (D.stall) {
  const b = document.createElement('span');
  b.id = 'stall';
  b.textContent = D.stall.text;
  document.querySelector('header').appendChild(b);
  for (const u of D.stall.robots) if (u.at)
    el('circle', {cx: u.at[0], cy: u.at[1], r: 0.5, fill: 'none', stroke: '#d00',
                  'stroke-width': 0.08, class: 'stalled', id: 'stall-' + u.robot}, g);
}
// ---- supervisors
// a panel per supervisor; its summary line (name, current state, what it disables) stays
// visible when the graph is folded: teams of many robots start folded, a table of states
const FOLD = D.supervisors.length > 6;
const SUP = D.supervisors.map((s) => {
  const box = document.createElement('details');
  box.className = 'sup';
  box.id = 'sup-' + s.name;
  box.open = !FOLD;
  box.innerHTML = `<summary><h2>${esc(s.name)} <small>(${esc(s.layout)})</small></h2> ` +
    `<span class="now">state <b class="state" id="state-${esc(s.name)}"></b>; disables now: ` +
    `<span class="dis" id="dis-${esc(s.name)}"></span></span></summary>` +
    `<div class="svgbox">${s.svg}</div>`;
  $('sups').appendChild(box);
  const nodes = {};
  for (const n of box.querySelectorAll('g.node')) nodes[n.querySelector('title').textContent] = n;
  const labels = [];
  for (const e of box.querySelectorAll('g.edge'))
    for (const t of e.querySelectorAll('text'))
      labels.push([t, t.textContent.split(',').map(x => x.trim())]);
  return {s, nodes, labels, last: -1};
});
if (!D.supervisors.length) {
  const p = document.createElement('p');
  p.id = 'nosup';
  p.textContent = 'No supervisors in this run (--supervision off): every controllable event was enabled.';
  $('sups').appendChild(p);
}
// ---- event log
const log = $('log');
D.events.forEach((e, k) => {
  const tr = document.createElement('tr');
  tr.dataset.k = k;
  tr.innerHTML = `<td>${fmt(e.t)}</td><td>${esc(e.robot)}</td><td>${esc(e.event)}</td>` +
    `<td>${esc(e.mode)}</td><td class="${e.controllable ? 'c' : 'u'}">` +
    `${e.controllable ? 'controllable' : 'uncontrollable'}</td>` +
    `<td>${esc(e.deciders.join(', '))}</td>`;
  log.appendChild(tr);
});
const rows = Array.from(log.children);
if (D.stall) for (const u of D.stall.robots) {
  let k = -1;  // the event that put the robot in the mode it was left in
  D.events.forEach((e, j) => { if (e.robot === u.robot && e.t <= u.since_s + 1e-9) k = j; });
  if (k >= 0) {
    rows[k].classList.add('stall-at');
    rows[k].children[2].textContent += ` (left in ${u.mode} from here: not complete)`;
  }
}
// number of events with time <= t (binary search)
function executed(t) {
  let lo = 0, hi = D.events.length;
  while (lo < hi) { const m = (lo + hi) >> 1; if (D.events[m].t <= t + 1e-9) lo = m + 1; else hi = m; }
  return lo;
}
let lastK = -1;
function show(i) {
  const t = D.t[i];
  $('time').textContent = `t = ${fmt(t)} s`;
  for (const r of D.robots) {
    marks[r.name].setAttribute('cx', r.x[i]);
    marks[r.name].setAttribute('cy', r.y[i]);
    const from = Math.max(0, i - 500);
    let pts = '';
    for (let j = from; j <= i; j += 5) pts += r.x[j] + ',' + r.y[j] + ' ';
    trails[r.name].setAttribute('points', pts + r.x[i] + ',' + r.y[i]);
    $('pos-' + r.name).textContent = `x=${fmt(r.x[i])} y=${fmt(r.y[i])} z=${fmt(r.z[i])}`;
    $('mode-' + r.name).textContent = r.mode[i];
  }
  const k = executed(t);
  for (const sv of SUP) {
    const q = sv.s.timeline[k];
    if (q === sv.last) continue;
    if (sv.last >= 0 && sv.nodes['s' + sv.last]) sv.nodes['s' + sv.last].classList.remove('current');
    if (sv.nodes['s' + q]) sv.nodes['s' + q].classList.add('current');
    sv.last = q;
    const dis = new Set(sv.s.disabled[q]);
    $('state-' + sv.s.name).textContent = sv.s.states[q];
    $('dis-' + sv.s.name).textContent = dis.size ? [...dis].join(', ') : '(none)';
    for (const [t, evs] of sv.labels) t.classList.toggle('disabled-now', evs.some(e => dis.has(e)));
  }
  if (k !== lastK) {
    rows.forEach((r, j) => {
      r.classList.toggle('current', j === k - 1);
      r.classList.toggle('future', j > k - 1);
    });
    const box = $('logbox');
    const cur = rows[Math.max(0, k - 1)];
    if (cur) box.scrollTop = Math.max(0, cur.offsetTop - box.clientHeight / 2);
    lastK = k;
  }
}
// ---- event messages of distributed execution (--supervisors local): a row each, and a
// dashed line from sender to receiver on the map while the message is in flight
const MSG = [];
if (D.messages.length) {
  const box = document.createElement('section');
  box.id = 'msgbox';
  box.innerHTML = '<h2>Event messages between the robots (in flight: blue, and dashed on ' +
    'the map)</h2><table><thead><tr><th>sent (s)</th><th>from</th><th>to</th><th>event</th>' +
    '<th>delivered (s)</th><th>attempts</th></tr></thead><tbody id="msgs"></tbody></table>';
  document.querySelector('main').appendChild(box);
  const pos = {};
  D.robots.forEach((r) => { pos[r.name] = r; });
  for (const m of D.messages) {
    const tr = document.createElement('tr');
    const when = m.delivered === null ? 'never' : fmt(m.delivered);
    tr.innerHTML = `<td>${esc(fmt(m.sent))}</td><td>${esc(m.sender)}</td>` +
      `<td>${esc(m.receiver)}</td><td>${esc(m.event)}</td>` +
      `<td>${esc(when + (m.rejected ? ' (rejected)' : ''))}</td><td>${esc(m.attempts)}</td>`;
    if (m.rejected) tr.classList.add('rejected');
    $('msgs').appendChild(tr);
    const ln = el('line', {stroke: '#1565c0', 'stroke-width': 0.05, 'stroke-dasharray': '0.12 0.08',
                           class: 'msg', visibility: 'hidden'}, g);
    MSG.push({m, tr, ln, a: pos[m.sender], b: pos[m.receiver]});
  }
}
function showMessages(i) {
  const t = D.t[i];
  for (const x of MSG) {
    const sent = x.m.sent <= t + 1e-9;
    const flying = sent && (x.m.delivered === null || x.m.delivered > t + 1e-9);
    x.tr.classList.toggle('future', !sent);
    x.tr.classList.toggle('inflight', flying);
    const on = flying && x.a && x.b;
    x.ln.setAttribute('visibility', on ? 'visible' : 'hidden');
    if (on) {
      x.ln.setAttribute('x1', x.a.x[i]); x.ln.setAttribute('y1', x.a.y[i]);
      x.ln.setAttribute('x2', x.b.x[i]); x.ln.setAttribute('y2', x.b.y[i]);
    }
  }
}
slider.addEventListener('input', () => showMessages(+slider.value));
slider.addEventListener('input', () => show(+slider.value));
let timer = null;
$('play').addEventListener('click', () => {
  if (timer) { clearInterval(timer); timer = null; $('play').textContent = 'Play'; return; }
  $('play').textContent = 'Pause';
  timer = setInterval(() => {
    const step = +$('speed').value;
    const i = Math.min(+slider.max, +slider.value + step);
    slider.value = i; show(i); showMessages(i);
    if (i >= +slider.max) { clearInterval(timer); timer = null; $('play').textContent = 'Play'; }
  }, 50);
});
show(0);
showMessages(0);
document.body.dataset.ready = '1';
"""


def _page(data: dict) -> str:
    blob = json.dumps(data, sort_keys=True, separators=(",", ":")).replace("</", "<\\/")
    title = html.escape(f"{data['scenario']}: replay")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; style-src 'unsafe-inline'; script-src 'unsafe-inline'; img-src data:">
<title>{title}</title><style>{CSS}</style></head>
<body>
<header><b>{title}</b><button id="play">Play</button>
<label>speed <select id="speed"><option value="5">1&times;</option>
<option value="20" selected>4&times;</option><option value="50">10&times;</option></select></label>
<input type="range" id="slider" min="0" max="0" step="1" value="0"
 aria-label="time"><span id="time"></span></header>
<main>
<section><h2>World from above</h2><svg id="world" xmlns="http://www.w3.org/2000/svg"></svg>
<table id="readout"><tr><th>robot</th><th>position (m)</th><th>mode</th></tr></table></section>
<section id="sups"><h2>Supervisors: current state highlighted, disabled events in red
(click a name to fold or unfold its graph)</h2></section>
<section id="logbox"><h2>Events</h2><table><thead><tr><th>t (s)</th><th>robot</th>
<th>event</th><th>mode after</th><th>kind</th><th>supervisors that decide it</th></tr></thead>
<tbody id="log"></tbody></table></section>
</main>
<script type="application/json" id="data">{blob}</script>
<script>{JS}</script>
</body></html>
"""


def replay_html(res: RunResult, graphviz: bool = True) -> str:
    """The text of ``replay.html`` (see the module docstring).

    Parameters
    ----------
    res : RunResult
        The run's result.
    graphviz : bool, optional
        Whether Graphviz's dot program may be used.
    """
    return _page(replay_data(res, graphviz))
