"""Slow, obvious reference implementations for the tests.

Written independently of ``parking`` (and deliberately not importing it): a heapq
Dijkstra on 4/8-connected grids, the same grids as a scipy sparse graph
(:func:`grid_graph`, for scipy's Dijkstra), and a plain-loop Gauss-Seidel path
smoother.
"""

import heapq
import math

SQRT2 = math.sqrt(2.0)
STRAIGHT = [(-1, 0), (1, 0), (0, -1), (0, 1)]
DIAGONAL = [(-1, -1), (-1, 1), (1, -1), (1, 1)]


def is_free(grid, r, c):
    """Inside the grid and not blocked (grid: nested sequences or 2-D array)."""
    return 0 <= r < len(grid) and 0 <= c < len(grid[0]) and not grid[r][c]


def moves(grid, r, c, connectivity, D=1.0):
    """Legal (cell, step cost) pairs from free cell (r, c).

    Diagonal steps need both orthogonally adjacent cells free (no corner cutting).
    """
    out = []
    for dr, dc in STRAIGHT:
        if is_free(grid, r + dr, c + dc):
            out.append(((r + dr, c + dc), D))
    if connectivity == 8:
        for dr, dc in DIAGONAL:
            if (
                is_free(grid, r + dr, c + dc)
                and is_free(grid, r + dr, c)
                and is_free(grid, r, c + dc)
            ):
                out.append(((r + dr, c + dc), SQRT2 * D))
    return out


def dijkstra(grid, start, goal, connectivity, D=1.0, slack=1e-9):
    """Optimal cost from start to goal and an upper bound on A* expansions.

    Returns (cost, expanded). cost is inf when the goal is unreachable.
    expanded counts every node settled with distance <= cost + slack (all of
    them when unreachable): Dijkstra with the least favourable tie-breaking.
    Any A* with a consistent heuristic expands only nodes with g + h <= cost,
    hence g <= cost, so it can never expand more than this.
    """
    start = tuple(start)
    goal = tuple(goal)
    dist = {start: 0.0}
    done = set()
    heap = [(0.0, start)]
    best = math.inf
    while heap:
        d, node = heapq.heappop(heap)
        if node in done:
            continue
        if d > best + slack:
            break
        done.add(node)
        if node == goal:
            best = d
        for nb, step in moves(grid, node[0], node[1], connectivity, D):
            nd = d + step
            if nb not in done and nd < dist.get(nb, math.inf):
                dist[nb] = nd
                heapq.heappush(heap, (nd, nb))
    return best, len(done)


def distances(grid, start, connectivity, D=1.0):
    """Optimal cost from start to every reachable cell ({cell: cost}): one plain Dijkstra for many goals."""
    start = tuple(start)
    dist = {start: 0.0}
    done = set()
    heap = [(0.0, start)]
    while heap:
        d, node = heapq.heappop(heap)
        if node in done:
            continue
        done.add(node)
        for nb, step in moves(grid, node[0], node[1], connectivity, D):
            nd = d + step
            if nb not in done and nd < dist.get(nb, math.inf):
                dist[nb] = nd
                heapq.heappush(heap, (nd, nb))
    return dist


def smooth_gs(path, weight_data, weight_smooth, tolerance=1e-6, max_iterations=10_000):
    """Plain-loop Gauss-Seidel smoother (Eqs. 6-7, endpoints fixed).

    Both updates use the same newpath[i]; newpath[i - 1] is already updated.
    Returns (new path as a list of [row, col] floats, sweeps done).
    """
    raw = [[float(x) for x in p] for p in path]
    new = [list(p) for p in raw]
    sweeps = 0
    while sweeps < max_iterations:
        sweeps += 1
        change = 0.0
        for i in range(1, len(new) - 1):
            for j in range(2):
                old = new[i][j]
                update1 = weight_data * (raw[i][j] - old)
                update2 = weight_smooth * (new[i - 1][j] + new[i + 1][j] - 2.0 * old)
                new[i][j] = old + update1 + update2
                change += abs(new[i][j] - old)
        if change < tolerance:
            break
    return new, sweeps


def grid_graph(free, connectivity=8):
    """Sparse graph of free cells; 8: no corner cutting, costs 1 and sqrt(2); 4: unit steps."""
    import numpy as np
    from scipy.sparse import coo_matrix

    h, w = free.shape
    index = -np.ones(free.shape, int)
    index[free] = np.arange(free.sum())
    rows, cols, costs = [], [], []
    moves = [(0, 1), (1, 0), (1, 1), (1, -1)] if connectivity == 8 else [(0, 1), (1, 0)]
    for dr, dc in moves:
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        ok = free[r0:r1, c0:c1] & free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        if dr and dc:
            ok &= free[r0 + dr:r1 + dr, c0:c1] & free[r0:r1, c0 + dc:c1 + dc]
        ia = index[r0:r1, c0:c1][ok]
        ib = index[r0 + dr:r1 + dr, c0 + dc:c1 + dc][ok]
        rows += [ia, ib]
        cols += [ib, ia]
        costs += [np.full(len(ia), np.hypot(dr, dc))] * 2
    n = int(free.sum())
    graph = coo_matrix((np.concatenate(costs), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    return graph.tocsr(), index
