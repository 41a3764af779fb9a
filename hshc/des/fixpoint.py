"""Vectorized fixpoints over transition arrays: reachability, co-reachability, supcon.

Every function works on plain index arrays (``src``, ``dst``) so that the same code
serves explicit automata and the implicit products of :mod:`hshc.des.product`.  Each
loop iterates over BFS frontiers, never over single states.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "forward",
    "backward",
    "reachable",
    "coreachable",
    "backward_closure",
    "supcon_fixpoint",
]


def forward(n: int, src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Adjacency ``(indptr, targets)`` by source; ``src`` must be sorted.

    Parameters
    ----------
    n : int
    src : np.ndarray
    dst : np.ndarray
    """
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    return indptr, dst


#: Below this many transitions :func:`backward` sorts with numpy and does not import
#: scipy: its import alone costs about 0.15 s, and a numpy sort of packed (target,
#: source) keys is within that of scipy's conversion up to about 3 M transitions
#: (850 k: 0.019 s against 0.014 s + the import; 3 M: 0.19 s against 0.06 s + 0.15 s).
SCIPY_TRANSPOSE_MIN = 1 << 22


def backward(n: int, src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Adjacency ``(indptr, sources)`` by target; ``src`` must be sorted.

    Sources of each target come out in ascending order.  Large inputs use scipy's CSR ->
    CSC conversion (a counting sort in O(n + edges)); smaller ones sort the 64-bit keys
    ``dst << 32 | src`` with numpy (about 5 times faster than a stable argsort of
    ``dst``), which gives the same arrays.

    Parameters
    ----------
    n : int
    src : np.ndarray
    dst : np.ndarray
    """
    if len(dst) < SCIPY_TRANSPOSE_MIN:
        return _backward_numpy(n, src, dst)
    import scipy.sparse as sp

    fwd_ptr, _ = forward(n, src, dst)
    ones = np.ones(len(dst), dtype=np.int8)
    m = sp.csr_matrix((ones, dst.astype(np.int32, copy=False), fwd_ptr), shape=(n, n))
    c = m.tocsc()
    return c.indptr.astype(np.int64, copy=False), c.indices


def _backward_numpy(n: int, src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(dst, minlength=n), out=indptr[1:])
    keys = np.left_shift(dst.astype(np.int64), 32)
    keys |= src.astype(np.int64, copy=False)
    keys.sort()
    return indptr, (keys & 0xFFFFFFFF).astype(np.int32)


def _gather(indptr: np.ndarray, targets: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Concatenated adjacency lists of ``rows``."""
    starts = indptr[rows]
    lens = indptr[rows + 1] - starts
    total = int(lens.sum())
    if total == 0:
        return targets[:0]
    offs = np.repeat(starts - np.cumsum(lens) + lens, lens)
    return targets[offs + np.arange(total)]


def _bfs(
    seeds: np.ndarray, n: int, adj: tuple[np.ndarray, np.ndarray], allowed: np.ndarray | None
) -> np.ndarray:
    """States reachable from ``seeds`` along ``adj``, staying inside ``allowed``."""
    indptr, targets = adj
    seen = np.zeros(n, dtype=bool)
    stamp = np.zeros(n, dtype=np.int64)
    frontier = np.asarray(seeds, dtype=np.int64)
    if allowed is not None:
        frontier = frontier[allowed[frontier]]
    seen[frontier] = True
    while len(frontier):
        nxt = _gather(indptr, targets, frontier)
        nxt = nxt[~seen[nxt]]
        if allowed is not None:
            nxt = nxt[allowed[nxt]]
        pos = np.arange(len(nxt))
        stamp[nxt] = pos  # one winner per distinct state: deduplicates without sorting
        frontier = nxt[stamp[nxt] == pos]
        seen[frontier] = True
    return seen


def reachable(
    n: int,
    src: np.ndarray,
    dst: np.ndarray,
    seeds: np.ndarray,
    allowed: np.ndarray | None = None,
    fwd: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """States reachable from ``seeds`` through states in ``allowed`` (all by default).

    ``src`` must be sorted (as in every :class:`~hshc.des.Automaton`).

    Parameters
    ----------
    n : int
    src : np.ndarray
    dst : np.ndarray
    seeds : np.ndarray
    allowed : np.ndarray | None, optional
    fwd : tuple[np.ndarray, np.ndarray] | None, optional
    """
    return _bfs(seeds, n, fwd if fwd is not None else forward(n, src, dst), allowed)


def coreachable(
    n: int,
    src: np.ndarray,
    dst: np.ndarray,
    targets: np.ndarray,
    allowed: np.ndarray | None = None,
    bwd: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """States from which ``targets`` can be reached through states in ``allowed``.

    Parameters
    ----------
    n : int
    src : np.ndarray
    dst : np.ndarray
    targets : np.ndarray
    allowed : np.ndarray | None, optional
    bwd : tuple[np.ndarray, np.ndarray] | None, optional
    """
    return _bfs(targets, n, bwd if bwd is not None else backward(n, src, dst), allowed)


def backward_closure(
    n: int,
    src: np.ndarray,
    dst: np.ndarray,
    dead: np.ndarray,
    bwd: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """All states that reach a ``dead`` state along the given (uncontrollable) edges.

    Parameters
    ----------
    n : int
    src : np.ndarray
    dst : np.ndarray
    dead : np.ndarray
    bwd : tuple[np.ndarray, np.ndarray] | None, optional
    """
    return _bfs(np.flatnonzero(dead), n, bwd if bwd is not None else backward(n, src, dst), None)


def supcon_fixpoint(
    n: int,
    src: np.ndarray,
    evt: np.ndarray,
    dst: np.ndarray,
    uncontrollable: np.ndarray,
    bad: np.ndarray,
    marked: np.ndarray,
    initial: int = 0,
) -> np.ndarray:
    """States of the supremal controllable nonblocking sub-behaviour of a product.

    Parameters
    ----------
    n, src, evt, dst : transitions of the product (plant x spec) graph.
    uncontrollable : bool array over events.
    bad : bool array over states where the spec blocks an uncontrollable plant event.
    marked : bool array over states.
    initial : int, optional
        The initial state of the product.

    Returns
    -------
    numpy.ndarray of bool
        The surviving states, restricted to those reachable from ``initial``.

    Notes
    -----
    Alternates two greatest fixpoints until neither removes a state (Wonham & Cai,
    *Supervisory Control of Discrete-Event Systems*, 2019, ch. 3): remove every state
    that reaches a removed state by uncontrollable events, then every state that can
    no longer reach a marked state.
    """
    u = uncontrollable[evt]
    usrc, udst = src[u], dst[u]
    ubwd = backward(n, usrc, udst)
    bwd = backward(n, src, dst)
    alive = ~bad
    while True:
        alive &= ~backward_closure(n, usrc, udst, ~alive, bwd=ubwd)
        co = coreachable(n, src, dst, np.flatnonzero(marked & alive), allowed=alive, bwd=bwd)
        if np.array_equal(co, alive):
            break
        alive = co
    if not alive[initial]:
        return np.zeros(n, dtype=bool)
    if initial == 0 and _all_have_earlier_parent(src, dst, alive):
        return alive
    return reachable(n, src, dst, np.array([initial]), allowed=alive)


def _all_have_earlier_parent(src: np.ndarray, dst: np.ndarray, alive: np.ndarray) -> bool:
    """Whether every kept state but 0 has a kept predecessor with a smaller index.

    Then, by induction over the index, all kept states are reachable from state 0
    inside the kept set, and the forward search can be skipped.  Breadth-first
    numbering makes this the common case after removals.
    """
    keep = alive[src] & alive[dst] & (src < dst)
    has = np.zeros(len(alive), dtype=bool)
    has[dst[keep]] = True
    has[0] = True
    return bool(np.all(has | ~alive))
