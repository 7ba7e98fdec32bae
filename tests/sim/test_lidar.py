"""The culled numba lidar against a brute-force numpy ray caster on random scenes."""

import math

import numpy as np
import pytest

from crowdnav_bench.sim.config import LidarConfig
from crowdnav_bench.sim.lidar import Lidar
from crowdnav_bench.world.geometry import box_quad, static_geometry
from crowdnav_bench.world.schema import BoxObstacle, DiscObstacle, Extent, Pose, Wall, World


def brute_force(pose, edges, circles, cfg: LidarConfig) -> np.ndarray:
    """Every beam against every edge and circle; no culling, no back-face tricks."""
    angles = pose[2] + cfg.angle_min + np.arange(cfg.num_beams) * cfg.angle_increment
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)[:, None, :]  # B,1,2
    o = np.asarray(pose[:2])
    best = np.full(cfg.num_beams, np.inf)
    if len(edges):
        a, e = edges[None, :, :2], edges[None, :, 2:] - edges[None, :, :2]
        denom = d[..., 0] * e[..., 1] - d[..., 1] * e[..., 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((a[..., 0] - o[0]) * e[..., 1] - (a[..., 1] - o[1]) * e[..., 0]) / denom
            u = ((a[..., 0] - o[0]) * d[..., 1] - (a[..., 1] - o[1]) * d[..., 0]) / denom
        ok = (np.abs(denom) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
        best = np.minimum(best, np.where(ok, t, np.inf).min(axis=1))
    if len(circles):
        f = o[None, None, :] - circles[None, :, :2]
        b = (f * d).sum(-1)
        c = (f * f).sum(-1) - circles[None, :, 2] ** 2
        disc = b * b - c
        with np.errstate(invalid="ignore"):
            t = -b - np.sqrt(disc)
        ok = (disc >= 0) & (t > 0)
        best = np.minimum(best, np.where(ok, t, np.inf).min(axis=1))
    return np.clip(best, cfg.range_min, cfg.range_max)


def random_scene(rng):
    boxes = tuple(
        BoxObstacle(tuple(rng.uniform(-8, 8, 2)), tuple(rng.uniform(0.1, 3, 2)), rng.uniform(-3, 3))
        for _ in range(12)
    )
    discs = tuple(
        DiscObstacle(tuple(rng.uniform(-8, 8, 2)), rng.uniform(0.1, 1.0)) for _ in range(4)
    )
    walls = (Wall(((-10, -10), (10, -10), (10, 10), (-10, 10), (-10, -10)), 0.2),)
    world = World(
        name="random", extent=Extent(-11, 11, -11, 11), walls=walls, obstacles=boxes + discs,
        unmapped_obstacles=(), waypoints=(), groups=(), robot_start=Pose(0, 0), route=(),
        free_regions=(),
    )  # fmt: skip
    return static_geometry(world)


def free_pose(rng, geometry, agents):
    from crowdnav_bench.world.geometry import signed_distance

    while True:
        p = rng.uniform(-9, 9, 2)
        if signed_distance(geometry, p[None])[0] > 0.05 and (
            len(agents) == 0 or np.min(np.linalg.norm(agents - p, axis=1)) > 0.35
        ):
            return np.array([p[0], p[1], rng.uniform(-math.pi, math.pi)])


@pytest.mark.parametrize("seed", range(12))
def test_matches_brute_force_on_random_scenes(seed):
    rng = np.random.default_rng(seed)
    geometry = random_scene(rng)
    agents = rng.uniform(-9, 9, size=(30, 2))
    cfg = LidarConfig(range_max=12.0 if seed % 2 else 30.0)
    lidar = Lidar(cfg, geometry.edges, geometry.discs, agent_radius=0.3)
    circles = np.concatenate([geometry.discs, np.c_[agents, np.full(len(agents), 0.3)]])
    for _ in range(5):
        pose = free_pose(rng, geometry, agents)
        got = lidar.scan(pose, agents)
        want = brute_force(pose, geometry.edges, circles, cfg)
        np.testing.assert_allclose(got, want.astype(np.float32), rtol=1e-6, atol=1e-5)


def test_heading_at_the_wrap_and_empty_space():
    cfg = LidarConfig(range_max=30.0)
    quad = box_quad(BoxObstacle((-5.0, 0.0), (1.0, 4.0)))  # straddles the +-pi direction
    edges = np.concatenate([quad, np.roll(quad, -1, axis=0)], axis=1)
    for yaw in (0.0, math.pi, -math.pi + 1e-9, math.pi / 2):
        lidar = Lidar(cfg, edges, np.zeros((0, 3)), 0.3)
        got = lidar.scan(np.array([0.0, 0.0, yaw]), np.zeros((0, 2)))
        np.testing.assert_allclose(
            got, brute_force([0, 0, yaw], edges, np.zeros((0, 3)), cfg), atol=1e-5
        )
    empty = Lidar(cfg, np.zeros((0, 4)), np.zeros((0, 3)), 0.3).scan([0, 0, 0], np.zeros((0, 2)))
    assert np.all(empty == cfg.range_max)


def test_beam_geometry_and_noise_is_seeded():
    cfg = LidarConfig(noise_std=0.02)
    quad = box_quad(BoxObstacle((3.0, 0.0), (0.2, 20.0)))
    edges = np.concatenate([quad, np.roll(quad, -1, axis=0)], axis=1)
    lidar = Lidar(cfg, edges, np.zeros((0, 3)), 0.3)
    assert lidar.angles[0] == pytest.approx(-0.75 * math.pi)
    assert len(lidar.angles) == 1080
    clean = Lidar(LidarConfig(), edges, np.zeros((0, 3)), 0.3).scan([0, 0, 0], np.zeros((0, 2)))
    assert clean[540] == pytest.approx(2.9, abs=1e-5)  # straight ahead hits the near face
    a = lidar.scan([0, 0, 0], np.zeros((0, 2)), np.random.default_rng(3))
    b = lidar.scan([0, 0, 0], np.zeros((0, 2)), np.random.default_rng(3))
    assert np.array_equal(a, b) and not np.array_equal(a, clean)
