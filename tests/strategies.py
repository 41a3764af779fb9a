"""Hypothesis strategies for random deterministic automata.

Events are drawn from one fixed pool ``a0..a9`` so that automata drawn in one test
share events.  Controllability is a property of the event *name* and is the same in
every automaton of a test: by default ``a<k>`` is controllable iff ``k`` is even
(:func:`default_controllable`); pass ``controllable=`` a mapping to override.

Keep ``max_examples`` modest (50-100) in the tests that use these strategies.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
from hypothesis import strategies as st

from hshc.des.automaton import Automaton

__all__ = [
    "EVENT_POOL",
    "default_controllable",
    "automata",
    "components",
    "plant_and_spec",
]

#: The events every strategy draws from.
EVENT_POOL: tuple[str, ...] = tuple(f"a{k}" for k in range(10))


def default_controllable(event: str) -> bool:
    """Controllability of a pool event: ``a<k>`` is controllable iff ``k`` is even.

    Names outside the pool are controllable iff their length is even.

    Examples
    --------
    >>> default_controllable("a0"), default_controllable("a1")
    (True, False)
    """
    if event.startswith("a") and event[1:].isdigit():
        return int(event[1:]) % 2 == 0
    return len(event) % 2 == 0


Controllability = Mapping[str, bool] | Callable[[str], bool] | None


def _ctrl_of(controllable: Controllability) -> Callable[[str], bool]:
    if controllable is None:
        return default_controllable
    if callable(controllable):
        return controllable
    return lambda e: bool(controllable[e])


@st.composite
def automata(
    draw: st.DrawFn,
    max_states: int = 6,
    min_events: int = 2,
    max_events: int = 6,
    alphabet: Sequence[str] | None = None,
    *,
    min_states: int = 1,
    controllable: Controllability = None,
    name: str | None = None,
    named_states: bool | None = None,
    random_initial: bool = True,
    density: float | None = None,
    min_marked: int = 0,
) -> Automaton:
    """A random deterministic automaton.

    Parameters
    ----------
    max_states, min_states : int
        Bounds on the number of states.
    min_events, max_events : int
        Bounds on the alphabet size when ``alphabet`` is not given.
    alphabet : sequence of str, optional
        Use exactly these events (in this order) instead of drawing from the pool.
    controllable : mapping or callable, optional
        Controllability by event name; :func:`default_controllable` by default.
    name : str, optional
        Automaton name; drawn (``G0``...) when omitted.
    named_states : bool, optional
        ``True``: states are named ``q0..``; ``False``: no state names (index names);
        ``None``: drawn.
    random_initial : bool
        Draw the initial state; otherwise it is state 0.
    density : float, optional
        Chance that a (state, event) pair has a transition; drawn from
        0.25/0.5/0.75/1.0 when omitted.  Shrinking removes transitions.
    min_marked : int
        Mark at least this many states (the first ones, counting from the initial).
    """
    ctrl = _ctrl_of(controllable)
    if alphabet is None:
        events = draw(
            st.lists(
                st.sampled_from(EVENT_POOL), min_size=min_events, max_size=max_events, unique=True
            )
        )
        events.sort(key=EVENT_POOL.index)
    else:
        events = list(alphabet)
    n = draw(st.integers(min_states, max_states))
    m = len(events)
    if density is None:
        density = draw(st.sampled_from([0.25, 0.5, 0.75, 1.0]))
    absent = round(100 * (1 - density))  # a slot is empty when its draw is below this
    src, evt, dst = [], [], []
    for i in range(n):
        for j in range(m):
            if draw(st.integers(0, 99)) >= absent:
                src.append(i)
                evt.append(j)
                dst.append(draw(st.integers(0, n - 1)))
    marked = draw(st.lists(st.booleans(), min_size=n, max_size=n))
    initial = draw(st.integers(0, n - 1)) if random_initial else 0
    for k in range(min(min_marked, n)):
        marked[(initial + k) % n] = True
    if named_states is None:
        named_states = draw(st.booleans())
    names = [f"q{i}" for i in range(n)] if named_states else None
    if name is None:
        name = f"G{draw(st.integers(0, 9))}"
    return Automaton.from_arrays(
        name,
        events,
        np.array([ctrl(e) for e in events], dtype=bool),
        n,
        initial,
        marked,
        src,
        evt,
        dst,
        state_names=names,
    )


@st.composite
def components(
    draw: st.DrawFn,
    min_n: int = 2,
    max_n: int = 4,
    *,
    max_states: int = 6,
    min_events: int = 2,
    max_events: int = 6,
    controllable: Controllability = None,
    **automaton_kw: object,
) -> list[Automaton]:
    """2-4 automata (1-6 states, 2-6 events each) with overlapping alphabets.

    Each component after the first shares at least one event with an earlier one, so
    the synchronous product is genuinely coupled.  Components are named ``G1, G2, ...``;
    other keyword arguments go to :func:`automata`.
    """
    count = draw(st.integers(min_n, max_n))
    out: list[Automaton] = []
    used: list[str] = []
    for c in range(count):
        events = draw(
            st.lists(
                st.sampled_from(EVENT_POOL), min_size=min_events, max_size=max_events, unique=True
            )
        )
        if used and not set(events) & set(used):
            shared = draw(st.sampled_from(used))
            events = [shared, *events[: max_events - 1]]
        events.sort(key=EVENT_POOL.index)
        used.extend(e for e in events if e not in used)
        out.append(
            draw(
                automata(
                    max_states=max_states,
                    alphabet=events,
                    controllable=controllable,
                    name=f"G{c + 1}",
                    **automaton_kw,
                )
            )  # type: ignore[arg-type]
        )
    return out


@st.composite
def plant_and_spec(
    draw: st.DrawFn,
    min_n: int = 1,
    max_n: int = 3,
    *,
    max_states: int = 4,
    spec_max_states: int = 4,
    controllable: Controllability = None,
) -> tuple[list[Automaton], Automaton]:
    """Plant components and a spec over a non-empty subset of the plants' events.

    The spec's events keep the plants' controllability.  Plants and spec start in state
    0, which is marked, and have dense transitions (50-100 %), so that supervisors are
    often non-empty.  The defaults keep the product small (at most 4**3 * 4 states) so
    that reference tools stay fast.
    """
    dense = st.sampled_from([0.5, 0.75, 1.0])
    plants = draw(
        components(
            min_n,
            max_n,
            max_states=max_states,
            controllable=controllable,
            random_initial=False,
            density=draw(dense),
            min_marked=1,
        )
    )
    pool = sorted({e for g in plants for e in g.events}, key=EVENT_POOL.index)
    spec_events = draw(st.lists(st.sampled_from(pool), min_size=1, max_size=len(pool), unique=True))
    spec_events.sort(key=EVENT_POOL.index)
    spec = draw(
        automata(
            max_states=spec_max_states,
            alphabet=spec_events,
            controllable=controllable,
            name="K",
            random_initial=False,
            density=draw(dense),
            min_marked=1,
        )
    )
    return plants, spec
