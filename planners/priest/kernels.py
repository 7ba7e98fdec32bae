"""numba kernels of the PRIEST inner loop: obstacle corrections, pair culling, clearance, the
projection's polar step and the path-distance cost.

They live in one module on purpose: numba's on-disk cache (``cache=True``) is invalidated by
changes to a kernel's own source file only, so a kernel calling one from another module could
keep running a stale compiled copy of it. All kernels are compiled without fastmath and without
parallelism: the same inputs give the same bits, run to run. They walk a batch one sample at a
time, so a sample's result never depends on the rest of the batch.

The trailing parameters of the obstacle kernels are ``ObstacleField.kernel_args``:
``gox, goy`` (flat grid of nearest static points), ``extent, inv_res, size`` (grid geometry,
``size`` 0 without static points), ``static_axis``, ``dyn_x, dyn_y`` (M, T) pedestrian tracks,
``box`` (4, M, W) their [x min, x max, y min, y max] per window, ``dynamic_axis`` and ``window``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

EPS = 1e-9  # floor on an offset length before dividing by it

# A point whose squared distance from an ellipse centre is at least axis² times this is surely
# outside (the rounded sqrt is >= axis), where sqrt, division and max(.., 0) would give exactly
# 0: the kernels skip them. The test only saves work; every other point goes through the full
# formula, so the result is unchanged to the bit.
_OUTSIDE = (1.0 + 1e-9) * (1.0 + 1e-9)  # not **: CPython's ** calls libm pow


@numba.njit(cache=True)
def _push(dx, dy, axis, outside2):
    """max(a / |offset|, 1) - 1 for offset (dx, dy): the polar-form move is offset times this."""
    d2 = dx * dx + dy * dy
    if d2 >= outside2:
        return 0.0
    f = axis / max(math.sqrt(d2), EPS) - 1.0
    if f < 0.0:
        f = 0.0
    return f


@numba.njit(cache=True)
def _cell(x, y, extent, inv_res, size):
    """Flat grid cell of (x, y) as in ``StaticGrid.lookup`` (clipped to the border; a NaN
    position falls into cell 0 instead of failing an index check)."""
    top = size - 1
    fx = (x + extent) * inv_res
    fy = (y + extent) * inv_res
    if fx > top:
        fx = top
    if not fx >= 0.0:
        fx = 0.0
    if fy > top:
        fy = top
    if not fy >= 0.0:
        fy = 0.0
    return int(fy) * size + int(fx)


@numba.njit(cache=True)
def _search_pairs(sx, sy, hit, n, reach, box, window):
    """hit[n] (M, W) for one sample (sx, sy of length T): can pedestrian m come closer than
    ``reach`` in both coordinates during window w? Strict comparisons of the window boxes."""
    T = sx.shape[0]
    M, W = hit.shape[1], hit.shape[2]
    for w in range(W):
        t0 = w * window
        t1 = min(t0 + window, T)
        x0 = x1 = sx[t0]
        y0 = y1 = sy[t0]
        for t in range(t0 + 1, t1):
            x0 = min(x0, sx[t])
            x1 = max(x1, sx[t])
            y0 = min(y0, sy[t])
            y1 = max(y1, sy[t])
        for m in range(M):  # & rather than `and`: no branches to mispredict
            hit[n, m, w] = (
                (x0 < box[1, m, w] + reach)
                & (x1 > box[0, m, w] - reach)
                & (y0 < box[3, m, w] + reach)
                & (y1 > box[2, m, w] - reach)
            )


@numba.njit(cache=True)
def sample_corrections(
    sx, sy, cx, cy, near, hit, n, search, reach,
    gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis, window,
):  # fmt: skip
    """Polar-form obstacle move (cx, cy) for one sample's positions (sx, sy), each (T,); ``near``
    is scratch space for M indices.

    ``hit[n]`` (M, W) are the sample's candidate pedestrian windows; with ``search`` they are
    first found again with ``reach``. The static push comes first, and the pedestrian moves of
    a point are summed in pedestrian order and then added, as the numpy version (np.bincount)
    did, so the result is the same to the bit."""
    T = sx.shape[0]
    M = dyn_x.shape[0]
    static2 = static_axis * static_axis * _OUTSIDE
    for t in range(T):
        cx[t] = 0.0
        cy[t] = 0.0
        if size > 0:
            k = _cell(sx[t], sy[t], extent, inv_res, size)
            dx = sx[t] - gox[k]
            dy = sy[t] - goy[k]
            f = _push(dx, dy, static_axis, static2)
            cx[t] = 0.0 + dx * f
            cy[t] = 0.0 + dy * f
    if M == 0:
        return
    if search:
        _search_pairs(sx, sy, hit, n, reach, box, window)
    dynamic2 = dynamic_axis * dynamic_axis * _OUTSIDE
    for w in range(hit.shape[2]):
        count = 0
        for m in range(M):
            if hit[n, m, w]:
                near[count] = m
                count += 1
        if count == 0:
            continue
        for t in range(w * window, min((w + 1) * window, T)):
            ax = 0.0
            ay = 0.0
            for i in range(count):  # the moves of a point add up in pedestrian order
                m = near[i]
                dx = sx[t] - dyn_x[m, t]
                dy = sy[t] - dyn_y[m, t]
                f = _push(dx, dy, dynamic_axis, dynamic2)
                ax += dx * f
                ay += dy * f
            cx[t] += ax
            cy[t] += ay


@numba.njit(cache=True)
def corrections(
    px, py, cx, cy, hit, search, reach,
    gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis, window,
):  # fmt: skip
    """``sample_corrections`` for every row of px, py (N, T), into cx, cy (N, T)."""
    N, T = px.shape
    sx = np.empty(T)
    sy = np.empty(T)
    ox = np.empty(T)
    oy = np.empty(T)
    near = np.empty(dyn_x.shape[0], dtype=np.intp)
    for n in range(N):
        sx[:] = px[n]
        sy[:] = py[n]
        sample_corrections(
            sx, sy, ox, oy, near, hit, n, search, reach,
            gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis,
            window,
        )  # fmt: skip
        cx[n] = ox
        cy[n] = oy


@numba.njit(cache=True)
def search_pairs(px, py, hit, reach, box, window):
    """Candidate pedestrian windows hit (N, M, W) of every row of px, py (N, T)."""
    T = px.shape[1]
    sx = np.empty(T)
    sy = np.empty(T)
    for n in range(px.shape[0]):
        sx[:] = px[n]
        sy[:] = py[n]
        _search_pairs(sx, sy, hit, n, reach, box, window)


@numba.njit(cache=True)
def clearance(
    px, py, out, hit, cap,
    gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis, window,
):  # fmt: skip
    """Signed distance to the nearest ellipse boundary, clipped to ``cap`` (for
    ``ObstacleField.clearance``); ``hit`` (N, M, W) is scratch space for the candidates."""
    N, T = px.shape
    M = dyn_x.shape[0]
    W = box.shape[2]
    sx = np.empty(T)
    sy = np.empty(T)
    static2 = (static_axis + cap) ** 2 * _OUTSIDE  # beyond: the distance is surely >= cap
    dynamic2 = (dynamic_axis + cap) ** 2 * _OUTSIDE
    for n in range(N):
        for t in range(T):
            sx[t] = px[n, t]
            sy[t] = py[n, t]
            out[n, t] = cap
            if size > 0:
                k = _cell(sx[t], sy[t], extent, inv_res, size)
                dx = sx[t] - gox[k]
                dy = sy[t] - goy[k]
                d2 = dx * dx + dy * dy
                if d2 < static2:
                    out[n, t] = min(out[n, t], math.sqrt(d2) - static_axis)
        if M == 0:
            continue
        _search_pairs(sx, sy, hit, n, dynamic_axis + cap, box, window)
        for w in range(W):
            for m in range(M):
                if not hit[n, m, w]:
                    continue
                for t in range(w * window, min((w + 1) * window, T)):
                    dx = sx[t] - dyn_x[m, t]
                    dy = sy[t] - dyn_y[m, t]
                    d2 = dx * dx + dy * dy
                    if d2 < dynamic2:
                        out[n, t] = min(out[n, t], math.sqrt(d2) - dynamic_axis)


# Below this share of limit², |v| < limit for sure: the scale is exactly 1 and is not computed.
_INSIDE = 1.0 - 1e-9


@numba.njit(cache=True)
def _clip(vx, vy, limit, inside2):
    """Polar update for a norm bound: α = atan2(vy, vx), d = min(|v|, limit), i.e. the factor
    that scales v down to the limit."""
    v2 = vx * vx + vy * vy
    if v2 < inside2:
        return 1.0
    return limit / max(math.sqrt(v2), limit)


@numba.njit(cache=True)
def polar_step(
    traj, u, E, W, res, shift, update, hit, search, reach, v_max, a_max,
    gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis, window,
):  # fmt: skip
    """Steps (2) and (3) of one projection iteration for a batch, one sample at a time.

    ``traj`` and ``u`` are (2N, 3T) with rows [x pos, vel, acc], [y pos, vel, acc] per sample.
    (2) E = the closed-form (α, d) targets of traj + u (of traj alone without ``shift``): the
    obstacle push of the positions and the velocity/acceleration rows scaled down to their
    bounds. Residual norms |traj - E| per sample go to ``res`` (N,); with ``update``,
    (3) u += traj - E; then W = E - u, the right-hand side of the next QP solve. The squared
    residuals are summed over four interleaved partial sums: a fixed order, deterministic.
    ``W`` is (3T, 2N), transposed: the QP solve's product is fastest with long rows there
    (without ``update`` it gets E - u too: the first solve's right-hand side, u being 0)."""
    N = traj.shape[0] // 2
    L = traj.shape[1]
    T = L // 3
    sx = np.empty(T)
    sy = np.empty(T)
    cx = np.empty(T)
    cy = np.empty(T)
    near = np.empty(dyn_x.shape[0], dtype=np.intp)
    v2 = v_max * v_max * _INSIDE
    a2 = a_max * a_max * _INSIDE
    for n in range(N):
        rx = 2 * n
        ry = rx + 1
        for t in range(T):
            sx[t] = traj[rx, t] + u[rx, t] if shift else traj[rx, t]
            sy[t] = traj[ry, t] + u[ry, t] if shift else traj[ry, t]
        sample_corrections(
            sx, sy, cx, cy, near, hit, n, search, reach,
            gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis,
            window,
        )  # fmt: skip
        for t in range(T):
            E[rx, t] = sx[t] + cx[t]
            E[ry, t] = sy[t] + cy[t]
        for j in range(T, L):
            vx = traj[rx, j] + u[rx, j] if shift else traj[rx, j]
            vy = traj[ry, j] + u[ry, j] if shift else traj[ry, j]
            scale = _clip(vx, vy, v_max, v2) if j < 2 * T else _clip(vx, vy, a_max, a2)
            E[rx, j] = vx * scale
            E[ry, j] = vy * scale
        total = 0.0
        for row in (rx, ry):
            p0 = p1 = p2 = p3 = 0.0
            j = 0
            while j + 4 <= L:
                r0 = traj[row, j] - E[row, j]
                r1 = traj[row, j + 1] - E[row, j + 1]
                r2 = traj[row, j + 2] - E[row, j + 2]
                r3 = traj[row, j + 3] - E[row, j + 3]
                p0 += r0 * r0
                p1 += r1 * r1
                p2 += r2 * r2
                p3 += r3 * r3
                j += 4
            for i in range(j, L):
                r0 = traj[row, i] - E[row, i]
                p0 += r0 * r0
            total += (p0 + p1) + (p2 + p3)
            if update:  # its own loop: contiguous, it vectorises
                for j in range(L):
                    u[row, j] += traj[row, j] - E[row, j]
            for j in range(L):
                W[j, row] = E[row, j] - u[row, j]
        res[n] = math.sqrt(total)


@numba.njit(cache=True)
def mean_path_distance(pos, path, out):
    """out[n] = mean over t of the distance from pos[n, :, t] to the nearest path point."""
    N, _, T = pos.shape
    for n in range(N):
        total = 0.0
        for t in range(T):
            x = pos[n, 0, t]
            y = pos[n, 1, t]
            best = np.inf
            for k in range(path.shape[0]):
                dx = x - path[k, 0]
                dy = y - path[k, 1]
                best = min(best, dx * dx + dy * dy)
            total += math.sqrt(best)
        out[n] = total / T
