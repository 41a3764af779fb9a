"""Vectorized fixpoints over transition arrays: reachability, co-reachability, supcon.

Every function works on plain index arrays (``src``, ``dst``) so that the same code
serves explicit automata and the implicit products of :mod:`hshc.des.product`.  Each
loop iterates over BFS frontiers, never over single states.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "csr",
    "reachable",
    "coreachable",
    "backward_closure",
    "supcon_fixpoint",
]


def csr(keys: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Group edge ids by ``keys``: returns ``(indptr, order)`` with ``order`` stable."""
    order = np.argsort(keys, kind="stable")
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(keys, minlength=n), out=indptr[1:])
    return indptr, order


def _gather(indptr: np.ndarray, order: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Edge ids of all rows in ``rows`` (concatenated CSR ranges)."""
    starts = indptr[rows]
    lens = indptr[rows + 1] - starts
    total = int(lens.sum())
    if total == 0:
        return np.empty(0, dtype=np.int64)
    offs = np.repeat(starts - np.cumsum(lens) + lens, lens)
    return order[offs + np.arange(total)]


def _bfs(
    seeds: np.ndarray,
    n: int,
    indptr: np.ndarray,
    order: np.ndarray,
    step_to: np.ndarray,
    allowed: np.ndarray | None,
) -> np.ndarray:
    """Generic BFS: from ``seeds`` follow edges grouped by ``indptr/order`` to ``step_to``."""
    seen = np.zeros(n, dtype=bool)
    frontier = np.asarray(seeds, dtype=np.int64)
    if allowed is not None:
        frontier = frontier[allowed[frontier]]
    seen[frontier] = True
    while len(frontier):
        nxt = step_to[_gather(indptr, order, frontier)]
        nxt = nxt[~seen[nxt]]
        if allowed is not None:
            nxt = nxt[allowed[nxt]]
        frontier = np.unique(nxt)
        seen[frontier] = True
    return seen


def reachable(
    n: int, src: np.ndarray, dst: np.ndarray, seeds: np.ndarray,
    allowed: np.ndarray | None = None, fwd: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """States reachable from ``seeds`` through states in ``allowed`` (all by default)."""
    indptr, order = fwd if fwd is not None else csr(src, n)
    return _bfs(seeds, n, indptr, order, dst, allowed)


def coreachable(
    n: int, src: np.ndarray, dst: np.ndarray, targets: np.ndarray,
    allowed: np.ndarray | None = None, bwd: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """States from which ``targets`` can be reached through states in ``allowed``."""
    indptr, order = bwd if bwd is not None else csr(dst, n)
    return _bfs(targets, n, indptr, order, src, allowed)


def backward_closure(
    n: int, src: np.ndarray, dst: np.ndarray, dead: np.ndarray,
    bwd: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """All states that reach a ``dead`` state along the given (uncontrollable) edges."""
    indptr, order = bwd if bwd is not None else csr(dst, n)
    return _bfs(np.flatnonzero(dead), n, indptr, order, src, None)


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
    ubwd = csr(dst[u], n)
    usrc, udst = src[u], dst[u]
    bwd = csr(dst, n)
    alive = ~bad
    while True:
        alive &= ~backward_closure(n, usrc, udst, ~alive, bwd=ubwd)
        co = coreachable(n, src, dst, np.flatnonzero(marked & alive), allowed=alive, bwd=bwd)
        if np.array_equal(co, alive):
            break
        alive = co
    if not alive[initial]:
        return np.zeros(n, dtype=bool)
    return reachable(n, src, dst, np.array([initial]), allowed=alive)
