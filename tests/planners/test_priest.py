"""PRIEST: basis, projection, optimizer and planner on constructed scenes."""

from __future__ import annotations

import numpy as np
import pytest

from crowdnav_bench.planners.priest import (
    ObstacleField,
    PlanningProblem,
    PriestConfig,
    PriestOptimizer,
    PriestPlanner,
    Projector,
    downsample_scan,
    make_basis,
    nearest_pedestrians,
)
from crowdnav_bench.planners.priest.costs import CostInputs, path_cost

CFG = PriestConfig(num_samples=40, iterations=4, inner_iterations=12)
BASIS = make_basis(CFG.degree, CFG.horizon, CFG.num_steps)
INITIAL = np.array([[0.0, 0.6, 0.0], [0.0, 0.0, 0.3]])  # [pos, vel, acc] per axis


def straight_samples(n: int, end: tuple[float, float], seed: int, spread: float = 0.4):
    """Noisy straight lines from the origin; end points scattered off the line."""
    rng = np.random.default_rng(seed)
    ramp = np.linspace(0.0, 1.0, BASIS.num_coeffs)
    c = np.asarray(end)[None, :, None] * ramp[None, None, :]
    c = c + rng.normal(0.0, spread, (n, 2, BASIS.num_coeffs))
    c[:, 1, -1] = end[1] + rng.uniform(-1.5, 1.5, n)
    return c


def wall(x0: float, x1: float, y: float, step: float = 0.1) -> np.ndarray:
    xs = np.arange(x0, x1 + 1e-9, step)
    return np.stack([xs, np.full_like(xs, y)], axis=1)


def field(static=(), peds=()) -> ObstacleField:
    static = np.asarray(static, dtype=float).reshape(-1, 2)
    peds = np.asarray(peds, dtype=float).reshape(-1, 4)
    return ObstacleField.build(
        static, peds, BASIS.times, CFG.static_axis, CFG.dynamic_axis, CFG.grid_extent, 0.05
    )


SCENES = {
    "static_on_line": dict(static=np.array([[2.0, 0.0], [2.05, 0.1], [2.05, -0.1]])),
    "pedestrian_crossing": dict(peds=[[2.0, -2.0, 0.0, 0.8]]),
    "narrow_gap": dict(static=np.vstack([wall(1.5, 2.5, 0.55), wall(1.5, 2.5, -0.55)])),
}


def min_clearance(pos: np.ndarray, static: np.ndarray, peds: np.ndarray) -> float:
    """Dense reference: signed distance of a (T, 2) trajectory to every obstacle ellipse."""
    out = np.inf
    if len(static):
        d = np.linalg.norm(pos[:, None] - static[None], axis=2)
        out = min(out, d.min() - CFG.static_axis)
    for x, y, vx, vy in peds:
        track = np.stack([x + vx * BASIS.times, y + vy * BASIS.times], axis=1)
        out = min(out, np.linalg.norm(pos - track, axis=1).min() - CFG.dynamic_axis)
    return out


# --- basis -----------------------------------------------------------------------------------


def test_basis_derivatives_match_finite_differences():
    c = np.random.default_rng(0).normal(size=BASIS.num_coeffs)
    h = 1e-5
    t = BASIS.times[1:-1]
    p_hi, v_hi, _ = BASIS.rows_at(t + h)
    p_lo, v_lo, _ = BASIS.rows_at(t - h)
    np.testing.assert_allclose((p_hi - p_lo) @ c / (2 * h), BASIS.Pdot[1:-1] @ c, atol=1e-6)
    np.testing.assert_allclose((v_hi - v_lo) @ c / (2 * h), BASIS.Pddot[1:-1] @ c, atol=1e-5)
    shifted = BASIS.time_shift(0.1) @ c
    np.testing.assert_allclose(BASIS.rows_at(BASIS.times + 0.1)[0] @ c, BASIS.P @ shifted)


# --- projection ------------------------------------------------------------------------------


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_projection_satisfies_boundary_conditions(scene):
    samples = straight_samples(20, (4.0, 0.0), seed=1)
    res = Projector(BASIS, CFG).project(samples, INITIAL, field(**SCENES[scene]))
    np.testing.assert_allclose(res.pos[:, :, 0], 0.0, atol=1e-6)
    np.testing.assert_allclose(res.vel[:, :, 0], np.broadcast_to(INITIAL[:, 1], (20, 2)), atol=1e-6)
    np.testing.assert_allclose(res.acc[:, :, 0], np.broadcast_to(INITIAL[:, 2], (20, 2)), atol=1e-6)
    np.testing.assert_allclose(res.pos[:, :, -1], samples[:, :, -1], atol=1e-6)


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_projection_residual_falls(scene):
    samples = straight_samples(30, (4.0, 0.0), seed=2)
    obstacles = field(**SCENES[scene])
    res = Projector(BASIS, CFG).project(samples, INITIAL, obstacles)
    h = res.residual_history
    assert h.shape == (CFG.inner_iterations, 30)
    # Every sample starts straight through the obstacle, so these are hard cases: the median
    # residual at least halves in 12 iterations, and the chosen-trajectory test below shows that
    # the CEM finds feasible ones among them.
    assert np.median(h[-1]) < 0.6 * np.median(h[0])
    assert np.mean(h[-1] < h[0]) > 0.85
    assert np.mean(np.diff(h, axis=0) <= 1e-9) > 0.6  # most steps decrease
    assert np.mean(res.violation < 0.05) > 0.1


def test_projection_batch_equals_one_by_one():
    samples = straight_samples(6, (4.0, 0.0), seed=3)
    obstacles = field(static=SCENES["narrow_gap"]["static"], peds=[[2.0, -2.0, 0.0, 0.8]])
    proj = Projector(BASIS, CFG)
    batch = proj.project(samples, INITIAL, obstacles)
    for i in range(len(samples)):
        one = proj.project(samples[i : i + 1], INITIAL, obstacles)
        np.testing.assert_allclose(one.coeffs[0], batch.coeffs[i], rtol=0, atol=1e-9)
        np.testing.assert_allclose(one.residual_history[:, 0], batch.residual_history[:, i])


def test_pedestrian_culling_matches_dense_sum():
    rng = np.random.default_rng(4)
    peds = np.column_stack(
        [rng.uniform(0, 4, 8), rng.uniform(-2, 2, 8), rng.normal(0, 0.7, (8, 2))]
    )
    obstacles = field(peds=peds)
    px, py = rng.uniform(0, 4, (25, BASIS.num_steps)), rng.uniform(-2, 2, (25, BASIS.num_steps))
    cx, cy = obstacles.corrections(px, py)
    dx = px[:, None] - obstacles.dyn_x[None]
    dy = py[:, None] - obstacles.dyn_y[None]
    f = np.maximum(CFG.dynamic_axis / np.hypot(dx, dy) - 1.0, 0.0)
    assert np.count_nonzero(f) > 50  # the scene does have penetrations
    np.testing.assert_allclose(cx, (dx * f).sum(axis=1), atol=1e-12)
    np.testing.assert_allclose(cy, (dy * f).sum(axis=1), atol=1e-12)


# --- compiled kernels against the former numpy formulation ----------------------------------


def np_dynamic_pairs(f: ObstacleField, px, py, reach):
    """Flat (point, pedestrian-track) indices of the window-box candidates, as numpy did it."""
    T, win = px.shape[1], f.WINDOW
    starts = np.arange(0, T, win)

    def boxes(x, y):
        mn, mx = np.minimum.reduceat, np.maximum.reduceat
        return (
            mn(x, starts, axis=1),
            mx(x, starts, axis=1),
            mn(y, starts, axis=1),
            mx(y, starts, axis=1),
        )

    x0, x1, y0, y1 = boxes(px, py)
    m0, m1, n0, n1 = boxes(f.dyn_x, f.dyn_y)
    hit = (x0[:, None] < m1[None] + reach) & (x1[:, None] > m0[None] - reach)
    hit &= (y0[:, None] < n1[None] + reach) & (y1[:, None] > n0[None] - reach)
    n, m, w = np.nonzero(hit)
    t = starts[w][:, None] + np.arange(win)[None]
    valid = t < T
    rep = valid.sum(axis=1)
    return hit, (np.repeat(n * T, rep) + t[valid], np.repeat(m * T, rep) + t[valid])


def np_norm(dx, dy):
    out = dx * dx
    out += dy * dy
    return np.sqrt(out, out=out)


def np_corrections(f: ObstacleField, px, py, pairs=None):
    cx, cy = np.zeros_like(px), np.zeros_like(py)
    if not f.grid.empty:
        ox, oy = f.grid.lookup(px, py)
        dx, dy = px - ox, py - oy
        g = np.maximum(f.static_axis / np.maximum(np_norm(dx, dy), 1e-9) - 1.0, 0.0)
        cx += dx * g
        cy += dy * g
    if f.num_dynamic:
        ip, io = np_dynamic_pairs(f, px, py, f.dynamic_axis)[1] if pairs is None else pairs
        if ip.size:
            dx = px.ravel()[ip] - f.dyn_x.ravel()[io]
            dy = py.ravel()[ip] - f.dyn_y.ravel()[io]
            g = np.maximum(f.dynamic_axis / np.maximum(np_norm(dx, dy), 1e-9) - 1.0, 0.0)
            cx += np.bincount(ip, dx * g, minlength=px.size).reshape(px.shape)
            cy += np.bincount(ip, dy * g, minlength=px.size).reshape(px.shape)
    return cx, cy


def np_clearance(f: ObstacleField, px, py, cap):
    out = np.full(px.shape, cap)
    if not f.grid.empty:
        ox, oy = f.grid.lookup(px, py)
        np.minimum(out, np_norm(px - ox, py - oy) - f.static_axis, out=out)
    if f.num_dynamic:
        ip, io = np_dynamic_pairs(f, px, py, f.dynamic_axis + cap)[1]
        dx = px.ravel()[ip] - f.dyn_x.ravel()[io]
        dy = py.ravel()[ip] - f.dyn_y.ravel()[io]
        np.minimum.at(out.ravel(), ip, np_norm(dx, dy) - f.dynamic_axis)
    return out


def ordered_matmul(a, b, start=None):
    """a @ b summed over k in index order (start + a[:, 0] b[0] + a[:, 1] b[1] + ...), as the
    projection's numba loops do, in plain numpy: BLAS sums in a CPU-dependent order."""
    out = np.zeros((a.shape[0], b.shape[1])) if start is None else start.copy()
    for k in range(a.shape[1]):
        out = out + a[:, k, None] * b[k]
    return out


def np_project(proj: Projector, coeffs, initial, f: ObstacleField, iterations: int):
    """The projection loop as written with numpy, on the Projector's precomputed matrices."""
    cfg, T = proj.config, BASIS.num_steps
    N, _, n = coeffs.shape
    limits = np.array([[cfg.v_max], [cfg.a_max]])

    def targets(traj, pairs=None):
        t = traj.reshape(N, 2, 3, T)
        E = np.empty_like(t)
        cx, cy = np_corrections(f, t[:, 0, 0], t[:, 1, 0], pairs)
        E[:, 0, 0], E[:, 1, 0] = t[:, 0, 0] + cx, t[:, 1, 0] + cy
        v = t[:, :, 1:]
        scale = np.sqrt(v[:, 0] ** 2 + v[:, 1] ** 2)
        E[:, :, 1:] = v * (limits / np.maximum(scale, limits))[:, None]
        return E.reshape(traj.shape)

    def norms(r):
        return np.sqrt(np.einsum("ij,ij->i", r, r).reshape(N, 2).sum(axis=1))

    cbar = coeffs.reshape(2 * N, n)
    b = proj.boundary_values(coeffs, initial)
    c_const = ordered_matmul(
        b.reshape(2 * N, 4), proj._bc_map, ordered_matmul(cbar, proj._sample_map)
    )
    traj = ordered_matmul(cbar, proj._DT)
    E, u = targets(traj), np.zeros_like(traj)
    history = []
    for k in range(iterations):
        c = ordered_matmul(E - u, proj._GT, c_const)
        traj = ordered_matmul(c, proj._DT)
        shifted = traj + u
        if k % cfg.pair_refresh == 0:
            t = shifted.reshape(N, 2, 3, T)
            reach = f.dynamic_axis + cfg.pair_slack
            pairs = np_dynamic_pairs(f, t[:, 0, 0], t[:, 1, 0], reach)[1]
        E = targets(shifted, pairs)
        u += traj - E
        history.append(norms(traj - E))
    return c.reshape(N, 2, n), np.array(history), norms(traj - targets(traj))


def random_field(seed: int, static: bool = True, peds: bool = True) -> ObstacleField:
    rng = np.random.default_rng(seed)
    pts = rng.uniform([-1, -3], [6, 3], (100 if static else 0, 2))
    tracks = np.column_stack(
        [rng.uniform(0, 5, 10), rng.uniform(-2, 2, 10), rng.normal(0, 0.7, (10, 2))]
    )
    return field(pts, tracks if peds else np.zeros((0, 4)))


@pytest.mark.parametrize(
    ("seed", "static", "peds"), [(10, True, True), (11, True, False), (12, False, True)]
)
def test_compiled_obstacle_queries_match_numpy_bit_for_bit(seed, static, peds):
    f = random_field(seed, static, peds)
    rng = np.random.default_rng(seed)
    px = rng.uniform(-1.5, 7.5, (40, BASIS.num_steps))  # some outside the grid, too
    py = rng.uniform(-3.5, 3.5, (40, BASIS.num_steps))
    cx, cy = f.corrections(px, py)
    rx, ry = np_corrections(f, px, py)
    assert np.count_nonzero(rx) > 100  # plenty of penetrations
    np.testing.assert_array_equal(cx, rx)
    np.testing.assert_array_equal(cy, ry)
    if peds:  # candidates searched with slack and reused for points that moved since
        hit, flat = np_dynamic_pairs(f, px, py, f.dynamic_axis + 0.3)
        np.testing.assert_array_equal(f.dynamic_pairs(px, py, f.dynamic_axis + 0.3), hit)
        moved = px + rng.normal(0, 0.1, px.shape), py + rng.normal(0, 0.1, py.shape)
        got = f.corrections(*moved, pairs=hit)
        want = np_corrections(f, *moved, pairs=flat)
        np.testing.assert_array_equal(got[0], want[0])
        np.testing.assert_array_equal(got[1], want[1])
    for cap in (0.4, np.inf):
        np.testing.assert_array_equal(f.clearance(px, py, cap), np_clearance(f, px, py, cap))


@pytest.mark.parametrize("seed", [20, 21])
def test_compiled_projection_matches_numpy(seed):
    f = random_field(seed)
    proj = Projector(BASIS, CFG)
    samples = straight_samples(30, (4.0, 0.0), seed=seed, spread=0.6)
    res = proj.project(samples, INITIAL, f)
    coeffs, history, violation = np_project(proj, samples, INITIAL, f, CFG.inner_iterations)
    np.testing.assert_array_equal(res.coeffs, coeffs)  # same operations in the same order
    # The residual norms are summed in another order than einsum's: equal up to rounding.
    np.testing.assert_allclose(res.residual_history, history, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(res.violation, violation, rtol=1e-12, atol=1e-14)


def test_compiled_path_cost_matches_numpy():
    rng = np.random.default_rng(30)
    pos = rng.uniform(-1, 5, (25, 2, BASIS.num_steps))
    path = rng.uniform(0, 4, (17, 2))
    zeros = np.zeros((25, 2, BASIS.num_steps))
    inputs = CostInputs(pos, zeros, zeros, np.zeros(25), np.zeros((25, 1)), np.zeros(2), path)
    cost = np.zeros(25)
    path_cost(1.0)(cost, inputs)
    d = np.linalg.norm(pos.transpose(0, 2, 1)[:, :, None] - path[None, None], axis=3)
    np.testing.assert_allclose(cost, d.min(axis=2).mean(axis=1), rtol=1e-13)


# --- optimizer -------------------------------------------------------------------------------


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_chosen_trajectory_is_feasible(scene):
    spec = SCENES[scene]
    static = np.asarray(spec.get("static", np.zeros((0, 2))))
    peds = np.asarray(spec.get("peds", np.zeros((0, 4))), dtype=float)
    goal = np.array([4.0, 0.0])
    path = goal[None] * np.linspace(0.0, 1.0, 17)[1:, None]
    problem = PlanningProblem(INITIAL, np.array([3.0, 0.0]), path, field(static, peds))
    result = PriestOptimizer(CFG).optimize(problem, np.random.default_rng(5))
    assert min_clearance(result.pos, static, peds) > -0.03
    assert np.linalg.norm(result.vel, axis=1).max() <= CFG.v_max + 0.03
    assert np.linalg.norm(result.acc, axis=1).max() <= CFG.a_max + 0.05
    assert result.pos[-1, 0] > 1.5  # it did make progress past the obstacle
    assert result.best_cost_history == sorted(result.best_cost_history, reverse=True)


def test_custom_initial_samples_are_used():
    problem = PlanningProblem(INITIAL, np.array([3.0, 0.0]), np.array([[3.0, 0.0]]), field())
    samples = straight_samples(CFG.num_samples, (3.0, 0.0), seed=6, spread=0.05)
    result = PriestOptimizer(CFG).optimize(
        problem, np.random.default_rng(0), initial_coeffs=samples, iterations=1
    )
    np.testing.assert_allclose(result.samples, np.einsum("nak,tk->nta", samples, BASIS.P))


# --- obstacles -------------------------------------------------------------------------------


def test_downsample_scan_keeps_nearest_hit_per_sector():
    scan = np.full(1080, 30.0)
    scan[500:520] = 2.0
    scan[510] = 1.0
    scan[0] = 0.05  # below the minimum range: invalid
    pts = downsample_scan(scan, max_points=100)
    assert len(pts) == 3  # beams 500-519 fall into three sectors of 11
    assert np.isclose(np.linalg.norm(pts, axis=1).min(), 1.0)
    assert len(downsample_scan(np.random.default_rng(0).uniform(0.5, 5, 1080))) == 100


def test_nearest_pedestrians_respects_mask_and_count():
    peds = np.array([[5.0, 0, 0, 0], [1.0, 0, 0, 0], [2.0, 0, 0, 0], [0.5, 0, 0, 0]])
    out = nearest_pedestrians(peds, np.array([1, 1, 1, 0]), max_count=2)
    np.testing.assert_array_equal(out[:, 0], [1.0, 2.0])


# --- planner ---------------------------------------------------------------------------------


def make_obs(scan=None, peds=(), goal=(6.0, 0.0), velocity=(0.4, 0.2), rows=20):
    p = np.zeros((rows, 4), np.float32)
    mask = np.zeros(rows, np.float32)
    p[: len(peds)] = np.asarray(peds, np.float32).reshape(-1, 4)
    mask[: len(peds)] = 1
    g = np.asarray(goal, np.float32)
    s = np.clip(np.arange(1, 41) * 0.25 / max(np.linalg.norm(g), 1e-9), 0, 1)
    return dict(
        scan=np.full(1080, 30.0, np.float32) if scan is None else scan,
        pedestrians=p,
        pedestrians_mask=mask,
        goal=g,
        path=(g[None] * s[:, None]).astype(np.float32),
        velocity=np.asarray(velocity, np.float32),
    )


def many_pedestrians(n: int) -> np.ndarray:
    rng = np.random.default_rng(7)
    return np.column_stack([rng.uniform(-3, 5, (n, 2)), rng.normal(0, 0.8, (n, 2))])


OBS_CASES = {
    "missing_keys": {},
    "all_zero": {k: np.zeros_like(v) for k, v in make_obs().items()},
    "empty": make_obs(),
    "all_max_scan": make_obs(scan=np.full(1080, 30.0, np.float32)),
    "close_walls": make_obs(scan=np.full(1080, 0.6, np.float32)),
    "no_pedestrians": make_obs(peds=()),
    "many_pedestrians": make_obs(peds=many_pedestrians(40), rows=40),
}


@pytest.mark.parametrize("case", sorted(OBS_CASES))
def test_act_returns_finite_command_within_limits(case):
    cfg = PriestConfig(num_samples=20, iterations=2, inner_iterations=6)
    planner = PriestPlanner(cfg)
    planner.reset({})
    obs = OBS_CASES[case]
    cmd = planner.act(obs)
    assert cmd.shape == (2,) and np.all(np.isfinite(cmd))
    assert 0.0 <= cmd[0] <= cfg.v_max and abs(cmd[1]) <= cfg.omega_max
    v0, w0 = np.asarray(obs.get("velocity", (0.0, 0.0)), float)
    dt = cfg.control_period
    assert abs(cmd[0] - v0) <= cfg.dv_max * dt + 1e-9
    assert abs(cmd[1] - w0) <= cfg.domega_max * dt + 1e-9
    assert planner.debug["samples"].shape == (20, cfg.num_steps, 2)
    assert planner.debug["projected"].shape == (20, cfg.num_steps, 2)
    assert planner.debug["chosen"].shape == (cfg.num_steps, 2)


def test_planner_drives_towards_goal():
    planner = PriestPlanner(num_samples=30, iterations=3, inner_iterations=8)
    cmd = planner.act(make_obs(goal=(0.0, 4.0), velocity=(0.0, 0.0)))
    assert cmd[1] > 0.2  # goal to the left: turn left
    cmd = planner.act(make_obs(goal=(5.0, 0.0), velocity=(0.5, 0.0)))
    assert cmd[0] > 0.5 and abs(cmd[1]) < 0.5


def test_same_seed_same_result():
    obs = make_obs(peds=many_pedestrians(6), scan=np.full(1080, 2.5, np.float32))
    a = PriestPlanner(num_samples=20, iterations=2, inner_iterations=6, seed=3)
    b = PriestPlanner(num_samples=20, iterations=2, inner_iterations=6, seed=3)
    ca, cb = a.act(obs), b.act(obs)
    np.testing.assert_array_equal(ca, cb)
    np.testing.assert_array_equal(a.debug["chosen"], b.debug["chosen"])
    a.reset({})
    np.testing.assert_array_equal(a.act(obs), ca)


def test_config_validation():
    with pytest.raises(ValueError):
        PriestConfig(num_samples=0)
    with pytest.raises(ValueError):
        PriestConfig().updated(not_a_setting=1)
    assert PriestConfig().updated(iterations=2).iterations == 2
