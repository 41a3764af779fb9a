"""Property tests of the DES core on random automata (hypothesis).

The supervisory-control laws that must hold for every plant and spec:
L(supcon(G,K)) ⊆ L(G) ∩ L(K); the result is controllable and nonblocking; supcon is
idempotent; minstate keeps the language; supreduce meets the plant to the same
behaviour; one-pass composition equals pairwise composition.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import automata, components, plant_and_spec

from hshc.des import (
    is_controllable,
    is_nonblocking,
    is_sublanguage,
    isomorphic,
    language_equal,
    meet,
    minstate,
    project,
    selfloop,
    supcon,
    supreduce,
    sync,
    trim,
)

SETTINGS = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _closed_loop_bound(plants, spec):
    """G ∥ K with K self-looped: the behaviour supcon must stay inside."""
    return sync(*plants, spec)


@SETTINGS
@given(plant_and_spec())
def test_supcon_within_plant_and_spec(ps):
    plants, spec = ps
    S = supcon(plants, spec)
    assert is_sublanguage(S, _closed_loop_bound(plants, spec))
    assert is_sublanguage(S, sync(*plants))


@SETTINGS
@given(plant_and_spec())
def test_supcon_is_controllable_and_nonblocking(ps):
    plants, spec = ps
    S = supcon(plants, spec)
    assert is_nonblocking(S)
    assert S.is_empty or is_controllable(plants, S)
    assert S.is_empty or language_equal(S, trim(S))


@SETTINGS
@given(plant_and_spec())
def test_supcon_is_idempotent(ps):
    plants, spec = ps
    S = supcon(plants, spec)
    if S.is_empty:
        return
    S2 = supcon(plants, S)
    assert language_equal(S, S2)


@SETTINGS
@given(plant_and_spec(), st.data())
def test_supcon_is_supremal_among_controllable_trims(ps, data):
    """A controllable, nonblocking K is its own supcon; and supcon is monotone: for a
    stricter specification K' = K meet R, supcon(G, K') is within supcon(G, K) (issue 14:
    the former form meet(S, S) = S could not fail)."""
    plants, spec = ps
    bound = _closed_loop_bound(plants, spec)
    S = supcon(plants, spec)
    if is_nonblocking(bound) and is_controllable(plants, spec):
        assert language_equal(S, trim(bound))
    ctl = [spec.controllable[i] for i in range(spec.n_events)]
    R = data.draw(
        automata(
            max_states=3,
            alphabet=list(spec.events),
            name="R",
            controllable=dict(zip(spec.events, ctl, strict=True)),
            random_initial=False,
            min_marked=1,
        )
    )
    stricter = meet(spec, R)
    assert is_sublanguage(stricter, spec)
    assert is_sublanguage(supcon(plants, stricter), S)


@SETTINGS
@given(automata(max_states=7, max_events=4))
def test_minstate_keeps_language_and_is_minimal_fixpoint(A):
    M = minstate(A)
    assert language_equal(M, A)
    M2 = minstate(M)
    assert isomorphic(M, M2)


@SETTINGS
@given(plant_and_spec(max_n=2))
def test_supreduce_meets_plant_to_same_behaviour(ps):
    plants, spec = ps
    S = supcon(plants, spec)
    if S.is_empty:
        return
    R = supreduce(plants, S)
    assert R.n_states <= S.n_states
    assert language_equal(sync(*plants, R), sync(*plants, S))


@SETTINGS
@given(components())
def test_one_pass_sync_equals_pairwise(parts):
    one = sync(*parts)
    acc = parts[0]
    for p in parts[1:]:
        acc = sync(acc, p)
    assert (one.n_states, one.n_transitions) == (acc.n_states, acc.n_transitions)
    assert language_equal(one, acc)


@SETTINGS
@given(components(max_n=3))
def test_sync_equals_meet_of_selflooped(parts):
    events = sorted({e for p in parts for e in p.events})
    ctrl = {e for p in parts for e in p.controllable_events}
    looped = [
        selfloop(p, [e for e in events if e not in p.event_set], controllable=ctrl) for p in parts
    ]
    assert language_equal(sync(*parts), meet(*looped))


@SETTINGS
@given(automata(max_states=6, max_events=5), st.data())
def test_projection_is_deterministic_and_preserves_projected_strings(A, data):
    keep = data.draw(st.lists(st.sampled_from(A.events), unique=True))
    P = project(A, keep)
    assert set(P.events) == set(keep)
    # every string of A, projected, is in P: check on A ∥ P (P over the kept events)
    assert language_equal(sync(A, P), A, marked=False)


@settings(max_examples=100, deadline=None)
@given(n=st.integers(1, 60), data=st.data())
def test_backward_numpy_and_scipy_transposes_agree(n, data):
    """Both transposes of :func:`hshc.des.fixpoint.backward` give identical arrays."""
    import scipy.sparse as sp

    from hshc.des import fixpoint

    m = data.draw(st.integers(0, 300))
    src = np.sort(
        np.array(data.draw(st.lists(st.integers(0, n - 1), min_size=m, max_size=m)), dtype=np.int64)
    )
    dst = np.array(
        data.draw(st.lists(st.integers(0, n - 1), min_size=m, max_size=m)), dtype=np.int64
    )
    ptr, srcs = fixpoint._backward_numpy(n, src, dst)
    fwd, _ = fixpoint.forward(n, src, dst)
    c = sp.csr_matrix((np.ones(m, np.int8), dst.astype(np.int32), fwd), shape=(n, n)).tocsc()
    np.testing.assert_array_equal(ptr, c.indptr)
    np.testing.assert_array_equal(srcs, c.indices)
    assert srcs.dtype == c.indices.dtype


@settings(max_examples=60, deadline=None)
@given(plant_and_spec())
def test_supcon_with_data_equals_supcon_and_condat(ps):
    """Control data read off supcon's own exploration equals condat on a second product."""
    from hshc.des import condat, supcon, supcon_with_data

    plants, K = ps
    S, table = supcon_with_data(plants, K, name="S")
    ref = supcon(plants, K, name="S")
    assert (S.n_states, S.transitions(), S.marked.tolist()) == (
        ref.n_states,
        ref.transitions(),
        ref.marked.tolist(),
    )
    assert table.as_dict() == condat(plants, S)
