"""The classical baselines drive real envs: limits respected, obstacles avoided, goals reached."""

import dataclasses

import numpy as np
import pytest
from helpers import room

from crowdnav_bench.baselines.classical import DWAPlanner, PurePursuitPlanner, SocialForcePlanner
from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.world.schema import BoxObstacle, PedestrianGroup, Pose, Waypoint

PLANNERS = (PurePursuitPlanner, DWAPlanner, SocialForcePlanner)


def drive(env, planner, start, goal, steps=400, seed=0):
    obs, _ = env.reset(seed=seed, options={"start": start, "goal": goal})
    planner.reset({**env.env_info(), "seed": seed})
    prev, info = obs["velocity"].astype(float), {}
    dt, robot = env.cfg.control_period, env.cfg.robot
    for _ in range(steps):
        v, w = planner.act(obs)
        assert robot.v_min <= v <= robot.v_max and abs(w) <= robot.omega_max
        assert abs(v - prev[0]) <= robot.accel_max * dt + 1e-9  # within the smoother's limits
        assert abs(w - prev[1]) <= robot.alpha_max * dt + 1e-9
        obs, _, terminated, truncated, info = env.step((v, w))
        prev = obs["velocity"].astype(float)
        if terminated or truncated:
            break
    return info


@pytest.mark.parametrize("cls", PLANNERS)
def test_around_a_box_to_the_goal(cls):
    # A box on the straight line; the global plan goes around it, each planner must follow.
    world = room(size=10.0, obstacles=(BoxObstacle((5.0, 5.0), (2.0, 2.0)),), start=Pose(1.5, 1.5))
    env = CrowdNavEnv(world, num_pedestrians=0)
    info = drive(env, cls(), (1.5, 1.5, 0.0), (8.5, 8.5))
    assert info["outcome"] == "success", info["outcome"]


@pytest.mark.parametrize("cls", PLANNERS)
def test_an_unmapped_wall_ahead_stops_it_before_contact(cls):
    # changed_map: the obstacle is not in the plan, so the plan runs straight through it.
    world = room(size=10.0, start=Pose(1.5, 5.0))
    wall = BoxObstacle((6.0, 5.0), (0.4, 9.6))  # seals the room: the goal cannot be reached
    world = dataclasses.replace(world, unmapped_obstacles=(wall,))
    env = CrowdNavEnv(world, num_pedestrians=0, changed_map=True, time_limit=15.0)
    info = drive(env, cls(), (1.5, 5.0, 0.0), (8.5, 5.0), steps=200)
    assert info["outcome"] in ("timeout", None), info["outcome"]
    assert info["pose"][0] < 5.8 - 0.2  # stopped in front of the wall's face


@pytest.mark.parametrize("cls", (DWAPlanner, SocialForcePlanner))
def test_yields_to_a_pedestrian_walking_head_on(cls):
    world = room(
        size=12.0,
        waypoints=(Waypoint("w", 0.8, 6.0, 0.3), Waypoint("far", 0.8, 6.0, 0.3)),
        groups=(PedestrianGroup((10.0, 6.0), (0.0, 0.0), 1, ("w", "far")),),
        start=Pose(1.5, 6.0),
    )
    env = CrowdNavEnv(world, num_pedestrians=1, time_limit=40.0)
    info = drive(env, cls(), (1.5, 6.0, 0.0), (10.5, 6.0), steps=400)
    assert info["outcome"] == "success", info["outcome"]


def test_dwa_window_stays_inside_the_acceleration_limits():
    p = DWAPlanner()
    v, w = p.window(np.array([0.5, 0.0]))
    assert v.min() == pytest.approx(0.3) and v.max() == pytest.approx(0.7)
    assert w.min() == pytest.approx(-0.8) and w.max() == pytest.approx(0.8)
    pos, theta = p.rollout(np.array([1.0]), np.array([np.pi / 2]))
    # a quarter circle of radius 2/pi after one second
    assert pos[0, 4] == pytest.approx([2 / np.pi, 2 / np.pi]) and theta[0, 4] == pytest.approx(
        np.pi / 2
    )
