"""Shortest paths through a set of positions, by maintained TSP solvers, and the exact yardstick.

``solve_path(matrix, end=None, solver=...)`` orders the nodes ``1..n-1`` of a
distance matrix into a path that starts at node 0 and ends anywhere
(``end=None``) or at node ``end``. A path is a tour through one more node,
the *dummy*, joined to the path's two ends at no cost: every solver here
solves tours.

Solvers (docs/routes.md has their measurements):

``fast-tsp``  the ``fast-tsp`` package: exact up to 20 nodes, then a time-bounded local search
              (symmetric matrices, weights up to 65535); the default
``elkai``     LKH-3 (Helsgaun's Lin-Kernighan-Helsgaun), through the ``elkai`` package; any matrix,
              the fallback when fast-tsp cannot take one
``ortools``   OR-Tools' routing solver, guided local search
``exact``     ``optimal_path``: a MILP (scipy's HiGHS) with subtour cuts; proven optimal or bounded

Distances are made integers for the solvers (LKH and fast-tsp want them):
garden distances already are (``Garden.distance`` rounds to mm or grid steps);
others are scaled by ``FLOAT_SCALE``. Costs reported are always the
original distances'.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

from farmbot_rosplan.errors import InputError

SOLVERS: Tuple[str, ...] = ("fast-tsp", "elkai", "ortools", "exact")
#: Chosen by measurement (docs/routes.md): optimal or best at every size measured, in a time it is given.
DEFAULT_SOLVER = "fast-tsp"
#: For the matrices the default cannot take (asymmetric, or weights above its limit).
FALLBACK_SOLVER = "elkai"
#: Non-integer distances are multiplied by this and rounded for the solvers.
FLOAT_SCALE = 1000
#: LKH runs (elkai's default is 10); each run is a full LKH descent from a new start.
ELKAI_RUNS = 10


class RouteError(InputError):
    """A route problem that cannot be solved as asked: a bad matrix, an unknown solver, no solver library."""


Matrix = Sequence[Sequence[float]]


@dataclass(frozen=True)
class PathSolution:
    """``order``: node indices from 0 to the last; ``cost`` in the matrix's units."""

    order: Tuple[int, ...]
    cost: float
    solver: str
    seconds: float


def path_cost(matrix: Matrix, order: Sequence[int]) -> float:
    return float(sum(matrix[a][b] for a, b in zip(order, order[1:])))


def _check_small(matrix: Matrix) -> None:
    n = len(matrix)
    if n < 1 or any(len(row) != n for row in matrix):
        raise RouteError(f"the distance matrix must be square and non-empty, got {n} rows of "
                         f"{sorted({len(row) for row in matrix})} columns")
    for i, row in enumerate(matrix):
        for j, d in enumerate(row):
            if not (isinstance(d, (int, float)) and math.isfinite(d) and d >= 0):
                raise RouteError(f"distance [{i}][{j}] = {d!r} is not a non-negative number")


def _array(matrix: Matrix):
    """``matrix`` as a square float array; RouteError saying what is wrong (a 1,000-visit route has a
    million distances: they are checked and converted at once, not one by one)."""
    import numpy as np

    rows = len(matrix)
    try:
        m = np.asarray(matrix)
    except ValueError:   # ragged rows
        m = None
    if m is None or m.ndim != 2 or m.shape != (rows, rows) or rows < 1:
        widths = sorted({len(row) for row in matrix}) if rows else []
        raise RouteError(f"the distance matrix must be square and non-empty, got {rows} rows of {widths} columns")
    if m.dtype.kind not in "biuf":   # text or objects: name the first bad entry
        _check_small(matrix)
        m = m.astype(float)
    m = m.astype(float, copy=False)
    bad = ~np.isfinite(m) | (m < 0)
    if bad.any():
        i, j = (int(k) for k in np.argwhere(bad)[0])
        raise RouteError(f"distance [{i}][{j}] = {matrix[i][j]!r} is not a non-negative number")
    return m


def _check(matrix: Matrix, end: Optional[int]) -> int:
    if isinstance(matrix, list) and len(matrix) <= 16:   # a small block: checked in Python, no numpy set-up
        _check_small(matrix)
        n = len(matrix)
    else:
        n = len(_array(matrix))
    if end is not None and not 0 < end < n:
        raise RouteError(f"the path's end must be a node 1..{n - 1}, not {end}")
    return n


def _symmetric(matrix: Matrix) -> bool:
    import numpy as np

    m = np.asarray(matrix)
    return bool(np.array_equal(m, m.T))


def _integers(matrix: Matrix):
    import numpy as np

    m = np.asarray(matrix, dtype=float)
    scale = 1 if np.array_equal(m, np.round(m)) else FLOAT_SCALE
    return np.rint(m * scale).astype(np.int64)


def _greedy_path(matrix, end: Optional[int]) -> List[int]:
    """Nearest neighbour from node 0 (``end`` kept for last): a feasible path, for the dummy's weight."""
    import numpy as np

    m = np.asarray(matrix)
    n = len(m)
    left = np.ones(n, dtype=bool)
    left[0] = False
    if end is not None:
        left[end] = False
    order = [0]
    for _ in range(int(left.sum())):
        row = np.where(left, m[order[-1]], np.iinfo(np.int64).max)
        nxt = int(np.argmin(row))   # the nearest, the lowest index among equals
        order.append(nxt)
        left[nxt] = False
    if end is not None:
        order.append(end)
    return order


def _with_dummy(matrix, end: Optional[int], symmetric: bool, cap: Optional[int] = None):
    """The tour matrix: the dummy (last node) is joined to node 0 and to the end (any node when
    ``end`` is None) at no cost, to everything else at a weight ``big`` above a known path's cost,
    so that a tour using such an edge where it need not costs more than one that does not.

    ``cap``: the solver's largest weight. On a symmetric matrix ``big`` may then be the largest
    edge plus one: a tour with a wrong dummy edge is still longer, by an exchange of two edges
    (every 2-opt optimum uses the right ones). If the edges themselves exceed the cap, all
    weights are scaled down to fit (the path's cost is always the original matrix's)."""
    import numpy as np

    m = np.asarray(matrix, dtype=np.int64)
    n = len(m)
    big = int(path_cost(m, _greedy_path(m, end))) + 1
    if cap is not None and big > cap and symmetric:
        longest = int(m.max()) if n else 0
        if longest + 1 > cap:
            m = np.rint(m * ((cap - 1) / longest)).astype(np.int64)
            longest = int(m.max())
        big = longest + 1
    tour = np.zeros((n + 1, n + 1), dtype=np.int64)
    tour[:n, :n] = m
    for x in range(n):
        if symmetric:
            # one weight per edge: the start's edge costs 0, the end's 0 too when fixed, others big
            # (open end: every tour then has exactly one "big" edge)
            w = 0 if x == 0 or (end is not None and x == end) else big
            tour[x][n] = tour[n][x] = w
        else:
            tour[x][n] = 0 if (end is None or x == end) else big  # x -> dummy: x ends the path
            tour[n][x] = 0 if x == 0 else big                      # dummy -> x: x starts it
    return tour


def _path_from_tour(tour: Sequence[int], dummy: int, end: Optional[int]) -> Tuple[int, ...]:
    """The path 0 .. end read off a closed tour through the dummy."""
    cycle = list(tour)
    if len(cycle) > 1 and cycle[0] == cycle[-1]:
        cycle = cycle[:-1]
    k = cycle.index(dummy)
    cycle = cycle[k + 1:] + cycle[:k]  # the dummy removed, the path in one direction or the other
    if cycle[0] != 0:
        cycle.reverse()
    if cycle[0] != 0 or (end is not None and cycle[-1] != end):
        raise RouteError(f"the solver's tour does not give a path from 0{'' if end is None else f' to {end}'}: {tour}")
    return tuple(cycle)


def _trivial(n: int, end: Optional[int]) -> Optional[Tuple[int, ...]]:
    if n == 1:
        return (0,)
    if n == 2:
        return (0, 1)
    if n == 3 and end is not None:
        return (0, 3 - end, end)
    return None


def _elkai(tour_matrix: List[List[int]], time_limit: float) -> List[int]:
    try:
        import elkai
    except ImportError:
        raise RouteError("solver elkai: the elkai package is not installed (requirements.txt)") from None
    return elkai.DistanceMatrix(tour_matrix.tolist()).solve_tsp(runs=ELKAI_RUNS)


def _fast_tsp(tour_matrix: List[List[int]], time_limit: float) -> List[int]:
    try:
        import fast_tsp
    except ImportError:
        raise RouteError("solver fast-tsp: the fast-tsp package is not installed") from None
    return list(fast_tsp.find_tour(tour_matrix, duration_seconds=time_limit, max_threads=1,
                                   stop_when_converged=True))


def _ortools(tour_matrix: List[List[int]], time_limit: float) -> List[int]:
    try:
        from ortools.constraint_solver import pywrapcp, routing_enums_pb2
    except ImportError:
        raise RouteError("solver ortools: the ortools package is not installed") from None
    n = len(tour_matrix)
    manager = pywrapcp.RoutingIndexManager(n, 1, 0)
    routing = pywrapcp.RoutingModel(manager)
    weights = tour_matrix.tolist()
    callback = routing.RegisterTransitCallback(
        lambda i, j: weights[manager.IndexToNode(i)][manager.IndexToNode(j)])
    routing.SetArcCostEvaluatorOfAllVehicles(callback)
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    params.time_limit.FromMilliseconds(max(1, int(time_limit * 1000)))
    solution = routing.SolveWithParameters(params)
    if solution is None:
        raise RouteError("solver ortools: no tour found")
    order, index = [], routing.Start(0)
    while not routing.IsEnd(index):
        order.append(manager.IndexToNode(index))
        index = solution.Value(routing.NextVar(index))
    return order


#: The package each solver needs (``unavailable``).
_PACKAGES = {"elkai": ("elkai", "elkai (requirements.txt)"), "fast-tsp": ("fast_tsp", "fast-tsp (requirements.txt)"),
             "ortools": ("ortools", "ortools (not in requirements.txt: pip install ortools==9.15.6755)"),
             "exact": ("scipy", "scipy (requirements.txt)")}


def unavailable(solver: str) -> str:
    """Why ``solver`` cannot run here ("" when it can): unknown, or its package is not installed."""
    if solver not in SOLVERS:
        return f"unknown route solver {solver!r}; expected one of {', '.join(SOLVERS)}"
    import importlib.util
    module, package = _PACKAGES[solver]
    if importlib.util.find_spec(module) is None:
        return f"solver {solver}: the package {package} is not installed"
    return ""


#: fast-tsp takes weights up to 65535 only.
_WEIGHT_CAPS = {"fast-tsp": 65535}
_TOUR_SOLVERS = {"elkai": _elkai, "fast-tsp": _fast_tsp, "ortools": _ortools}


def solve_path(matrix: Matrix, end: Optional[int] = None, solver: str = DEFAULT_SOLVER,
               time_limit: float = 1.0) -> PathSolution:
    """A short path from node 0 through every node (to ``end`` when given).

    ``time_limit`` bounds the solvers that take one (fast-tsp, ortools, exact);
    LKH runs ``ELKAI_RUNS`` runs.
    """
    if solver not in SOLVERS:
        raise RouteError(f"unknown route solver {solver!r}; expected one of {', '.join(SOLVERS)}")
    if not (isinstance(matrix, list) and len(matrix) <= 16):
        matrix = _array(matrix)     # converted once (a list of a million distances: not three times)
    n = _check(matrix, end)
    started = time.perf_counter()
    order = _trivial(n, end)
    if order is None:
        if solver == "exact":
            optimum = optimal_path(matrix, end, time_limit=time_limit)
            order = optimum.order
        else:
            symmetric = _symmetric(matrix)
            if solver == "fast-tsp" and not symmetric:
                raise RouteError("solver fast-tsp: it needs a symmetric distance matrix")
            cap = _WEIGHT_CAPS.get(solver)
            tour_matrix = _with_dummy(_integers(matrix), end, symmetric, cap)
            if cap is not None and int(tour_matrix.max()) > cap:   # asymmetric: no safe smaller weight
                raise RouteError(f"solver {solver}: weights up to {int(tour_matrix.max())} "
                                 f"exceed its largest, {cap}")
            try:
                tour = _TOUR_SOLVERS[solver](tour_matrix, time_limit)
            except RouteError:
                raise
            except Exception as err:  # a solver library's own failure: the plan must not be lost to it
                raise RouteError(f"solver {solver} failed: {type(err).__name__}: {err}") from err
            order = _path_from_tour(tour, n, end)
    if sorted(order) != list(range(n)):
        raise RouteError(f"solver {solver}: the path {order} does not visit each of the {n} nodes once")
    return PathSolution(tuple(order), path_cost(matrix, order), solver, time.perf_counter() - started)


# -- the exact yardstick ---------------------------------------------------------------


@dataclass(frozen=True)
class Optimum:
    """The shortest path's ``cost`` when ``exact``; otherwise the best path found and a ``bound``
    (``bound <= optimum <= cost``). ``method`` says how it was obtained."""

    order: Tuple[int, ...]
    cost: float
    bound: float
    exact: bool
    method: str
    seconds: float

    @property
    def gap(self) -> float:
        return 0.0 if self.cost == 0 else (self.cost - self.bound) / self.cost


def optimal_path(matrix: Matrix, end: Optional[int] = None, time_limit: float = 60.0) -> Optimum:
    """The shortest path from node 0 through all nodes (to ``end``), by a MILP with subtour cuts.

    First LKH-3's path is compared with a simple lower bound (each node's
    cheapest way in); when they meet, that is the optimum. Otherwise the
    path is a tour through a dummy node (joined to node 0, and to ``end``
    or any node); x_e in {0, 1} for each edge, degree 2 at every node, and
    ``sum x_e (e inside S) <= |S| - 1`` added for each subtour S of a
    solution until the solution is one tour: then it is optimal. When the
    time runs out first, the cost is LKH's best path and the bound the last
    MILP's (a relaxation of the full problem, so below the optimum).
    Symmetric matrices only.
    """
    import numpy as np
    from scipy.optimize import Bounds, LinearConstraint, milp
    from scipy.sparse import csr_matrix

    n = _check(matrix, end)
    started = time.perf_counter()
    trivial = _trivial(n, end)
    if trivial is not None:
        cost = path_cost(matrix, trivial)
        return Optimum(trivial, cost, cost, True, "trivial", time.perf_counter() - started)
    if not _symmetric(matrix):
        raise RouteError("optimal_path: the MILP needs a symmetric distance matrix")
    # Every node but the start is entered once, by an edge at least its shortest: when LKH's path
    # meets that bound it is optimal, with no MILP (the benchmark's grids, with their many ties).
    lkh = solve_path(matrix, end, "elkai")
    entry_bound = float(sum(min(matrix[u][v] for u in range(n) if u != v) for v in range(1, n)))
    if lkh.cost <= entry_bound:
        return Optimum(lkh.order, lkh.cost, entry_bound, True, "LKH-3 path at the entry lower bound",
                       time.perf_counter() - started)
    m = n + 1  # with the dummy
    dummy = n
    edges = [(i, j) for i in range(m) for j in range(i + 1, m)]
    cost = np.array([0.0 if j == dummy else float(matrix[i][j]) for i, j in edges])
    lower = np.zeros(len(edges))
    upper = np.ones(len(edges))
    for k, (i, j) in enumerate(edges):
        if j == dummy:
            if i == 0 or (end is not None and i == end):
                lower[k] = 1.0  # the path starts at 0 (and ends at end)
            elif end is not None:
                upper[k] = 0.0
    incidence = np.zeros((m, len(edges)))
    for k, (i, j) in enumerate(edges):
        incidence[i, k] = incidence[j, k] = 1.0
    rows: List[np.ndarray] = []
    rhs: List[float] = []
    deadline = started + time_limit
    bound = 0.0
    while True:
        constraints = [LinearConstraint(csr_matrix(incidence), 2.0, 2.0)]
        if rows:
            constraints.append(LinearConstraint(csr_matrix(np.array(rows)), -np.inf, np.array(rhs)))
        left = deadline - time.perf_counter()
        if left <= 0:
            break
        result = milp(cost, integrality=np.ones(len(edges)), bounds=Bounds(lower, upper),
                      constraints=constraints, options={"time_limit": left})
        if result.x is None:
            break
        bound = max(bound, float(getattr(result, "mip_dual_bound", None) or result.fun))
        if result.status != 0:  # the time limit: result.x is a feasible point at best
            break
        chosen = [edges[k] for k in range(len(edges)) if result.x[k] > 0.5]
        components = _components(m, chosen)
        if len(components) == 1:
            order = _path_from_tour(_cycle(m, chosen), dummy, end)
            value = path_cost(matrix, order)
            return Optimum(order, value, value, True, "MILP (HiGHS) with subtour cuts",
                           time.perf_counter() - started)
        for component in components:
            inside = set(component)
            rows.append(np.array([1.0 if i in inside and j in inside else 0.0 for i, j in edges]))
            rhs.append(len(component) - 1.0)
    best = lkh
    bound = max(bound, entry_bound)
    return Optimum(best.order, best.cost, min(bound, best.cost), best.cost <= bound,
                   f"LKH-3 best, MILP bound after {time_limit:g} s", time.perf_counter() - started)


def _components(m: int, chosen: Sequence[Tuple[int, int]]) -> List[List[int]]:
    parent = list(range(m))

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for i, j in chosen:
        parent[find(i)] = find(j)
    groups = {}
    for v in range(m):
        groups.setdefault(find(v), []).append(v)
    return list(groups.values())


def _cycle(m: int, chosen: Sequence[Tuple[int, int]]) -> List[int]:
    neighbours = {v: [] for v in range(m)}
    for i, j in chosen:
        neighbours[i].append(j)
        neighbours[j].append(i)
    cycle, previous, here = [0], None, 0
    while len(cycle) < m:
        nxt = next(v for v in neighbours[here] if v != previous)
        cycle.append(nxt)
        previous, here = here, nxt
    return cycle
