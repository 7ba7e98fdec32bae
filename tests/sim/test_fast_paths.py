"""The simulator's fast paths give bit for bit what the plain code they replaced gave (issue 22).

Each test runs the plain version (kept here as the reference) beside the fast one on the same
inputs and compares exact bits, so the check holds on any CPU.
"""

import math

import numba
import numpy as np

from crowdnav_bench.envs.crowd_nav_env import resolve_world
from crowdnav_bench.fpmath import exp as fp_exp
from crowdnav_bench.sim.config import REACTIONS, SimConfig
from crowdnav_bench.sim.simulator import Simulator
from crowdnav_bench.sim.social_force import (
    _closest_static,
    _interaction,
    crowd_params,
    social_force_velocities,
)
from crowdnav_bench.world.geometry import signed_distance


@numba.njit
def _reference_social_sums(pos, vel, params):
    """The full double loop over ordered pairs, as before the pair-once kernel."""
    lam, gamma, n, n_prime = params[4], params[5], params[6], params[7]
    cutoff, skip = params[8], -math.log(params[13])
    out = np.zeros((pos.shape[0], 2))
    for i in range(pos.shape[0]):
        sx, sy = 0.0, 0.0
        for j in range(pos.shape[0]):
            if j == i:
                continue
            dx, dy = pos[j, 0] - pos[i, 0], pos[j, 1] - pos[i, 1]
            dist = math.sqrt(dx * dx + dy * dy)
            if dist > cutoff or dist < 1e-9:
                continue
            fx, fy = _interaction(
                dx, dy, dist, vel[i, 0] - vel[j, 0], vel[i, 1] - vel[j, 1], lam, gamma, n,
                n_prime, skip,
            )  # fmt: skip
            sx += fx
            sy += fy
        out[i, 0], out[i, 1] = sx, sy
    return out


@numba.njit
def _reference_velocities(pos, vel, goal_dir, v0, params, dt, sums, grid_args):
    """The kernel's remaining terms for reaction ``invisible`` (no robot), from given sums."""
    f_des, f_soc, f_obs, sigma = params[0], params[1], params[2], params[3]
    tau, obstacle_cutoff, obstacle_radius = params[9], params[12], params[16]
    origin, cell, nx, ny, starts, indices, edges, discs = grid_args
    out = np.empty_like(vel)
    for i in range(pos.shape[0]):
        px, py, vx, vy = pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1]
        ax = f_des * (v0[i] * goal_dir[i, 0] - vx) / tau
        ay = f_des * (v0[i] * goal_dir[i, 1] - vy) / tau
        ax += f_soc * sums[i, 0]
        ay += f_soc * sums[i, 1]
        ox, oy, d = _closest_static(px, py, origin, cell, nx, ny, starts, indices, edges, discs)
        if d < obstacle_cutoff and d > 1e-12:
            amount = f_obs * fp_exp(-(d - obstacle_radius) / sigma) / d
            ax += amount * ox
            ay += amount * oy
        nvx, nvy = vx + ax * dt, vy + ay * dt
        speed = math.sqrt(nvx * nvx + nvy * nvy)
        if speed > v0[i]:
            nvx, nvy = nvx * v0[i] / speed, nvy * v0[i] / speed
        out[i, 0], out[i, 1] = nvx, nvy
    return out


def test_pair_once_social_force_equals_the_full_double_loop_bit_for_bit():
    sim = Simulator(resolve_world("lobby"), SimConfig(), 0)
    g = sim.edge_grid
    params = crowd_params(sim.cfg.crowd)
    rng = np.random.default_rng(5)
    for n in (2, 17, 80):
        pos = rng.uniform([-12.0, -10.0], [12.0, 10.0], size=(n, 2))
        pos[1] = pos[0] + [0.2, 0.0]  # a close pair: the full interaction, not the cheap skip
        vel = rng.normal(0.0, 1.0, size=(n, 2))
        goal = rng.normal(size=(n, 2))
        goal /= np.hypot(goal[:, 0], goal[:, 1])[:, None]
        v0 = rng.uniform(0.8, 1.8, n)
        fast = social_force_velocities(
            pos, vel, goal, v0, np.array([1e3, 1e3]), np.zeros(2), 0.2, REACTIONS["invisible"],
            params, 0.05, g.origin, g.cell_size, g.shape[0], g.shape[1], g.starts, g.indices,
            g.edges, g.discs,
        )  # fmt: skip
        sums = _reference_social_sums(pos, vel, params)
        grid_args = (g.origin, g.cell_size, g.shape[0], g.shape[1], g.starts, g.indices,
                     g.edges, g.discs)  # fmt: skip
        slow = _reference_velocities(pos, vel, goal, v0, params, 0.05, sums, grid_args)
        assert fast.tobytes() == slow.tobytes()


def test_spawn_clearance_decides_exactly_as_numpy_signed_distance():
    sim = Simulator(resolve_world("lobby"), SimConfig(), 0)
    crowd, geometry = sim.crowd, sim.geometry
    rng = np.random.default_rng(2)
    points = rng.uniform([-16.0, -13.0], [16.0, 13.0], size=(4000, 2))
    exact = signed_distance(geometry, points)
    # thresholds equal to some points' own distance: only numpy's value can decide those
    for thr in (0.35, *exact[:60]):
        assert np.array_equal(crowd._clear_of_static(points, thr), exact > thr)


def test_tracks_kernel_matches_the_numpy_formula():
    sim = Simulator(resolve_world("lobby"), SimConfig(), 40)
    sim.reset(np.random.default_rng(0))
    for _ in range(5):
        sim.step((0.5, 0.3))
    tracks, mask = sim.pedestrian_tracks()
    c, s = math.cos(sim.robot.yaw), math.sin(sim.robot.yaw)
    d, v = sim.ped_pos - [sim.robot.x, sim.robot.y], sim.ped_vel
    rel = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)
    vel = np.stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1]], axis=1)
    dist = np.hypot(rel[:, 0], rel[:, 1])
    order = np.argsort(dist, kind="stable")
    order = order[dist[order] <= sim.cfg.tracking_radius][: sim.cfg.max_tracked]
    want = np.zeros_like(tracks)
    want[: len(order), :2], want[: len(order), 2:] = rel[order], vel[order]
    assert tracks.tobytes() == want.tobytes()
    assert mask.sum() == len(order)


def test_reused_pedestrian_bodies_simulate_like_fresh_ones():
    """set_pedestrians re-adds the previous crowd's bodies; a fresh simulator builds new ones.
    After a reset from the same random state both must step identically (contacts included)."""
    world = resolve_world("lobby")
    used = Simulator(world, SimConfig(), 55)
    used.reset(np.random.default_rng(1))
    for _ in range(80):  # a crowd in contact, with solver state on its bodies
        used.step((1.0, 0.5))
    fresh = Simulator(world, SimConfig(), 55)
    rng_a, rng_b = np.random.default_rng(9), np.random.default_rng(9)
    used.reset(rng_a)
    fresh.reset(rng_b)
    for _ in range(120):
        ea, eb = used.step((0.8, -0.4)), fresh.step((0.8, -0.4))
        assert ea == eb
    assert used.ped_pos.tobytes() == fresh.ped_pos.tobytes()
    assert used.ped_vel.tobytes() == fresh.ped_vel.tobytes()
    assert used.robot.pose.tobytes() == fresh.robot.pose.tobytes()
