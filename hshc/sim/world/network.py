"""The radio: the connectivity graph C of Sec. 2.2 (adjacency lists, and a
:mod:`networkx` view on demand), and the occupancy maps every robot holds, relayed over
its live links.

:class:`CommGraph` builds C every control tick: one node per robot (the UAV included), an
edge between two robots whose 3-D distance is within ``comm.range`` and whose radios work.
With ``comm.packet_loss`` every link loses each tick's packet with that probability (a
seeded generator of its own, so the sensor noise does not change); a link stays up until
no packet has passed for ``comm.link_timeout`` seconds.  With ``comm.latency`` every robot
perceives the graph as it was ``latency`` seconds ago (its neighbours' messages take that
long to arrive).  The neighbour set ``N_i`` of eq. ``pit`` is the node's neighbourhood in
the perceived graph; the maps are relayed over its connected components (multi-hop).

``network.connected`` of a robot (:meth:`CommGraph.connected`):

* a ground robot or a station: it is in the component of a relay (a flying robot; with
  none in the team this condition is void) and, in a formation group of more than one
  member, it has a formation neighbour -- a member ``j`` of its group in ``N_i`` within
  ``comm.formation_range``;
* a relay (a UAV): its component holds at least one other robot.

:class:`RobotMaps` holds one occupancy layer per robot, marked from that robot's own scans
(the UAV's mapping fan, each robot's 2-D lidar; teammates' bodies are never hits) and
merged over every component of the perceived graph whose members hold different maps.
Every layer carries a content id (equal ids: equal maps), so merging and the team map
(:meth:`RobotMaps.union`, the same :class:`~hshc.control.OccupancyGrid` object while
nothing changed, with a version counter) cost nothing while no new cell is seen.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence

import numpy as np

from hshc.control import OccupancyGrid
from hshc.sim.errors import SimDependencyError

__all__ = [
    "CommGraph",
    "RobotMaps",
    "footprint_cells",
    "network_events",
    "component_count",
    "component_of",
    "NETWORK_SOURCE",
]

#: The signal source whose value :meth:`CommGraph.connected` gives.
NETWORK_SOURCE = "network.connected"

#: From this many robot pairs on, :meth:`CommGraph._links` is one numpy pass (one
#: update of 3 robots: 2.3 us by the loop, 18 us by numpy; 22 robots: 143 us, 38 us).
VECTOR_PAIRS = 40

#: Salt of the packet-loss generator's seed (independent of the sensor-noise generator).
_LOSS_SALT = 0x636F6D6D


class CommGraph:
    """The connectivity graph C, rebuilt each tick from the robots' positions.

    Parameters
    ----------
    names : sequence of str
        The robots (nodes).
    hubs : str or sequence of str
        The relays (the flying robots): a robot is connected when its component holds
        one (with no relay in the team, its formation neighbour alone connects it).
    comm : CommDecl
        ``range``, ``formation_range``, ``packet_loss``, ``link_timeout``, ``latency``.
    dt : float
        Control period (s).
    seed : int
        Seed of the packet-loss draws.
    groups : sequence of sequences of str, optional
        The formation groups: a formation neighbour is a member of the robot's own group,
        and a robot alone in its group needs none.  Default: every node that is not a
        relay, in one group.

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> c = NS(range=5.0, formation_range=1.5, packet_loss=0.0, link_timeout=0.1,
    ...        latency=0.0)
    >>> g = CommGraph(["uav", "a", "b"], "uav", c, 0.02, 0)
    >>> g.update(0.0, [(0, 0, 3), (3, 0, 0), (4.5, 0, 0)], [False] * 3)
    >>> sorted(g.neighbours("b")), g.connected("b"), g.components  # b relays through a
    (['a'], True, [['a', 'b', 'uav']])
    >>> g.update(0.02, [(0, 0, 3), (3, 0, 0), (9, 0, 0)], [False] * 3)
    >>> g.connected("a"), g.connected("b"), g.components  # a: no formation neighbour
    (False, False, [['a', 'uav'], ['b']])
    """

    def __init__(
        self,
        names: Sequence[str],
        hubs: str | Sequence[str],
        comm,
        dt: float,
        seed: int,
        groups: Sequence[Sequence[str]] | None = None,
    ):
        self.names = list(names)
        self.hubs = [hubs] if isinstance(hubs, str) else list(hubs)
        self.range2 = float(comm.range) ** 2
        self.form2 = float(comm.formation_range) ** 2
        self.loss = float(comm.packet_loss)
        self.timeout = max(int(round(float(comm.link_timeout) / dt)), 1)
        self.delay = int(round(float(comm.latency) / dt))
        self.rng = np.random.default_rng([int(seed), _LOSS_SALT])
        n = len(self.names)
        self.pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
        self._pi = np.array([i for i, _ in self.pairs], dtype=np.intp)
        self._pj = np.array([j for _, j in self.pairs], dtype=np.intp)
        #: ticks since a packet last passed on each pair (in range, radios up); a numpy
        #: pass over the pairs pays from about 40 pairs (9 robots) on, a loop below
        self._vector = len(self.pairs) >= VECTOR_PAIRS
        self._silent = np.full(len(self.pairs), self.timeout, dtype=np.int64)
        self._silent_list = [self.timeout] * len(self.pairs)
        self._queue: deque = deque()
        self.edges: tuple[tuple[int, int], ...] = ()
        self._graph = None
        self.components: list[list[str]] = [[x] for x in sorted(self.names)]
        self._pos: list = [(0.0, 0.0, 0.0)] * n
        self._index = {x: k for k, x in enumerate(self.names)}
        #: per node (by index): the indices of its neighbours, and its component's nodes
        self._adj: list[tuple[int, ...]] = [()] * n
        self._comp: list[frozenset[int]] = [frozenset({k}) for k in range(n)]
        self._nbrs: list[frozenset[int]] = [frozenset()] * n
        self._matrix: dict[tuple[str, ...], list[list[bool]]] = {}
        self._conn: dict[str, bool] = dict.fromkeys(self.names, False)
        self._hubs = frozenset(self._index[h] for h in self.hubs)
        if groups is None:
            groups = [[x for x in self.names if x not in self.hubs]]
        #: per node: the other members of its formation group (none: it needs no neighbour)
        self._mates: list[frozenset[int]] = [frozenset()] * n
        for g in groups:
            members = frozenset(self._index[x] for x in g)
            for k in members:
                self._mates[k] = members - {k}
        #: (time, edges) at every change of the perceived graph (for plots and summary)
        self.log: list[tuple[float, tuple[tuple[str, str], ...]]] = []

    def _links(self, pos: Sequence[Sequence[float]], down: Sequence[bool]) -> tuple:
        """Edges that carry a packet this tick: in range, both radios up, not lost.

        From :data:`VECTOR_PAIRS` pairs on one numpy pass over all pairs, whose
        packet-loss draws are made for the pairs in range, in pair order (the same numbers
        as the loop's one draw per such pair).
        """
        if not self._vector:
            return self._links_loop(pos, down)
        xyz = np.asarray(pos, dtype=float).reshape(-1, 3)
        up = ~np.asarray(down, dtype=bool)
        i, j = self._pi, self._pj
        a, b = xyz[i], xyz[j]
        d2 = (a[:, 0] - b[:, 0]) ** 2 + (a[:, 1] - b[:, 1]) ** 2 + (a[:, 2] - b[:, 2]) ** 2
        near = up[i] & up[j] & (d2 <= self.range2)
        silent = self._silent
        if self.loss > 0.0:
            k = np.flatnonzero(near)
            lost = np.zeros(len(near), dtype=bool)
            lost[k] = self.rng.random(len(k)) < self.loss
            silent[near & lost] += 1
            silent[near & ~lost] = 0
        else:
            silent[near] = 0
        silent[~near] = self.timeout  # out of range or a dead radio: down at once
        pairs = self.pairs
        return tuple(pairs[k] for k in np.flatnonzero(silent < self.timeout).tolist())

    def _links_loop(self, pos: Sequence[Sequence[float]], down: Sequence[bool]) -> tuple:
        out = []
        loss, r2, silent = self.loss, self.range2, self._silent_list
        for k, (i, j) in enumerate(self.pairs):
            a, b = pos[i], pos[j]
            near = (
                not down[i]
                and not down[j]
                and (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2 <= r2
            )
            if near and not (loss > 0.0 and float(self.rng.random()) < loss):
                silent[k] = 0
            elif near:
                silent[k] += 1
            else:
                silent[k] = self.timeout  # out of range or a dead radio: down at once
            if silent[k] < self.timeout:
                out.append((i, j))
        return tuple(out)

    def update(self, t: float, pos: Sequence[Sequence[float]], down: Sequence[bool]) -> None:
        """Build this tick's graph; with a latency, perceive the one of ``latency`` earlier.

        Parameters
        ----------
        t : float
            Simulated time (s), logged with every change of the perceived graph.
        pos : sequence of (x, y, z)
            Robot positions in node order.
        down : sequence of bool
            Robots whose radio is down (a dead radio, a partition, a dropped packet of a
            fault): they have no links this tick.
        """
        self._queue.append((self._links(pos, down), list(pos)))
        if len(self._queue) <= self.delay:
            return  # nothing has arrived yet
        edges, seen = self._queue.popleft()
        self._pos = seen
        self._conn = {}  # the formation neighbours depend on the positions
        if edges == self.edges and self.log:
            return
        self.edges = edges
        names = self.names
        self._graph = None
        adj: list[list[int]] = [[] for _ in names]
        for i, j in edges:
            adj[i].append(j)
            adj[j].append(i)
        self._adj = [tuple(a) for a in adj]
        self._nbrs = [frozenset(a) for a in adj]
        comps = _components(self._adj)
        self.components = sorted(sorted(names[k] for k in c) for c in comps)
        for c in comps:
            for k in c:
                self._comp[k] = c
        self._matrix = {}
        self.log.append((round(t, 6), tuple((names[i], names[j]) for i, j in edges)))

    @property
    def graph(self):
        """The perceived graph as a :class:`networkx.Graph` (built on demand, cached while
        the graph is unchanged; the simulation itself never needs it)."""
        if self._graph is None:
            try:
                import networkx as nx
            except ImportError as e:  # pragma: no cover - depends on the environment
                raise SimDependencyError(
                    "CommGraph.graph needs networkx, which is not installed: "
                    "pip install 'hshc[sim]'"
                ) from e
            names = self.names
            g = nx.Graph()
            g.add_nodes_from(names)
            g.add_edges_from((names[i], names[j]) for i, j in self.edges)
            self._graph = g
        return self._graph

    def neighbours(self, name: str) -> set[str]:
        """``N_i``: the robots ``name`` receives information from.

        Parameters
        ----------
        name : str
            A robot (node).
        """
        names = self.names
        return {names[k] for k in self._adj[self._index[name]]}

    def component(self, name: str) -> list[str]:
        """The robots ``name`` reaches, multi-hop (itself included), sorted.

        Parameters
        ----------
        name : str
            A robot (node).
        """
        return sorted(self.names[k] for k in self._comp[self._index[name]])

    def connected(self, name: str) -> bool:
        """``network.connected`` of ``name`` (module docstring).

        Parameters
        ----------
        name : str
            A robot (node).
        """
        hit = self._conn.get(name)
        if hit is None:
            hit = self._connected(self._index[name])
            self._conn[name] = hit
        return hit

    def _connected(self, i: int) -> bool:
        comp, hubs = self._comp[i], self._hubs
        if i in hubs:
            return len(comp) > 1
        if hubs and not comp & hubs:
            return False
        mates = self._mates[i]
        if not mates:
            return True  # alone in its group: no formation neighbour needed
        pos, f2 = self._pos, self.form2
        me = pos[i]
        for j in self._adj[i]:
            if j in mates:
                q = pos[j]
                if (me[0] - q[0]) ** 2 + (me[1] - q[1]) ** 2 <= f2:
                    return True
        return False

    def adjacency(self, names: Sequence[str]) -> list[list[bool]]:
        """Whether ``names[i]`` receives from ``names[j]`` (``j`` in ``N_i``); the same
        lists while the graph is unchanged (read only).

        Parameters
        ----------
        names : sequence of str
            The robots, in the order of the rows and of the columns.
        """
        key = tuple(names)
        hit = self._matrix.get(key)
        if hit is None:
            idx, nbrs = self._index, self._nbrs
            ks = [idx[x] for x in names]
            hit = [[a != b and b in nbrs[a] for b in ks] for a in ks]
            self._matrix[key] = hit
        return hit


class RobotMaps:
    """One occupancy layer per robot, marked from its own scans, merged over live links.

    Parameters
    ----------
    names : sequence of str
        The robots.
    template : OccupancyGrid
        An empty grid: geometry of every layer.

    Examples
    --------
    >>> g = OccupancyGrid.empty((0.0, 0.0, 2.0, 2.0), 0.5)
    >>> m = RobotMaps(["uav", "a", "b"], g)
    >>> m.mark("uav", np.array([[0.2, 0.2]]))
    >>> m.relay([["a", "uav"], ["b"]])
    >>> int(m.layer("a").sum()), int(m.layer("b").sum())
    (1, 0)
    >>> v0 = m.union(["a", "b"]); v1 = m.union(["a", "b"]); v0 is v1
    True
    """

    def __init__(self, names: Sequence[str], template: OccupancyGrid):
        self.template = template
        self._occ = {n: np.zeros(template.shape, bool) for n in names}
        self._ids = dict.fromkeys(names, 0)
        self._next = 1
        self._cache: dict[tuple[str, ...], tuple[tuple[int, ...], OccupancyGrid]] = {}
        #: number of times a robot set's union map changed (compare to replan)
        self.version = 0

    def _fresh(self) -> int:
        self._next += 1
        return self._next - 1

    def layer(self, name: str) -> np.ndarray:
        """The occupied cells ``name`` holds (read only).

        Parameters
        ----------
        name : str
            The robot.
        """
        return self._occ[name]

    def mark(self, name: str, points: np.ndarray) -> None:
        """Mark the cells that ``name``'s own scan hit as occupied.

        Parameters
        ----------
        name : str
            The robot that scanned.
        points : numpy.ndarray, shape (K, 2)
            World points of the hits (outside the grid: ignored).
        """
        if not len(points):
            return
        g = self.template
        cells = g.world_to_cell(points)
        cells = cells[g.in_bounds(cells)]
        occ = self._occ[name]
        ix, iy = cells[:, 0], cells[:, 1]
        if len(cells) and not occ[ix, iy].all():
            occ[ix, iy] = True
            self._ids[name] = self._fresh()

    def relay(self, components: Sequence[Sequence[str]]) -> None:
        """Every robot of a component gets the union of the component's maps.

        Parameters
        ----------
        components : sequence of sequence of str
            The connected components of the graph the robots perceive
            (:attr:`CommGraph.components`): a map passes only over live links.
        """
        ids = self._ids
        for comp in components:
            if len(comp) < 2 or len({ids[n] for n in comp}) == 1:
                continue
            merged = np.logical_or.reduce([self._occ[n] for n in comp])
            new = self._fresh()
            for n in comp:
                self._occ[n][...] = merged
                ids[n] = new

    def union(self, names: Sequence[str]) -> OccupancyGrid:
        """The map of what the robots ``names`` hold together.

        Parameters
        ----------
        names : sequence of str
            The robots (e.g. the UGVs, whose planner reads it).

        Returns
        -------
        OccupancyGrid
            The same object while no robot of ``names`` has seen a new cell (compare it
            with ``is``); ``version`` counts the changes.
        """
        key = tuple(names)
        ids = tuple(self._ids[n] for n in key)
        hit = self._cache.get(key)
        if hit is not None and hit[0] == ids:
            return hit[1]
        occ = np.logical_or.reduce([self._occ[n] for n in key])
        grid = OccupancyGrid(self.template.origin, self.template.resolution, occ, occ.copy())
        self._cache[key] = (ids, grid)
        self.version += 1
        return grid


def footprint_cells(
    grid: OccupancyGrid, cubes: np.ndarray, sizes: np.ndarray, samples: int = 40
) -> np.ndarray:
    """Cells (K, 2) of ``grid`` that the cubes' ground footprints cover.

    Parameters
    ----------
    grid : OccupancyGrid
        The map geometry.
    cubes : numpy.ndarray, shape (C, 3)
        ``(x, y, yaw)`` of each cube.
    sizes : numpy.ndarray, shape (C,)
        Edge lengths.
    samples : int
        Points per edge sampled inside each footprint (a cell counts when one falls in it).

    Examples
    --------
    >>> g = OccupancyGrid.empty((0.0, 0.0, 2.0, 2.0), 0.1)
    >>> len(footprint_cells(g, np.array([[1.0, 1.0, 0.0]]), np.array([0.6])))
    36
    """
    out = []
    u = (np.arange(samples) + 0.5) / samples - 0.5
    a, b = (x.ravel() for x in np.meshgrid(u, u))
    for (x, y, yaw), s in zip(cubes, sizes, strict=True):
        c, sn = math.cos(yaw), math.sin(yaw)
        pts = np.column_stack([x + s * (c * a - sn * b), y + s * (sn * a + c * b)])
        out.append(grid.world_to_cell(pts))
    if not out:
        return np.empty((0, 2), int)
    cells = np.unique(np.vstack(out), axis=0)
    return cells[grid.in_bounds(cells)]


def _components(adj: Sequence[Sequence[int]]) -> list[frozenset[int]]:
    """Connected components of the graph of adjacency lists ``adj`` (breadth first)."""
    seen = [False] * len(adj)
    out = []
    for s in range(len(adj)):
        if seen[s]:
            continue
        seen[s] = True
        comp, todo = [s], [s]
        while todo:
            for j in adj[todo.pop()]:
                if not seen[j]:
                    seen[j] = True
                    comp.append(j)
                    todo.append(j)
        out.append(frozenset(comp))
    return out


def _adjacency(nodes: Sequence[str], edges: Sequence[tuple[str, str]]) -> list[list[int]]:
    idx = {x: k for k, x in enumerate(nodes)}
    adj: list[list[int]] = [[] for _ in nodes]
    for a, b in edges:
        adj[idx[a]].append(idx[b])
        adj[idx[b]].append(idx[a])
    return adj


def component_count(nodes: Sequence[str], edges: Sequence[tuple[str, str]]) -> int:
    """Number of connected components of the graph ``(nodes, edges)``.

    Parameters
    ----------
    nodes : sequence of str
        Every node (an isolated robot is a component).
    edges : sequence of (str, str)
        The links, as in :attr:`CommGraph.log`.

    Examples
    --------
    >>> component_count(["uav", "a", "b"], [("a", "b")])
    2
    """
    return len(_components(_adjacency(nodes, edges)))


def component_of(nodes: Sequence[str], edges: Sequence[tuple[str, str]], node: str) -> set[str]:
    """The nodes that ``node`` reaches in the graph ``(nodes, edges)`` (itself included).

    Parameters
    ----------
    nodes : sequence of str
        Every node.
    edges : sequence of (str, str)
        The links, as in :attr:`CommGraph.log`.
    node : str
        Where to start.

    Examples
    --------
    >>> sorted(component_of(["uav", "a", "b"], [("a", "uav")], "uav"))
    ['a', 'uav']
    """
    nodes = list(nodes)
    k = nodes.index(node)
    for c in _components(_adjacency(nodes, edges)):
        if k in c:
            return {nodes[m] for m in c}
    raise KeyError(node)  # pragma: no cover - nodes.index raised already


def network_events(hybrid) -> set[str]:
    """Local events of a hybrid model whose guard reads the ``network.connected`` signal
    (the events that connectivity changes raise).

    Parameters
    ----------
    hybrid : HybridAutomatonModel
        A robot's hybrid model (guards, variables and signals with their sources).
    """
    names = {v.name for v in (*hybrid.variables, *hybrid.signals) if v.source == NETWORK_SOURCE}
    return {e for (_m, e), g in hybrid.guards.items() if names & set(g.names)}
