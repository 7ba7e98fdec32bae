"""Perception levels (docs/perception.md) on constructed scenes: who the lidar sees is who is
tracked; the noisy tracker's noise is seeded; the default level is the old ground truth."""

import math

import numpy as np
import pytest
from helpers import room

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.sim.config import LidarConfig, PerceptionConfig, SimConfig, replace_nested
from crowdnav_bench.sim.lidar import Lidar, cast_scan
from crowdnav_bench.sim.perception import Tracker
from crowdnav_bench.sim.scan_tracker import ScanTracker
from crowdnav_bench.world.geometry import static_geometry
from crowdnav_bench.world.schema import Wall

ROBOT = (0.0, 0.0, 0.0)  # at the origin, facing +x


def lidar(walls=()):
    """The benchmark's lidar in an open scene with the given walls (0.3 m people)."""
    geometry = static_geometry(room(size=40.0, walls=walls)) if walls else None
    edges = geometry.edges if geometry is not None else np.zeros((0, 4))
    discs = geometry.discs if geometry is not None else np.zeros((0, 3))
    return Lidar(LidarConfig(), edges, discs, 0.3)


def tracked(people, walls=(), robot=ROBOT, **settings):
    """Which people (rows of ``people``) a visible tracker reports from one scan."""
    pos = np.array(people, dtype=float).reshape(-1, 2)
    scanner = lidar(walls)
    _, hits = scanner.scan_hits(robot, pos)
    tracker = Tracker(PerceptionConfig(mode="visible", **settings), 15.0, 32)
    tracks, mask = tracker.observe(0.0, robot, pos, np.zeros_like(pos), hits)
    seen = set()
    for row in tracks[mask > 0]:  # back from the robot frame to the person it is
        c, s = math.cos(robot[2]), math.sin(robot[2])
        x, y = robot[0] + c * row[0] - s * row[1], robot[1] + s * row[0] + c * row[1]
        seen.add(int(np.argmin(np.hypot(pos[:, 0] - x, pos[:, 1] - y))))
    return seen


def test_scan_hits_returns_the_scan_s_own_ranges():
    scanner = lidar(walls=(Wall(((3.0, -1.0), (3.0, 1.0)), 0.2),))
    people = np.array([[2.0, 2.0], [5.0, -3.0], [-1.0, 0.5], [2.5, 0.0]])
    for pose in ((0.0, 0.0, 0.0), (1.0, -2.0, 2.5), (20.0, 20.0, -1.0)):
        ranges, hits = scanner.scan_hits(pose, people)
        plain = cast_scan(np.array(pose), scanner.edges, scanner.discs, people, 0.3,
                          scanner._sensor_dirs, scanner.cfg.angle_min, scanner.cfg.angle_increment,
                          scanner.cfg.range_min, scanner.cfg.range_max)  # fmt: skip
        assert ranges.tobytes() == scanner.scan(pose, people).tobytes()
        assert ranges.tobytes() == plain.astype(np.float32).tobytes()
        assert set(np.unique(hits)) <= {-1, 0, 1, 2, 3}


def test_a_person_in_the_open_is_tracked():
    assert tracked([(5.0, 0.0)]) == {0}
    assert tracked([(0.0, 6.0)]) == {0}  # 90 degrees left: inside the 270-degree field


def test_a_person_behind_a_wall_is_not_tracked():
    wall = Wall(((3.0, -1.5), (3.0, 1.5)), 0.2)
    assert tracked([(6.0, 0.0), (0.0, 6.0)], walls=(wall,)) == {1}


def test_a_person_behind_another_person_is_not_tracked():
    assert tracked([(4.0, 0.0), (8.0, 0.0)]) == {0}
    # mostly hidden: 4 of its beams pass the first person, enough for 3, not for 5
    assert tracked([(4.0, 0.0), (8.0, 0.45)]) == {0, 1}
    assert tracked([(4.0, 0.0), (8.0, 0.45)], min_beams=5) == {0}


def test_a_person_behind_the_robot_or_beyond_the_radius_is_not_tracked():
    assert tracked([(-5.0, 0.0)]) == set()  # in the 90 degrees behind the lidar
    assert tracked([(16.0, 0.0)]) == set()  # beyond the 15 m tracking radius
    assert tracked([(14.0, 0.0)]) == {0}


def test_a_track_keeps_its_id_only_within_the_gap():
    tracker = Tracker(PerceptionConfig(mode="visible", track_gap=0.5), 15.0, 32)
    scanner = lidar()
    open_, hidden = np.array([[5.0, 0.0], [5.0, 3.0]]), np.array([[5.0, 0.0], [10.0, 0.0]])

    def frame(t, pos):
        _, hits = scanner.scan_hits(ROBOT, pos)
        tracker.observe(t, ROBOT, pos, np.zeros_like(pos), hits)
        return tracker.ids[tracker.ids >= 0].tolist()

    first = frame(0.0, open_)
    assert len(first) == 2
    person_b = tracker.track_of[1]
    for t in (0.1, 0.2, 0.3, 0.4):  # person b behind person a for 0.4 s
        assert frame(t, hidden) == [tracker.track_of[0]]
    frame(0.5, open_)
    assert tracker.track_of[1] == person_b  # back within 0.5 s: the same track
    for t in (0.6, 0.7, 0.8, 0.9, 1.0, 1.1):  # hidden for 0.6 s
        frame(t, hidden)
    frame(1.2, open_)
    assert tracker.track_of[1] != person_b  # back after 0.7 s without a detection: a new one


def noisy_rollout(seed, steps=40, **perception):
    cfg = {"perception": {"mode": "noisy", **perception}}
    env = CrowdNavEnv(world="lobby", num_pedestrians=55, sim_config=cfg)
    obs, _ = env.reset(seed=seed)
    frames = []
    for _ in range(steps):
        frames.append((obs["pedestrians"].copy(), obs["pedestrians_mask"].copy(),
                       env.track_ids.copy()))  # fmt: skip
        obs, *_ = env.step((0.3, 0.1))
    return frames


def same(a, b):
    return all(x.tobytes() == y.tobytes() for fa, fb in zip(a, b, strict=True)
               for x, y in zip(fa, fb, strict=True))  # fmt: skip


def test_the_noise_is_seeded_and_repeats():
    first, again, other = noisy_rollout(5), noisy_rollout(5), noisy_rollout(6)
    assert same(first, again)
    assert not same(first, other)


def test_noisy_tracks_are_the_visible_ones_moved_missed_and_lagging():
    """With noise switched off, noisy reports visible's people at their true places; with it,
    positions scatter by about position_std and some people are missed."""
    calm = noisy_rollout(5, miss_rate=0.0, switch_rate=0.0, position_std=0.0, steps=20)
    env = CrowdNavEnv(world="lobby", num_pedestrians=55,
                      sim_config={"perception": {"mode": "visible"}})  # fmt: skip
    obs, _ = env.reset(seed=5)
    for k in range(20):
        tracks, mask, _ = calm[k]
        assert obs["pedestrians_mask"].tobytes() == mask.tobytes()
        assert np.array_equal(obs["pedestrians"][:, :2], tracks[:, :2])
        obs, *_ = env.step((0.3, 0.1))
    noisy = noisy_rollout(5, steps=20)
    visible_count = sum(f[1].sum() for f in calm)
    noisy_count = sum(f[1].sum() for f in noisy)
    assert 0.75 * visible_count < noisy_count < 0.97 * visible_count  # 10 % missed


def test_fitted_velocity_lags_a_turn():
    """A track's velocity is the slope over its last frames: right for a straight walk, late
    after a change of direction."""
    tracker = Tracker(PerceptionConfig(mode="noisy", position_std=0.0, miss_rate=0.0,
                                       switch_rate=0.0, velocity_window=5), 15.0, 32)  # fmt: skip
    tracker.reset(np.random.default_rng(0))
    scanner = lidar()
    vel = []
    for k in range(10):
        t = round(0.1 * k, 9)
        y = 0.1 * k if k <= 5 else 0.5 - 0.1 * (k - 5)  # up at 1 m/s, then down at 1 m/s
        pos = np.array([[5.0, y]])
        _, hits = scanner.scan_hits(ROBOT, pos)
        tracks, _ = tracker.observe(t, ROBOT, pos, np.zeros_like(pos), hits)
        vel.append(float(tracks[0, 3]))
    assert vel[0] == 0.0 and vel[4] == pytest.approx(1.0) and vel[5] == pytest.approx(1.0)
    assert 0.0 < vel[6] < 1.0  # one frame after the turn: still going up
    assert vel[9] == pytest.approx(-1.0)


def test_ground_truth_is_the_default_and_the_old_tracks():
    env = CrowdNavEnv(world="lobby", num_pedestrians=55)
    assert env.cfg.perception.mode == "ground_truth" and env.tracker is None
    obs, _ = env.reset(seed=2)
    tracks, mask = env.sim.pedestrian_tracks()
    vel = tracks[:, 2:]
    np.clip(vel, -5.0, 5.0, out=vel)
    assert obs["pedestrians"].tobytes() == tracks.tobytes()
    assert obs["pedestrians_mask"].tobytes() == mask.tobytes()


def test_visible_tracks_fewer_people_than_ground_truth_in_lobby():
    counts = {}
    for mode in ("ground_truth", "visible"):
        env = CrowdNavEnv(world="lobby", num_pedestrians=55,
                          sim_config={"perception": {"mode": mode}})  # fmt: skip
        obs, _ = env.reset(seed=1)
        total = 0.0
        for _ in range(30):
            total += obs["pedestrians_mask"].sum()
            obs, *_ = env.step((0.3, 0.0))
        counts[mode] = total / 30
    assert counts["visible"] < 0.7 * counts["ground_truth"]


@pytest.mark.parametrize(
    ("setting", "value", "message"),
    [
        ("mode", "foggy", "perception.mode must be one of ground_truth, visible, noisy"),
        ("min_beams", 0, "perception.min_beams must be >= 1"),
        ("miss_rate", 1.0, "perception.miss_rate must be 0 <= rate < 1"),
        ("velocity_window", 1, "perception.velocity_window must be 2..100"),
        ("position_std", -0.1, "perception.position_std must be 0..5 m"),
    ],
)
def test_bad_perception_settings_are_named(setting, value, message):
    with pytest.raises(ValueError, match=message):
        replace_nested(SimConfig(), perception={setting: value})


# ----------------------------------------------------------------------------- from_scan
def scan_scene(people, walls=(), robot=(2.0, 10.0, 0.0), obstacles=()):
    """A 20 m room with the given inner walls, the scan of ``people`` from ``robot``, and a
    from_scan tracker on the room's map."""
    world = room(size=20.0, walls=walls, obstacles=obstacles)
    geometry = static_geometry(world, include_unmapped=True)
    scanner = Lidar(LidarConfig(), geometry.edges, geometry.discs, 0.3)
    pos = np.array(people, dtype=float).reshape(-1, 2)
    tracker = ScanTracker(PerceptionConfig(mode="from_scan"), LidarConfig(), world, 0.3, 15.0, 32)
    return tracker, scanner.scan(robot, pos), robot


def world_rows(tracks, mask, robot):
    c, s = math.cos(robot[2]), math.sin(robot[2])
    return [(robot[0] + c * x - s * y, robot[1] + s * x + c * y) for x, y, *_ in tracks[mask > 0]]


def test_from_scan_finds_a_person_in_the_open_and_no_one_in_the_walls():
    tracker, ranges, robot = scan_scene([(8.0, 10.0)])
    found = world_rows(*tracker.observe(0.0, robot, ranges), robot)
    assert len(found) == 1 and math.dist(found[0], (8.0, 10.0)) < 0.02
    tracker, ranges, robot = scan_scene([])  # walls all round, inside the 15 m radius
    assert world_rows(*tracker.observe(0.0, robot, ranges), robot) == []


def test_from_scan_misses_the_hidden_and_separates_neighbours():
    wall = Wall(((6.0, 8.5), (6.0, 11.5)), 0.2)
    tracker, ranges, robot = scan_scene([(9.0, 10.0), (5.0, 14.0)], walls=(wall,))
    found = world_rows(*tracker.observe(0.0, robot, ranges), robot)
    assert len(found) == 1 and math.dist(found[0], (5.0, 14.0)) < 0.05
    tracker, ranges, robot = scan_scene([(8.0, 9.2), (8.0, 10.8)])  # 1.6 m apart
    found = sorted(world_rows(*tracker.observe(0.0, robot, ranges), robot))
    assert len(found) == 2 and math.dist(found[0], (8.0, 9.2)) < 0.05


def test_from_scan_tracks_keep_their_ids_and_fit_velocities():
    world = room(size=20.0)
    geometry = static_geometry(world)
    scanner = Lidar(LidarConfig(), geometry.edges, geometry.discs, 0.3)
    tracker = ScanTracker(PerceptionConfig(mode="from_scan"), LidarConfig(), world, 0.3, 15.0, 32)
    robot, ids, vel = (2.0, 10.0, 0.0), [], []
    for k in range(8):
        t = round(0.1 * k, 9)
        person = np.array([[8.0, 8.0 + 1.0 * t]])  # walking +y at 1 m/s
        if k in (4, 5):  # gone for two frames (0.2 s, within the 0.5 s gap)
            person = np.zeros((0, 2))
        tracks, mask = tracker.observe(t, robot, scanner.scan(robot, person))
        ids.append(int(tracker.ids[0]))
        vel.append(float(tracks[0, 3]) if mask[0] else None)
    assert ids[:4] == [0, 0, 0, 0] and ids[4:6] == [-1, -1] and ids[6:] == [0, 0]
    assert vel[3] == pytest.approx(1.0, abs=0.05) and vel[7] == pytest.approx(1.0, abs=0.05)


def test_from_scan_in_the_env_tracks_people_and_repeats():
    def rollout():
        env = CrowdNavEnv(world="lobby", num_pedestrians=55,
                          sim_config={"perception": {"mode": "from_scan"}})  # fmt: skip
        obs, _ = env.reset(seed=4)
        out = []
        for _ in range(20):
            out.append(obs["pedestrians"].tobytes() + obs["pedestrians_mask"].tobytes())
            obs, *_ = env.step((0.3, 0.0))
        return out, env

    first, env = rollout()
    assert first == rollout()[0]
    assert isinstance(env.tracker, ScanTracker) and sum(env.track_ids >= 0) > 0
