"""The Gymnasium env: API conformance, determinism, options, bad input, rendering."""

import multiprocessing as mp
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from helpers import check_env_both, rollout_digest

import crowdnav_bench
from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.world.geometry import signed_distance, static_geometry

ROOT = Path(__file__).resolve().parents[2]  # the repository root: subprocesses start there
IDS = crowdnav_bench.ALL_ENV_IDS  # the standard v0 and the v1 of the earlier stored results
WORLDS = ("Lobby", "Cumberland", "Freiburg", "Autolab", "Square", "Hospital")


def test_all_six_ids_registered_on_import_without_torch():
    assert set(crowdnav_bench.ENV_IDS) == {f"CrowdNav-{w}-v0" for w in WORLDS}
    assert set(IDS) == {f"CrowdNav-{w}-v{n}" for w in WORLDS for n in (0, 1)}
    code = "import sys, crowdnav_bench; assert 'torch' not in sys.modules; print('ok')"
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "ok"


def test_make_with_module_prefix_in_a_fresh_interpreter():
    code = (
        "import gymnasium as gym; env = gym.make('crowdnav_bench:CrowdNav-Lobby-v0');"
        "obs, _ = env.reset(seed=0); print(obs['scan'].shape)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "(1080,)"


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_and_sb3_env_checkers(env_id):
    check_env_both(env_id)


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_rollout_is_bit_identical(env_id):
    assert rollout_digest(env_id) == rollout_digest(env_id)


def test_same_seed_in_a_worker_process_is_bit_identical():
    here = [rollout_digest(i) for i in IDS]
    with mp.get_context("spawn").Pool(1) as pool:
        there = pool.map(rollout_digest, IDS)
    assert here == there


def test_different_seeds_give_different_crowds():
    a, b = gym.make(IDS[0]), gym.make(IDS[0])
    a.reset(seed=1)
    b.reset(seed=2)
    assert not np.array_equal(a.unwrapped.sim.ped_pos, b.unwrapped.sim.ped_pos)


def test_reset_options_start_goal_and_keep_crowd():
    env = CrowdNavEnv("lobby", num_pedestrians=20)
    world = env.world
    start, goal = world.route[0], world.route[1]
    obs, info = env.reset(seed=0, options={"start": (*start, 0.5), "goal": goal})
    assert np.allclose(info["pose"], [*start, 0.5])
    assert np.allclose(info["goal_world"], goal)
    for _ in range(10):
        env.step((0.0, 0.0))
    crowd_before = env.sim.ped_pos.copy()
    sim_time = env.sim.time
    obs, info = env.reset(options={"goal": world.route[2], "keep_crowd": True})
    assert np.array_equal(env.sim.ped_pos, crowd_before)  # the crowd was not respawned
    assert env.sim.time == sim_time and info["trial_time"] == 0.0
    # The goal in the observation is the world goal seen from the robot.
    x, y, yaw = info["pose"]
    gx, gy = np.subtract(world.route[2], (x, y))
    assert np.allclose(
        obs["goal"],
        [np.cos(yaw) * gx + np.sin(yaw) * gy, -np.sin(yaw) * gx + np.cos(yaw) * gy],
        atol=1e-4,
    )


def test_random_start_goal_pairs_are_free_and_planned():
    env = CrowdNavEnv("cumberland", num_pedestrians=10)
    geometry = static_geometry(env.world)
    for seed in range(5):
        _, info = env.reset(seed=seed)
        pts = np.array([info["pose"][:2], info["goal_world"]])
        assert (signed_distance(geometry, pts) > env.cfg.robot.radius).all()
        assert 4.0 <= np.hypot(*(pts[1] - pts[0])) <= 20.0
        assert len(env.global_path) >= 2


@pytest.mark.parametrize("bad", [(np.nan, 0.0), (0.5, np.inf), (1.0,), "fast"])
def test_bad_actions_raise_a_clear_error(bad):
    env = CrowdNavEnv("lobby", num_pedestrians=5)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="command"):
        env.step(bad)


def test_out_of_range_actions_are_clipped_to_the_robot_limits():
    env = CrowdNavEnv("lobby", num_pedestrians=0)
    env.reset(seed=0)
    for _ in range(30):
        obs, *_ = env.step((50.0, -50.0))
    assert obs["velocity"][0] == pytest.approx(1.0) and obs["velocity"][1] == pytest.approx(-2.0)


def test_bad_arguments_name_what_is_wrong(tmp_path):
    with pytest.raises(ValueError, match="unknown reset option"):
        CrowdNavEnv("lobby", num_pedestrians=0).reset(seed=0, options={"goal_xy": (1, 1)})
    with pytest.raises(ValueError, match="num_pedestrians"):
        CrowdNavEnv("lobby", num_pedestrians=-3)
    with pytest.raises(ValueError, match="no setting 'lidar_beams'"):
        CrowdNavEnv("lobby", sim_config={"lidar_beams": 10})
    with pytest.raises(ValueError, match="built-in"):
        CrowdNavEnv("atlantis")
    with pytest.raises(ValueError, match="whole multiple"):
        CrowdNavEnv("lobby", control_period=0.03)


def test_user_world_file_and_control_period(tmp_path):
    from crowdnav_bench.world.loader import load_world, save_world

    path = save_world(load_world("square"), tmp_path / "my_square.yaml")
    env = CrowdNavEnv(str(path), num_pedestrians=10, control_period=0.05)
    obs, info = env.reset(seed=0)
    env.step((0.5, 0.0))
    assert env.sim.time == pytest.approx(0.05)
    assert env.world.name == load_world("square").name


def test_no_global_plan_is_the_straight_line():
    env = CrowdNavEnv("lobby", num_pedestrians=0, global_plan=False)
    _, info = env.reset(seed=0, options={"goal": env.world.route[0]})
    assert len(env.global_path) == 2
    assert np.allclose(env.global_path[-1], env.world.route[0])


def test_changed_map_obstacles_are_sensed_but_not_planned_around():
    plain = CrowdNavEnv("square", num_pedestrians=0)
    changed = CrowdNavEnv("square", num_pedestrians=0, changed_map=True)
    assert changed.world.unmapped_obstacles, "square must have unmapped obstacles"
    assert len(changed.sim.geometry.edges) + len(changed.sim.geometry.discs) > len(
        plain.sim.geometry.edges
    ) + len(plain.sim.geometry.discs)
    opts = {"start": (*plain.world.route[0], 0.0), "goal": plain.world.route[1]}
    plain.reset(seed=0, options=opts)
    changed.reset(seed=0, options=opts)
    assert np.array_equal(plain.global_path, changed.global_path)


def test_render_rgb_array_and_vector_env():
    env = CrowdNavEnv("hospital", num_pedestrians=10, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0  # something was drawn
    vec = gym.make_vec(
        "CrowdNav-Lobby-v1", num_envs=2, vectorization_mode="sync", num_pedestrians=5
    )
    obs, _ = vec.reset(seed=0)
    assert obs["scan"].shape == (2, 1080)
    obs, *_ = vec.step(np.zeros((2, 2), dtype=np.float32))
    vec.close()
