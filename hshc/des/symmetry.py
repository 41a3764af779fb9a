"""Symmetry reduction of teams of identical robots (counter abstraction).

A team of ``N`` identical components ``ugv1 .. ugvN`` (same automaton up to the
``instance.`` prefix of the event names) whose specifications treat every member alike
is invariant under every permutation of the members.  Its product is then lumpable:
the map that forgets *which* member is in which local state and keeps only *how many*
are in each state is a functional bisimulation.  This module builds the quotient:

* the group's members become one **counter automaton** ``UGV^N`` whose states are the
  count vectors (multisets) of size ``N`` over the template's states -- ``C(N+n-1, n-1)``
  states instead of ``n^N`` (1,771 instead of 4^20 ≈ 1.1·10^12 for 20 four-state UGVs);
* an event ``ugv7.start_mission`` becomes the label ``ugv.start_mission@B1`` (event of
  the template, and the local state of the member that executes it), so the quotient is
  deterministic;
* a specification is **lifted** by replacing its uniform transitions on ``ugv*.x`` by
  transitions on every label ``ugv.x@q``.

Every Ramadge-Wonham property decided state by state on a product of deterministic
automata -- reachability, co-reachability, controllability (an uncontrollable plant
event the specification forbids), the supcon fixpoint, nonconflict, and the equality
of two sub-automata of the same product -- is preserved and reflected by a functional
bisimulation, so running Algorithm 1 on the quotient decides it for the team exactly.
Shortest strings found in the quotient are lifted back (:func:`concretize`); the
explicit size of a quotient automaton is the sum of its orbits' sizes
(:func:`explicit_size`).

References
----------
E. M. Clarke, T. Filkorn and S. Jha, "Exploiting symmetry in temporal logic model
checking", CAV 1993 (orbit quotients are bisimilar to the full model).
E. A. Emerson and A. P. Sistla, "Symmetry and model checking", Formal Methods in
System Design 9, 1996.
G. Delzanno, "Automatic verification of parameterized cache coherence protocols",
CAV 2000 (counter abstraction).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .automaton import Automaton, DESError

__all__ = [
    "Group",
    "SymmetryError",
    "SymmetricSupervisor",
    "find_groups",
    "lift_spec",
    "concretize",
    "explicit_size",
    "label_parts",
]

#: Separates a template event from the local state in a quotient label (``x@B1``).
AT = "@"


class SymmetryError(DESError):
    """Components or a specification are not symmetric under a group of instances."""


@dataclass(frozen=True, eq=False)
class Group:
    """Interchangeable instances: one template automaton, ``len(members)`` copies.

    Attributes
    ----------
    name : str
        Label prefix of the quotient events (``ugv`` for ``ugv1 .. ugvN``).
    members : tuple of str
        Component names, in team order.
    template : Automaton
        The members' common automaton over local event names (``start_mission``).
    """

    name: str
    members: tuple[str, ...]
    template: Automaton
    _counter: list = field(default_factory=list, repr=False, compare=False)

    @property
    def size(self) -> int:
        """Number of members."""
        return len(self.members)

    def team_event(self, member: int, local: str) -> str:
        """Team name of a member's local event (``ugv3.start_mission``).

        Parameters
        ----------
        member : int
        local : str
        """
        return f"{self.members[member]}.{local}"

    def label(self, local: str, state: int) -> str:
        """Quotient label of ``local`` executed by a member in template state ``state``.

        Parameters
        ----------
        local : str
        state : int
        """
        return f"{self.name}.{local}{AT}{self.template.state_name(state)}"

    def counter(self) -> tuple[Automaton, np.ndarray]:
        """The counter automaton ``T^N`` and its count vectors (states x template states).

        State ``i`` is the multiset ``counts[i]`` (how many members are in each template
        state); label ``x@q`` moves one member from ``q`` to its ``x``-successor.
        Marked: every member in a marked template state.  Built once, then cached.
        """
        if not self._counter:
            self._counter.append(_counter_automaton(self))
        return self._counter[0]

    def multiplicities(self) -> list[int]:
        """Per counter state, how many member arrangements it stands for (multinomial)."""
        _, counts = self.counter()
        n = math.factorial(self.size)
        return [n // math.prod(math.factorial(int(c)) for c in row) for row in counts]


def _counter_automaton(g: Group) -> tuple[Automaton, np.ndarray]:
    T = g.template
    n = g.size
    start = [0] * T.n_states
    start[T.initial] = n
    index = {tuple(start): 0}
    rows = [tuple(start)]
    moves = [
        (int(q), T.events[int(e)], int(r)) for q, e, r in zip(T.src, T.evt, T.dst, strict=True)
    ]
    labels = list(dict.fromkeys(g.label(x, q) for q, x, _ in moves))
    lidx = {x: i for i, x in enumerate(labels)}
    src, evt, dst = [], [], []
    k = 0
    while k < len(rows):
        c = rows[k]
        for q, x, r in moves:
            if c[q] == 0:
                continue
            nxt = list(c)
            nxt[q] -= 1
            nxt[r] += 1
            t = tuple(nxt)
            if t not in index:
                index[t] = len(rows)
                rows.append(t)
            src.append(k)
            evt.append(lidx[g.label(x, q)])
            dst.append(index[t])
        k += 1
    counts = np.array(rows, dtype=np.int64).reshape(len(rows), T.n_states)
    unmarked = ~T.marked
    marked = np.asarray(~(counts[:, unmarked] > 0).any(axis=1), dtype=bool)
    ctrl_of = dict(zip(T.events, T.controllable.tolist(), strict=True))
    obs_of = dict(zip(T.events, T.observable.tolist(), strict=True))
    local = [_group_label(x)[1] for x in labels]
    names = ["+".join(f"{T.state_name(q)}*{v}" for q, v in enumerate(row) if v) for row in rows]
    A = Automaton.from_arrays(
        f"{g.name.upper()}^{n}",
        labels,
        [ctrl_of[x] for x in local],
        len(rows),
        0,
        marked,
        src,
        evt,
        dst,
        observable=[obs_of[x] for x in local],
        state_names=names,
    )
    return A, counts


def _group_label(label: str) -> tuple[str, str, str]:
    """:func:`label_parts` of a label known to be a group's."""
    parts = label_parts(label)
    if parts is None:
        raise SymmetryError(f"{label!r} is not the label of a group event")
    return parts


def label_parts(label: str) -> tuple[str, str, str] | None:
    """``'ugv.start@B1'`` -> ``('ugv', 'start', 'B1')``; None for a non-group event.

    Parameters
    ----------
    label : str
    """
    head, at, state = label.rpartition(AT)
    if not at:
        return None
    group, dot, local = head.partition(".")
    if not dot:
        return None
    return group, local, state


# ---------------------------------------------------------------------- groups
def _local_view(c: Automaton) -> tuple[str, ...] | None:
    """Event names of ``c`` without its ``name.`` prefix, or None if one lacks it."""
    p = c.name + "."
    if not all(e.startswith(p) for e in c.events):
        return None
    return tuple(e[len(p) :] for e in c.events)


def _signature(c: Automaton, local: tuple[str, ...]) -> tuple:
    return (
        local,
        c.controllable.tobytes(),
        c.observable.tobytes(),
        c.n_states,
        c.initial,
        c.marked.tobytes(),
        c.src.tobytes(),
        c.evt.tobytes(),
        c.dst.tobytes(),
        c.state_names,
    )


def _group_name(members: Sequence[str], taken: set[str]) -> str:
    stem = os.path.commonprefix(list(members)).rstrip("0123456789_") or "group"
    name, k = stem, 2
    while name in taken:
        name, k = f"{stem}{k}", k + 1
    return name


def find_groups(
    components: Sequence[Automaton],
    candidates: Mapping[str, Sequence[str]] | None = None,
    min_size: int = 2,
) -> list[Group]:
    """Groups of components that are identical up to the ``instance.`` event prefix.

    Parameters
    ----------
    components : sequence of Automaton
        Team components named like their instances, events ``instance.event``.
    candidates : mapping of str to sequence of str, optional
        Groups to consider (e.g. a system file's ``ugv -> ugv1..ugvN``); members that
        are not identical are split off.  By default every set of identical components.
    min_size : int
        Smallest group worth reducing.

    Returns
    -------
    list of Group
        In order of their first member; components with shared (unprefixed) events
        are never grouped.

    Examples
    --------
    >>> def M(n):
    ...     return Automaton.from_lists(n, ["i", "w"], [f"{n}.s", f"{n}.f"],
    ...         [("i", f"{n}.s", "w"), ("w", f"{n}.f", "i")], "i", ["i"], [f"{n}.s"])
    >>> A = Automaton.from_lists("a", ["0"], ["a.t"], [("0", "a.t", "0")], "0", ["0"])
    >>> [(g.name, g.members) for g in find_groups([A, M("m1"), M("m2")])]
    [('m', ('m1', 'm2'))]
    >>> [g.members for g in find_groups([A, M("m1"), M("m2"), M("x")], {"m": ["m1", "m2"]})]
    [('m1', 'm2')]
    """
    pos = {c.name: i for i, c in enumerate(components)}
    pools = (
        [[pos[m] for m in ms if m in pos] for ms in candidates.values()]
        if candidates is not None
        else [list(range(len(components)))]
    )
    by_sig: dict[tuple, list[int]] = {}
    locals_: dict[int, tuple[str, ...]] = {}
    for k, pool in enumerate(pools):
        for i in pool:
            lv = _local_view(components[i])
            if lv is None:
                continue
            locals_[i] = lv
            by_sig.setdefault((k, _signature(components[i], lv)), []).append(i)
    taken = {c.name for c in components}
    groups = []
    keys = list(candidates) if candidates is not None else []
    for (k, _), idx in sorted(by_sig.items(), key=lambda kv: kv[1][0]):
        if len(idx) < min_size:
            continue
        first = components[idx[0]]
        template = first.replace(name=first.name, events=locals_[idx[0]])
        members = [components[i].name for i in idx]
        name = (
            keys[k]
            if keys and keys[k] not in taken and "." not in keys[k]
            else _group_name(members, taken)
        )
        taken.add(name)
        groups.append(Group(name, tuple(components[i].name for i in idx), template))
    return groups


# ---------------------------------------------------------------------- specs
def _owners(groups: Sequence[Group]) -> dict[str, tuple[int, int, str]]:
    """Team event -> (group index, member index, local event)."""
    out = {}
    for gi, g in enumerate(groups):
        for mi in range(g.size):
            for x in g.template.events:
                out[g.team_event(mi, x)] = (gi, mi, x)
    return out


def lift_spec(spec: Automaton, groups: Sequence[Group], name: str | None = None) -> Automaton:
    """The specification over quotient labels; it must treat every member alike.

    A transition on ``ugv3.x`` from state ``s`` must exist, with the same target, for
    every member of the group (as the system file's ``ugv: all`` binding writes it).

    Parameters
    ----------
    spec : Automaton
        The specification.
    groups : Sequence[Group]
        Groups of identical instances (the system's groups).
    name : str | None, optional
        Name of the result (by default one made from the inputs).

    Raises
    ------
    SymmetryError
        Naming the specification, state and event that break the symmetry.

    Examples
    --------
    >>> def M(n):
    ...     return Automaton.from_lists(n, ["i", "w"], [f"{n}.s", f"{n}.f"],
    ...         [("i", f"{n}.s", "w"), ("w", f"{n}.f", "i")], "i", ["i"], [f"{n}.s"])
    >>> g = find_groups([M("m1"), M("m2")])
    >>> K = Automaton.from_lists("K", ["0", "1"], ["m1.f", "m2.f", "m1.s", "m2.s"],
    ...     [("0", "m1.s", "1"), ("0", "m2.s", "1"), ("1", "m1.f", "0"), ("1", "m2.f", "0")],
    ...     "0", ["0"], ["m1.s", "m2.s"])
    >>> lift_spec(K, g).transitions()
    [('0', 'm.s@i', '1'), ('1', 'm.f@w', '0')]
    """
    owners = _owners(groups)
    uniform: dict[tuple[int, int, str], dict[int, int]] = {}
    plain: list[tuple[int, str, int]] = []
    for s, e, d in zip(spec.src.tolist(), spec.evt.tolist(), spec.dst.tolist(), strict=True):
        ev = spec.events[e]
        if ev in owners:
            gi, mi, x = owners[ev]
            uniform.setdefault((s, gi, x), {})[mi] = d
        else:
            plain.append((s, ev, d))
    for ev in spec.events:
        if ev in owners:
            gi, _, x = owners[ev]
            for mi in range(groups[gi].size):
                if groups[gi].team_event(mi, x) not in spec.event_set:
                    raise SymmetryError(
                        f"specification {spec.name!r} has event {ev!r} but not "
                        f"{groups[gi].team_event(mi, x)!r}: it does not treat all members of "
                        f"group {groups[gi].name!r} alike"
                    )
    out = list(plain)
    for (s, gi, x), targets in uniform.items():
        g = groups[gi]
        if len(targets) != g.size or len(set(targets.values())) != 1:
            miss = [g.members[m] for m in range(g.size) if m not in targets]
            why = (
                f"no transition for {miss[0]}.{x}"
                if miss
                else f"the members' {x} transitions go to different states"
            )
            raise SymmetryError(
                f"specification {spec.name!r}, state {spec.state_name(s)!r}: {why}; it does "
                f"not treat all members of group {g.name!r} alike"
            )
        d = next(iter(targets.values()))
        T = g.template
        xi = T.events.index(x)
        for q in T.src[T.evt == xi].tolist():
            out.append((s, g.label(x, q), d))
    events = list(dict.fromkeys(e for _, e, _ in out))
    events += [e for e in _lifted_alphabet(spec, groups, owners) if e not in events]
    ctrl = _label_flags(events, spec, groups, owners, "controllable")
    obs = _label_flags(events, spec, groups, owners, "observable")
    states = [spec.state_name(i) for i in range(spec.n_states)]
    return Automaton.from_lists(
        name or spec.name,
        states,
        events,
        [(states[s], e, states[d]) for s, e, d in out],
        states[spec.initial],
        [states[i] for i in np.flatnonzero(spec.marked)],
        controllable=[e for e, c in zip(events, ctrl, strict=True) if c],
        observable=[e for e, o in zip(events, obs, strict=True) if o],
    )


def _lifted_alphabet(
    spec: Automaton, groups: Sequence[Group], owners: dict[str, tuple[int, int, str]]
) -> list[str]:
    """Every label of the spec's alphabet (also those with no transition: forbidden)."""
    out: list[str] = []
    for ev in spec.events:
        if ev not in owners:
            out.append(ev)
            continue
        gi, _, x = owners[ev]
        T = groups[gi].template
        xi = T.events.index(x)
        out += [groups[gi].label(x, q) for q in T.src[T.evt == xi].tolist()]
    return list(dict.fromkeys(out))


def _label_flags(
    events: list[str],
    spec: Automaton,
    groups: Sequence[Group],
    owners: dict[str, tuple[int, int, str]],
    attr: str,
) -> list[bool]:
    flags = dict(zip(spec.events, getattr(spec, attr).tolist(), strict=True))
    out = []
    for e in events:
        if e in flags:
            out.append(bool(flags[e]))
            continue
        p = label_parts(e)
        assert p is not None
        g = next(g for g in groups if g.name == p[0])
        out.append(bool(flags[g.team_event(0, p[1])]))
    return out


# ---------------------------------------------------------------------- back to the team
def concretize(labels: Iterable[str], groups: Sequence[Group]) -> tuple[str, ...]:
    """A team string for a quotient string: each ``x@q`` by the first member in ``q``.

    The result has the same length and, by the bisimulation, reaches a team state in the
    orbit the quotient string reaches; a shortest quotient witness gives a shortest team
    witness.

    Parameters
    ----------
    labels : Iterable[str]
    groups : Sequence[Group]
        Groups of identical instances (the system's groups).

    Raises
    ------
    SymmetryError
        If no member is in the label's state (the string is not in the quotient).
    """
    by_name = {g.name: g for g in groups}
    where = {g.name: [g.template.initial] * g.size for g in groups}
    out = []
    for lab in labels:
        p = label_parts(lab)
        if p is None or p[0] not in by_name:
            out.append(lab)
            continue
        g = by_name[p[0]]
        T = g.template
        q = T.state_index(p[2])
        pos = where[g.name]
        if q not in pos:
            raise SymmetryError(f"label {lab!r}: no member of {g.name!r} is in state {p[2]!r}")
        m = pos.index(q)
        pos[m] = T.succ(q, T.event_index(p[1]))
        out.append(g.team_event(m, p[1]))
    return tuple(out)


def explicit_size(A: Automaton, groups: Sequence[Group]) -> tuple[int, int]:
    """States and transitions of the team automaton that quotient ``A`` stands for.

    ``A`` must contain each group's counter automaton as a factor (a product with
    ``UGV^N``, e.g. a local plant or a supervisor computed on the quotient), so that the
    count vector of each of its states is determined; an orbit with counts ``m`` has
    ``N!/(m_1!...m_n!)`` members, and a transition ``x@q`` from it ``m_q`` copies per member.

    Parameters
    ----------
    A : Automaton
        An automaton.
    groups : Sequence[Group]
        Groups of identical instances (the system's groups).
    """
    from .product import explore

    if A.is_empty:
        return 0, 0
    used = [g for g in groups if any((lp := label_parts(e)) and lp[0] == g.name for e in A.events)]
    if not used:
        return A.n_states, A.n_transitions
    x = explore([A, *(g.counter()[0] for g in used)])
    if x.n_states != A.n_states:
        raise SymmetryError(
            f"{A.name!r} does not track the counts of its groups: "
            f"{x.n_states} product states for {A.n_states}"
        )
    order = x.local_states(0)
    back = np.empty(A.n_states, dtype=np.int64)
    back[order] = np.arange(A.n_states)  # back[A state] = product state
    key = np.zeros(A.n_states, dtype=np.int64)
    radix = 1
    per_group = []
    for k, g in enumerate(used, 1):
        cs = x.local_states(k)[back]
        per_group.append(cs)
        key = key + cs.astype(np.int64) * radix
        radix *= g.counter()[0].n_states
    weight = _weights(key, per_group, used)
    states = sum(
        int(c) * weight[int(k)] for k, c in zip(*np.unique(key, return_counts=True), strict=True)
    )
    trans = _transition_weight(A, key, per_group, used, weight)
    return states, trans


def _weights(key: np.ndarray, per_group: list[np.ndarray], used: Sequence[Group]) -> dict:
    mults = [g.multiplicities() for g in used]
    weight: dict[int, int] = {}
    for k in np.unique(key).tolist():
        i = int(np.flatnonzero(key == k)[0])
        weight[k] = math.prod(m[int(cs[i])] for m, cs in zip(mults, per_group, strict=True))
    return weight


def _transition_weight(
    A: Automaton, key: np.ndarray, per_group: list[np.ndarray], used: Sequence[Group], weight: dict
) -> int:
    """Sum over transitions of (orbit size of the source) x (members that can move)."""
    col = np.ones(len(A.events), dtype=np.int64) * -1  # template state index per label
    grp = np.full(len(A.events), -1, dtype=np.int64)
    for j, e in enumerate(A.events):
        p = label_parts(e)
        if p is None:
            continue
        for gi, g in enumerate(used):
            if g.name == p[0]:
                grp[j], col[j] = gi, g.template.state_index(p[2])
    total = 0
    k_src = key[A.src]
    for gi in [-1, *range(len(used))]:
        sel = grp[A.evt] == gi
        if not sel.any():
            continue
        if gi < 0:
            ks, cnt = np.unique(k_src[sel], return_counts=True)
            total += sum(int(c) * weight[int(k)] for k, c in zip(ks, cnt, strict=True))
            continue
        counts = used[gi].counter()[1]
        movers = counts[per_group[gi][A.src[sel]], col[A.evt[sel]]]
        pair = k_src[sel] * (int(movers.max()) + 1) + movers
        ps, cnt = np.unique(pair, return_counts=True)
        base = int(movers.max()) + 1
        total += sum(
            int(c) * weight[int(p) // base] * (int(p) % base) for p, c in zip(ps, cnt, strict=True)
        )
    return total


# ---------------------------------------------------------------------- supervisors
class SymmetricSupervisor:
    """An on-line supervisor over team events, computed on the quotient.

    Tracks the quotient supervisor's state and the local state of every group member,
    so each team event ``ugv3.x`` is translated to its label ``ugv.x@q``.  Use it where a
    modular supervisor of a large team has no explicit automaton of practical size.

    Parameters
    ----------
    quotient : Automaton
        Supervisor over quotient labels (and non-group team events).
    groups : sequence of Group
        The groups its labels refer to.
    name : str, optional
        Supervisor name (default: the quotient's).

    Examples
    --------
    >>> def M(n):
    ...     return Automaton.from_lists(n, ["i", "w"], [f"{n}.s", f"{n}.f"],
    ...         [("i", f"{n}.s", "w"), ("w", f"{n}.f", "i")], "i", ["i"], [f"{n}.s"])
    >>> g = find_groups([M("m1"), M("m2")])
    >>> Q = Automaton.from_lists("S", ["0", "1"], ["m.s@i", "m.f@w"],
    ...     [("0", "m.s@i", "1"), ("1", "m.f@w", "0")], "0", ["0"], ["m.s@i"])
    >>> S = SymmetricSupervisor(Q, g)
    >>> S.enabled("m1.s"), S.execute("m1.s"), S.enabled("m2.s")  # one machine at a time
    (True, None, False)
    """

    def __init__(self, quotient: Automaton, groups: Sequence[Group], name: str | None = None):
        self.quotient = quotient
        self.name = name or quotient.name
        used = {lp[0] for e in quotient.events if (lp := label_parts(e))}
        self.groups = [g for g in groups if g.name in used]
        self._owner = _owners(self.groups)
        self._delta = quotient.delta()
        self._col = {e: j for j, e in enumerate(quotient.events)}
        evs = [e for e in quotient.events if label_parts(e) is None]
        for g in self.groups:
            locs = {lp[1] for e in quotient.events if (lp := label_parts(e)) and lp[0] == g.name}
            evs += [
                g.team_event(m, x) for m in range(g.size) for x in g.template.events if x in locs
            ]
        self.events = tuple(evs)
        self.reset()

    def reset(self) -> None:
        """Back to the initial state."""
        self.state = self.quotient.initial
        self.local = [[g.template.initial] * g.size for g in self.groups]

    def _column(self, event: str) -> tuple[int, tuple[int, int, int] | None]:
        own = self._owner.get(event)
        if own is None:
            return self._col.get(event, -1), None
        gi, mi, x = own
        g = self.groups[gi]
        q = self.local[gi][mi]
        return self._col.get(g.label(x, q), -1), (
            gi,
            mi,
            g.template.succ(q, g.template.event_index(x)),
        )

    def enabled(self, event: str) -> bool:
        """Whether the supervisor allows ``event`` now (events it does not know: yes).

        Parameters
        ----------
        event : str
            An event name.
        """
        if event not in self._owner and event not in self._col:
            return True
        j, _ = self._column(event)
        if j < 0:  # a move the template cannot make from the member's state
            return True
        return bool(self._delta[self.state, j] >= 0)

    def execute(self, event: str) -> None:
        """Follow ``event`` (the plant executed it); a disallowed event leaves it in place.

        Parameters
        ----------
        event : str
            An event name.
        """
        j, move = self._column(event)
        if move is not None:
            gi, mi, nxt = move
            if nxt >= 0:
                self.local[gi][mi] = nxt
        if j >= 0 and self._delta[self.state, j] >= 0:
            self.state = int(self._delta[self.state, j])

    def state_name(self) -> str:
        """Name of the current quotient state."""
        return self.quotient.state_name(self.state)
