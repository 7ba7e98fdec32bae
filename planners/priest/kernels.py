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
``box`` (W, 4, M) their [x min, x max, y min, y max] per window, ``dynamic_axis`` and ``window``.
Pedestrian candidates ``hit`` are (N, W, M): a sample's candidates of one window are contiguous.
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


@numba.njit(cache=True, inline="always")
def _search_pairs(sx, sy, hit, n, reach, box, window):
    """hit[n] (W, M) for one sample (sx, sy of length T): can pedestrian m come closer than
    ``reach`` in both coordinates during window w? Strict comparisons of the window boxes."""
    T = sx.shape[0]
    W, M = hit.shape[1], hit.shape[2]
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
        for m in range(M):  # & rather than `and`: no branches, and the loop vectorises
            hit[n, w, m] = (
                (x0 < box[w, 1, m] + reach)
                & (x1 > box[w, 0, m] - reach)
                & (y0 < box[w, 3, m] + reach)
                & (y1 > box[w, 2, m] - reach)
            )


@numba.njit(cache=True, inline="always")
def sample_corrections(
    sx, sy, cx, cy, near, hit, n, search, reach,
    gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis, window,
):  # fmt: skip
    """Polar-form obstacle move (cx, cy) for one sample's positions (sx, sy), each (T,); ``near``
    is scratch space for M indices.

    ``hit[n]`` (W, M) are the sample's candidate pedestrian windows; with ``search`` they are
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
    for w in range(hit.shape[1]):
        count = 0
        for m in range(M):
            if hit[n, w, m]:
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
    """Candidate pedestrian windows hit (N, W, M) of every row of px, py (N, T)."""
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
    ``ObstacleField.clearance``); ``hit`` (N, W, M) is scratch space for the candidates."""
    N, T = px.shape
    M = dyn_x.shape[0]
    W = box.shape[0]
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
                if not hit[n, w, m]:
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


@numba.njit(cache=True, inline="always")
def _polar_targets(
    traj, u, Wt, r0, E, q, sx, sy, cx, cy, near, hit, n, shift, update, search, reach, v_max,
    a_max, gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis, window,
):  # fmt: skip
    """Steps (2) and (3) of one projection iteration for sample ``n``; returns its residual norm.

    The sample's rows of ``traj`` and ``u`` (each (rows, 3T), [pos, vel, acc]) are r0 (x) and
    r0 + 1 (y). (2) E = the closed-form (α, d) targets of traj + u (of traj alone without
    ``shift``): the obstacle push of the positions, the velocity/acceleration rows scaled down to
    their bounds. The residual norm is |traj - E|; with ``update``, (3) u += traj - E; then
    W = E - u, the right-hand side of the next QP solve, goes to columns r0, r0 + 1 of ``Wt``
    (3T, rows), transposed for the solve's product. ``E``, ``q`` (2, 3T), ``sx, sy, cx, cy`` (T,)
    and ``near`` (M,) are scratch space.

    The squared residuals of each row are summed over four interleaved partial sums, element j
    into sum j % 4 and the last L % 4 elements into sum 0, and the row totals combined as
    ((p0 + p1) + (p2 + p3))_x + (...)_y: a fixed order. The loops are split so that the
    elementwise ones vectorise; each element goes through the same operations as before."""
    L = traj.shape[1]
    T = L // 3
    rx = r0
    ry = r0 + 1
    for t in range(T):
        sx[t] = traj[rx, t] + u[rx, t] if shift else traj[rx, t]
        sy[t] = traj[ry, t] + u[ry, t] if shift else traj[ry, t]
    sample_corrections(
        sx, sy, cx, cy, near, hit, n, search, reach,
        gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis, window,
    )  # fmt: skip
    for t in range(T):
        E[0, t] = sx[t] + cx[t]
        E[1, t] = sy[t] + cy[t]
    for j0, limit in ((T, v_max), (2 * T, a_max)):  # velocity rows, then acceleration rows
        inside2 = limit * limit * _INSIDE
        slow = False
        for j in range(j0, j0 + T):  # branch-free, vectorises: inside the bound E = v exactly
            vx = traj[rx, j] + u[rx, j] if shift else traj[rx, j]
            vy = traj[ry, j] + u[ry, j] if shift else traj[ry, j]
            E[0, j] = vx
            E[1, j] = vy
            slow |= not vx * vx + vy * vy < inside2
        if slow:  # some vector at or beyond its bound (or NaN): scaled as _clip scales it
            for j in range(j0, j0 + T):
                scale = _clip(E[0, j], E[1, j], limit, inside2)
                E[0, j] = E[0, j] * scale
                E[1, j] = E[1, j] * scale
    for e in range(2):  # q = traj - E, and with ``update`` u += q, both vectorise
        row = r0 + e
        for j in range(L):
            q[e, j] = traj[row, j] - E[e, j]
        if update:
            for j in range(L):
                u[row, j] += q[e, j]
    x0 = x1 = x2 = x3 = 0.0  # partial sums of the x row
    y0 = y1 = y2 = y3 = 0.0
    L4 = L - L % 4
    for j in range(0, L4, 4):
        x0 += q[0, j] * q[0, j]
        x1 += q[0, j + 1] * q[0, j + 1]
        x2 += q[0, j + 2] * q[0, j + 2]
        x3 += q[0, j + 3] * q[0, j + 3]
        y0 += q[1, j] * q[1, j]
        y1 += q[1, j + 1] * q[1, j + 1]
        y2 += q[1, j + 2] * q[1, j + 2]
        y3 += q[1, j + 3] * q[1, j + 3]
    for j in range(L4, L):
        x0 += q[0, j] * q[0, j]
        y0 += q[1, j] * q[1, j]
    for j in range(L):
        Wt[j, rx] = E[0, j] - u[rx, j]
        Wt[j, ry] = E[1, j] - u[ry, j]
    return math.sqrt(((x0 + x1) + (x2 + x3)) + ((y0 + y1) + (y2 + y3)))


@numba.njit(cache=True)
def _solve_block(G, Wt, c_t, cols):
    """c_t[:, :cols] += G @ Wt[:, :cols], each element's sum continued in index order k, four
    rows of Wt at a time: ``linalg.matmul_add_into``'s loop (the same roundings)."""
    m, p = G.shape
    k4 = p - p % 4
    for i in range(m):
        for k in range(0, k4, 4):
            a0, a1, a2, a3 = G[i, k], G[i, k + 1], G[i, k + 2], G[i, k + 3]
            for j in range(cols):
                c_t[i, j] = (
                    ((c_t[i, j] + a0 * Wt[k, j]) + a1 * Wt[k + 1, j]) + a2 * Wt[k + 2, j]
                ) + a3 * Wt[k + 3, j]
        for k in range(k4, p):
            a0 = G[i, k]
            for j in range(cols):
                c_t[i, j] = c_t[i, j] + a0 * Wt[k, j]


@numba.njit(cache=True)
def _trajectory(c_t, DT, traj, rows):
    """traj[r] = c_t[:, r] @ DT for r < rows, each element summed over the coefficients in index
    order from 0, as ``linalg.matmul_into``: four coefficients per pass over the row (the same
    roundings as four single steps, a quarter of the stores), and the row loop vectorises."""
    L = traj.shape[1]
    n = c_t.shape[0]
    n4 = n - n % 4
    for r in range(rows):
        for j in range(L):
            traj[r, j] = 0.0
        for i in range(0, n4, 4):
            a0, a1, a2, a3 = c_t[i, r], c_t[i + 1, r], c_t[i + 2, r], c_t[i + 3, r]
            for j in range(L):
                traj[r, j] = (
                    ((traj[r, j] + a0 * DT[i, j]) + a1 * DT[i + 1, j]) + a2 * DT[i + 2, j]
                ) + a3 * DT[i + 3, j]
        for i in range(n4, n):
            a0 = c_t[i, r]
            for j in range(L):
                traj[r, j] = traj[r, j] + a0 * DT[i, j]


@numba.njit(cache=True)
def project_batch(
    cbar, bvals, sample_map, bc_map, DT, G, iterations, refresh, exact, slack, v_max, a_max,
    block, c_out, traj_out, hit, history, violation,
    gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis, window,
):  # fmt: skip
    """The whole projection (``Projector.project``), ``block`` samples at a time.

    ``cbar`` (2N, n) are the samples' coefficients, rows x and y per sample, ``bvals`` (2N, 4)
    their boundary values. Per block: c_const = cbar @ sample_map + bvals @ bc_map and
    traj = cbar @ DT; the first targets of traj give W; then per iteration (1) the QP solve
    c = c_const + W @ G^T and traj = c @ DT, (2)-(3) ``_polar_targets`` of traj + u, with the
    pedestrian pairs searched with ``slack`` every ``refresh`` iterations and reused in between;
    last the true residual of the final c with a fresh, ``exact`` search. Results: c_out (2N, n),
    traj_out (2N, 3T), history (iterations, N), violation (N,).

    Samples never interact, so a block run through all iterations gives the same bits as the
    whole batch one iteration at a time, and a block's arrays stay in the cache. Every product
    is summed in the order ``linalg`` sums it (``_solve_block``, ``_trajectory``)."""
    N = cbar.shape[0] // 2
    n = cbar.shape[1]
    L = DT.shape[1]
    T = L // 3
    R = 2 * block
    c_const_t = np.empty((n, R))
    c_t = np.empty((n, R))
    traj = np.empty((R, L))
    u = np.empty((R, L))
    Wt = np.empty((L, R))
    E = np.empty((2, L))
    Q = np.empty((2, L))
    sx = np.empty(T)
    sy = np.empty(T)
    cx = np.empty(T)
    cy = np.empty(T)
    near = np.empty(dyn_x.shape[0], dtype=np.intp)
    for first in range(0, N, block):
        count = min(block, N - first)
        rows = 2 * count
        for r in range(rows):
            g = 2 * first + r
            for i in range(n):  # cbar @ sample_map from 0, then + bvals @ bc_map
                s = 0.0
                for k in range(n):
                    s = s + cbar[g, k] * sample_map[k, i]
                for k in range(bvals.shape[1]):
                    s = s + bvals[g, k] * bc_map[k, i]
                c_const_t[i, r] = s
                c_t[i, r] = cbar[g, i]
            for j in range(L):
                u[r, j] = 0.0
        _trajectory(c_t, DT, traj, rows)
        for p in range(count):
            _polar_targets(
                traj, u, Wt, 2 * p, E, Q, sx, sy, cx, cy, near, hit, first + p, False, False, True,
                exact, v_max, a_max,
                gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis,
                window,
            )  # fmt: skip
        for k in range(iterations):
            for i in range(n):
                for r in range(rows):
                    c_t[i, r] = c_const_t[i, r]
            _solve_block(G, Wt, c_t, rows)
            _trajectory(c_t, DT, traj, rows)
            search = k % refresh == 0
            for p in range(count):
                history[k, first + p] = _polar_targets(
                    traj, u, Wt, 2 * p, E, Q, sx, sy, cx, cy, near, hit, first + p, True, True,
                    search, slack, v_max, a_max,
                    gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box,
                    dynamic_axis, window,
                )  # fmt: skip
        for p in range(count):
            violation[first + p] = _polar_targets(
                traj, u, Wt, 2 * p, E, Q, sx, sy, cx, cy, near, hit, first + p, False, False, True,
                exact, v_max, a_max,
                gox, goy, extent, inv_res, size, static_axis, dyn_x, dyn_y, box, dynamic_axis,
                window,
            )  # fmt: skip
        for r in range(rows):
            g = 2 * first + r
            for i in range(n):
                c_out[g, i] = c_t[i, r]
            for j in range(L):
                traj_out[g, j] = traj[r, j]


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
