"""A* over an 8-connected cost grid, for the global plan of every reset.

The cost model is scikit-image's `MCP_Geometric`, which the global planner used before: a move
between neighbouring cells costs the mean of their two costs times the move's length (1 or √2
cells), and a cell of infinite cost is never entered. Where that searched outward from the start
until it settled the goal (Dijkstra, a disc of radius the path's cost), A* with the octile
distance as heuristic settles mostly the cells near the path. The heuristic never overestimates
(every cell costs at least `min_cost`) and is consistent, so the path found is a cheapest one;
where several are equally cheap it may pick another than Dijkstra did.

Ties are broken by a fixed rule (lower f, then higher g, then lower cell index), and the kernel
uses + - * / and comparisons only (numba without fastmath: no fused multiply-adds), so the path
is the same on every CPU.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_SQRT2 = math.sqrt(2.0)


@numba.njit(cache=True)
def _push(heap_f, heap_g, heap_n, size, f, g, n):
    i = size
    heap_f[i], heap_g[i], heap_n[i] = f, g, n
    while i > 0:
        p = (i - 1) // 2
        if _before(heap_f[i], heap_g[i], heap_n[i], heap_f[p], heap_g[p], heap_n[p]):
            _swap(heap_f, heap_g, heap_n, i, p)
            i = p
        else:
            break
    return size + 1


@numba.njit(cache=True)
def _pop(heap_f, heap_g, heap_n, size):
    """Removes the first entry (moved to index `size - 1`); returns the new size."""
    size -= 1
    _swap(heap_f, heap_g, heap_n, 0, size)
    i = 0
    while True:
        left, right, best = 2 * i + 1, 2 * i + 2, i
        if left < size and _before(
            heap_f[left], heap_g[left], heap_n[left], heap_f[best], heap_g[best], heap_n[best]
        ):
            best = left
        if right < size and _before(
            heap_f[right], heap_g[right], heap_n[right], heap_f[best], heap_g[best], heap_n[best]
        ):
            best = right
        if best == i:
            return size
        _swap(heap_f, heap_g, heap_n, i, best)
        i = best


@numba.njit(cache=True)
def _before(f1, g1, n1, f2, g2, n2):
    if f1 != f2:
        return f1 < f2
    if g1 != g2:
        return g1 > g2  # deeper first among equal f: fewer cells settled on open floors
    return n1 < n2


@numba.njit(cache=True)
def _swap(heap_f, heap_g, heap_n, i, j):
    heap_f[i], heap_f[j] = heap_f[j], heap_f[i]
    heap_g[i], heap_g[j] = heap_g[j], heap_g[i]
    heap_n[i], heap_n[j] = heap_n[j], heap_n[i]


@numba.njit(cache=True)
def _octile(r, c, gr, gc, min_cost):
    dr = abs(r - gr)
    dc = abs(c - gc)
    lo = min(dr, dc)
    hi = max(dr, dc)
    return min_cost * ((hi - lo) + _SQRT2 * lo)


@numba.njit(cache=True)
def _astar(cost, sr, sc, gr, gc, min_cost):
    rows, cols = cost.shape
    n_cells = rows * cols
    g_best = np.full(n_cells, np.inf)
    parent = np.full(n_cells, -1, dtype=np.int64)
    closed = np.zeros(n_cells, dtype=np.bool_)
    # Each cell enters the heap at most once per improvement, at most 8 times in all.
    capacity = 8 * n_cells + 1
    heap_f = np.empty(capacity)
    heap_g = np.empty(capacity)
    heap_n = np.empty(capacity, dtype=np.int64)
    start, goal = sr * cols + sc, gr * cols + gc
    g_best[start] = 0.0
    size = _push(heap_f, heap_g, heap_n, 0, _octile(sr, sc, gr, gc, min_cost), 0.0, start)
    drs = (-1, -1, -1, 0, 0, 1, 1, 1)
    dcs = (-1, 0, 1, -1, 1, -1, 0, 1)
    while size > 0:
        size = _pop(heap_f, heap_g, heap_n, size)
        node, g = heap_n[size], heap_g[size]
        if closed[node]:
            continue
        closed[node] = True
        if node == goal:
            break
        r, c = node // cols, node % cols
        here = cost[r, c]
        for k in range(8):
            nr, nc = r + drs[k], c + dcs[k]
            if nr < 0 or nr >= rows or nc < 0 or nc >= cols:
                continue
            there = cost[nr, nc]
            if there == np.inf:
                continue
            nb = nr * cols + nc
            if closed[nb]:
                continue
            step = 0.5 * (here + there)
            if drs[k] != 0 and dcs[k] != 0:
                step = step * _SQRT2
            ng = g + step
            if ng < g_best[nb]:
                g_best[nb] = ng
                parent[nb] = node
                size = _push(
                    heap_f, heap_g, heap_n, size, ng + _octile(nr, nc, gr, gc, min_cost), ng, nb
                )
    if not closed[goal]:
        return np.empty((0, 2), dtype=np.int64)
    length = 1
    node = goal
    while node != start:
        node = parent[node]
        length += 1
    cells = np.empty((length, 2), dtype=np.int64)
    node = goal
    for i in range(length - 1, -1, -1):
        cells[i, 0], cells[i, 1] = node // cols, node % cols
        node = parent[node]
    return cells


def cheapest_path(
    cost: np.ndarray, start: tuple[int, int], goal: tuple[int, int], min_cost: float
) -> np.ndarray:
    """(K, 2) grid cells (row, col) of a cheapest 8-connected path from `start` to `goal`, both
    included; empty if the goal cannot be reached.

    `cost` is a C-contiguous float64 grid, ``inf`` where impassable; `min_cost` > 0 must not
    exceed any finite cell's cost (the heuristic's scale; a larger one could miss the cheapest
    path)."""
    if not (cost.dtype == np.float64 and cost.flags.c_contiguous and min_cost > 0.0):
        raise ValueError("cost must be a C-contiguous float64 grid and min_cost positive")
    if not (np.isfinite(cost[start]) and np.isfinite(cost[goal])):
        return np.empty((0, 2), dtype=np.int64)
    return _astar(cost, int(start[0]), int(start[1]), int(goal[0]), int(goal[1]), float(min_cost))
