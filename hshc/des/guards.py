"""Supervisors as guards: for every controllable event, the condition under which the
symbolic supervisor enables it, simplified and made readable.

For a controllable event ``e`` of :class:`~hshc.des.symbolic.SymbolicSupervisor` let
``allowed`` be the supervisor states from which ``e`` leads to a supervisor state and
``care`` the supervisor states where the plant and the specifications can take ``e`` at
all.  Outside ``care`` the guard's value does not matter (the state is unreachable under
supervision, or ``e`` is not possible there anyway), so the guard is ``allowed``
simplified with ``care`` as don't-care set: CUDD's *restrict* (Coudert and Madre's
generalized cofactor, kept when it is smaller), or the negation of the forbidden set so
simplified, whichever BDD is smaller: the reduced guards of Miremadi, Åkesson and
Lennartson.  The BDD is then read as a sum of cubes over the components' fields
(location, variables), cubes that differ in one field are merged, and each field's set
of values is written as a location test or an integer range.

A :class:`Guard` is data (a list of cubes); :func:`render` writes it with names chosen
by the caller (the report's and the written-back model's).

References
----------
S. Miremadi, K. Åkesson, B. Lennartson, "Symbolic computation of reduced guards in
supervisory control", IEEE T-ASE 8(4):754-765, 2011.
O. Coudert, J. C. Madre, "A unified framework for the formal verification of
sequential circuits", ICCAD 1990 (restrict).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from .automaton import DESError
from .symbolic import StateFields, SymbolicSupervisor, exact_count

__all__ = ["Guard", "supervisor_guards", "render", "MAX_CUBES"]

#: Most cubes one guard may have before it is refused as unreadable.
MAX_CUBES = 4096

#: A cube: (component, field) -> the field's codes allowed (absent: any value).
Cube = dict[tuple[int, int], frozenset[int]]


@dataclass(frozen=True)
class Guard:
    """The enabling condition of one controllable event.

    Attributes
    ----------
    event : str
    cubes : tuple of Cube
        Disjunction of conjunctions of field tests; ``()`` is false, ``({},)`` true.
    negated : bool
        The condition is the negation of ``cubes`` (chosen when shorter).
    forbidden_states : int
        Supervisor states where the plant could take the event but the supervisor
        disables it.
    bdd_nodes : int
        Nodes of the simplified guard's BDD.
    """

    event: str
    cubes: tuple[Cube, ...]
    negated: bool
    forbidden_states: int
    bdd_nodes: int

    @property
    def is_true(self) -> bool:
        """Whether the supervisor never disables the event (where it is possible)."""
        return self.cubes == ({},) if not self.negated else self.cubes == ()


def _cofactors(u):
    lo, hi = u.low, u.high
    return (~lo, ~hi) if u.negated else (lo, hi)


def _paths(bdd, u, limit: int) -> list[dict[str, bool]]:
    """Paths to true of ``u``: partial assignments of its variables."""
    out: list[dict[str, bool]] = []

    def walk(v, acc: dict[str, bool]) -> None:
        if len(out) > limit:
            return
        if v == bdd.true:
            out.append(dict(acc))
            return
        if v == bdd.false:
            return
        lo, hi = _cofactors(v)
        acc[v.var] = False
        walk(lo, acc)
        acc[v.var] = True
        walk(hi, acc)
        del acc[v.var]

    walk(u, {})
    return out


def _cube(sup: SymbolicSupervisor, path: Mapping[str, bool], where: dict) -> Cube | None:
    """The path as field value sets (None: no valid value of some field)."""
    touched: dict[tuple[int, int], dict[int, bool]] = {}
    for var, val in path.items():
        k, j, i = where[var]
        touched.setdefault((k, j), {})[i] = val
    cube: Cube = {}
    for (k, j), bits in touched.items():
        size = sup.fields[k].sizes[j]
        vals = frozenset(
            c for c in range(size) if all(((c >> i) & 1) == int(b) for i, b in bits.items())
        )
        if not vals:
            return None
        if len(vals) < size:
            cube[(k, j)] = vals
    return cube


def _merge(cubes: list[Cube], sizes: Mapping[tuple[int, int], int]) -> list[Cube]:
    """Merge cubes that differ in the values of one field only, until none do; a field
    that then takes every value is dropped from its cube."""
    changed = True
    while changed:
        changed = False
        out: list[Cube] = []
        for c in cubes:
            for n, d in enumerate(out):
                if c.keys() != d.keys():
                    continue
                diff = [f for f in c if c[f] != d[f]]
                if len(diff) <= 1:
                    merged = dict(d)
                    for f in diff:
                        merged[f] = d[f] | c[f]
                    out[n] = {f: v for f, v in merged.items() if len(v) < sizes[f]}
                    changed = True
                    break
            else:
                out.append(c)
        cubes = out
    return cubes


def _cover(sup: SymbolicSupervisor, g, event: str) -> list[Cube]:
    """The guard's BDD as merged cubes over the components' fields."""
    where = {
        v: (k, j, i)
        for k, fv in enumerate(sup.enc.field_vars)
        for j, bits in enumerate(fv)
        for i, v in enumerate(bits)
    }
    paths = _paths(sup.bdd, g, MAX_CUBES)
    if len(paths) > MAX_CUBES:
        raise DESError(
            f"the guard of {event!r} has more than {MAX_CUBES:,} terms; too large to write "
            "as an expression (use the explicit supervisor)"
        )
    cubes = [c for c in (_cube(sup, p, where) for p in paths) if c is not None]
    sizes = {(k, j): n for k, f in enumerate(sup.fields) for j, n in enumerate(f.sizes)}
    return _merge(cubes, sizes)


def supervisor_guards(sup: SymbolicSupervisor) -> list[Guard]:
    """The reduced guard of every controllable event of the supervisor.

    Parameters
    ----------
    sup : SymbolicSupervisor
        From :func:`hshc.des.symbolic.symbolic_supervisor`.

    Returns
    -------
    list of Guard
        In alphabet order; an empty supervisor gives false guards.
    """
    from dd import cudd

    bdd = sup.bdd
    out: list[Guard] = []
    for e, c in zip(sup.events, sup.controllable, strict=True):
        if not c:
            continue
        ks = sup.trans[e][1]
        care = sup.reach & sup.enabled_by(e, ks)
        allowed = sup.allowed(e)
        forbidden = care & ~allowed
        sup.watch.check("the guards", e)
        cur = [v for c in sup.enc.cur for v in c]
        n_forb = exact_count(bdd, forbidden, cur) if forbidden != bdd.false else 0
        if care == bdd.false or forbidden == bdd.false:
            out.append(Guard(e, ({},), False, n_forb, 1))
            continue
        if allowed == bdd.false:
            out.append(Guard(e, (), False, n_forb, 1))
            continue
        g_pos = cudd.restrict(allowed, care)
        g_neg = cudd.restrict(forbidden, care)
        neg = len(g_neg) < len(g_pos)
        g = g_neg if neg else g_pos
        cubes = _cover(sup, g, e)
        out.append(Guard(e, tuple(cubes), neg, n_forb, len(g)))
    return out


def _ranges(vals: Sequence[int]) -> list[tuple[int, int]]:
    out: list[tuple[int, int]] = []
    for v in sorted(vals):
        if out and v == out[-1][1] + 1:
            out[-1] = (out[-1][0], v)
        else:
            out.append((v, v))
    return out


def _field_text(
    f: StateFields, j: int, vals: frozenset[int], loc: Callable[[int], str], var: str
) -> str:
    kind = f.kinds[j]
    if kind == "loc":
        names = [loc(c) for c in sorted(vals)]
        return names[0] if len(names) == 1 else "(" + " or ".join(names) + ")"
    if kind == "bool":
        return var if vals == {1} else f"not {var}"
    lo, hi = f.offsets[j], f.offsets[j] + f.sizes[j] - 1
    parts = []
    for a, b in _ranges([f.offsets[j] + c for c in vals]):
        if a == b:
            parts.append(f"{var} == {a}")
        elif a == lo:
            parts.append(f"{var} <= {b}")
        elif b == hi:
            parts.append(f"{var} >= {a}")
        else:
            parts.append(f"{a} <= {var} <= {b}")
    return parts[0] if len(parts) == 1 else "(" + " or ".join(parts) + ")"


def _at(location: Callable[[int, int], str], k: int) -> Callable[[int], str]:
    return lambda c: location(k, c)


def render(
    guard: Guard,
    fields: Sequence[StateFields],
    location: Callable[[int, int], str],
    variable: Callable[[int, int], str],
) -> str:
    """The guard as an expression of :mod:`hshc.model.expr`.

    Parameters
    ----------
    guard : Guard
    fields : sequence of StateFields
        Per component, as in the supervisor.
    location : callable
        ``(component, location code) -> text`` of the test "the component is there".
    variable : callable
        ``(component, field) -> name`` of a variable.

    Returns
    -------
    str
        ``true``, ``false`` or the expression.
    """
    if not guard.cubes:
        return "true" if guard.negated else "false"
    if guard.cubes == ({},):
        return "false" if guard.negated else "true"
    terms = []
    for cube in guard.cubes:
        lits = [
            _field_text(
                fields[k],
                j,
                vals,
                _at(location, k),
                "" if fields[k].kinds[j] == "loc" else variable(k, j),
            )  # fmt: skip
            for (k, j), vals in sorted(cube.items())
        ]
        terms.append(" and ".join(lits) if lits else "true")
    if len(terms) == 1:
        body = terms[0]
    else:
        body = " or ".join(f"({t})" if " and " in t else t for t in terms)
    return f"not ({body})" if guard.negated else body
