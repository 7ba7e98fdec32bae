"""The 20-goal protocol on constructed cases: outcomes, averages, the after-failure restart."""

import math

import numpy as np
import pytest

from crowdnav_bench.eval import RunSpec, iter_run
from crowdnav_bench.eval.metrics import TrialMeter

ROUTE = ((10.5, 10.5), (1.5, 10.5), (10.5, 1.5), (1.5, 1.5))  # conftest.crowd_room's route


class Scripted:
    """A planner driven by a function of (trial index, observation)."""

    name = "scripted"
    control_period = 0.1

    def __init__(self, policy):
        self.policy = policy
        self.trial = -1
        self.debug = {}
        self.seeds = []

    def reset(self, env_info):
        self.trial += 1
        self.seeds.append(env_info["seed"])
        assert env_info["lidar"]["num_beams"] == 1080

    def act(self, obs):
        return self.policy(self.trial, obs)


def go_to_goal(trial, obs):
    """Turn toward the goal, then drive at it (an empty room has nothing in the way)."""
    heading = math.atan2(obs["goal"][1], obs["goal"][0])
    return (max(0.0, math.cos(heading)) ** 4, 2.0 * heading)


def run(world, planner, goals=4, peds=0, time_limit=None, seed=0):
    spec = RunSpec(planner="scripted", world=world, peds=peds, seed=seed, goals=goals,
                   time_limit=time_limit)  # fmt: skip
    records = list(iter_run(spec, planner=planner))
    return records[:-1], records[-1]


def test_a_planner_that_reaches_every_goal(empty_world):
    trials, run_rec = run(empty_world, Scripted(go_to_goal))
    m = run_rec["metrics"]
    assert [t["outcome"] for t in trials] == ["success"] * 4
    assert m["success_rate"] == 1.0 and m["successes"] == 4
    assert m["avg_time"] == pytest.approx(np.mean([t["time"] for t in trials]), abs=1e-12)
    assert m["avg_path_length"] == pytest.approx(np.mean([t["path_length"] for t in trials]))
    assert m["avg_speed"] == pytest.approx(np.mean([t["path_length"] / t["time"] for t in trials]))
    # Success: the next trial starts where the robot stopped, not on the goal itself.
    for prev, nxt, goal in zip(trials, trials[1:], ROUTE, strict=False):
        assert nxt["start"] == prev["end"]
        assert 0 < math.dist(nxt["start"][:2], goal) <= 0.5
    legs = [math.dist((1.5, 1.5), ROUTE[0])] + [
        math.dist(a, b) for a, b in zip(ROUTE, ROUTE[1:], strict=False)
    ]
    for t, leg in zip(trials, legs, strict=True):  # nearly straight: the leg less the tolerance
        assert leg - 0.5 - 0.05 <= t["path_length"] <= leg + 0.3
    assert m["pedestrian_collisions"] == m["static_collisions"] == m["timeouts"] == 0
    assert m["min_pedestrian_distance"] is None and m["personal_space_time"] == 0


def test_a_planner_that_never_moves_times_out_and_restarts_at_each_goal(empty_world):
    trials, run_rec = run(empty_world, Scripted(lambda i, obs: (0.0, 0.0)), time_limit=3.0)
    m = run_rec["metrics"]
    assert [t["outcome"] for t in trials] == ["timeout"] * 4
    assert [t["time"] for t in trials] == [3.0] * 4
    assert m["success_rate"] == 0.0 and m["timeouts"] == 4
    assert m["avg_time"] is None and m["avg_path_length"] is None and m["avg_speed"] is None
    assert trials[0]["start"] == [1.5, 1.5, 0.0]
    for prev, nxt, goal in zip(trials, trials[1:], ROUTE, strict=False):
        assert nxt["start"][:2] == list(goal)  # put at the goal it failed to reach
        assert nxt["start"][2] == prev["end"][2]  # keeping its heading
        assert nxt["goal"] == list(ROUTE[ROUTE.index(goal) + 1])


def test_a_planner_that_always_collides(empty_world):
    trials, run_rec = run(empty_world, Scripted(lambda i, obs: (1.0, 0.0)))
    # From (1.5, 1.5) heading east it hits the east wall; every restart keeps heading east.
    assert [t["outcome"] for t in trials] == ["static_collision"] * 4
    m = run_rec["metrics"]
    assert m["success_rate"] == 0.0 and m["static_collisions"] == 4
    assert [t["start"][:2] for t in trials[1:]] == [list(g) for g in ROUTE[:3]]
    for t in trials:  # stopped at the wall of the 12 m room (inner face 11.9, radius 0.2)
        assert t["end"][0] == pytest.approx(11.7, abs=0.15)


def test_successes_and_failures_mixed_average_over_successes_only(empty_world):
    policy = Scripted(lambda i, obs: go_to_goal(i, obs) if i % 2 == 0 else (0.0, 0.0))
    trials, run_rec = run(empty_world, policy, time_limit=25.0)
    assert [t["outcome"] for t in trials] == ["success", "timeout", "success", "timeout"]
    m = run_rec["metrics"]
    assert m["success_rate"] == 0.5
    assert m["avg_time"] == pytest.approx((trials[0]["time"] + trials[2]["time"]) / 2)
    assert trials[2]["start"][:2] == list(ROUTE[1])
    assert trials[3]["start"][:2] != list(ROUTE[2])


def test_a_planner_that_raises_or_returns_nan_fails_only_that_trial(empty_world):
    def policy(i, obs):
        if i == 1:
            raise RuntimeError("boom in trial 1")
        if i == 2:
            return (float("nan"), 0.0)
        return go_to_goal(i, obs)

    trials, run_rec = run(empty_world, Scripted(policy))
    assert [t["outcome"] for t in trials] == [
        "success",
        "planner_error",
        "planner_error",
        "success",
    ]
    assert "RuntimeError: boom in trial 1" in trials[1]["reason"]
    assert "non-finite" in trials[2]["reason"] and "nan" in trials[2]["reason"]
    assert run_rec["metrics"]["planner_errors"] == 2
    assert trials[3]["start"][:2] == list(ROUTE[2])  # restarted at the goal it failed


def test_reset_raising_and_a_wrong_shape_also_fail_their_trial(empty_world):
    class Broken(Scripted):
        def reset(self, env_info):
            super().reset(env_info)
            if self.trial == 0:
                raise ValueError("no weights")

    trials, _ = run(empty_world, Broken(lambda i, obs: (0.5, 0.0, 0.0)), goals=2)
    assert trials[0]["outcome"] == "planner_error" and "no weights" in trials[0]["reason"]
    assert trials[1]["outcome"] == "planner_error" and "shape (3,)" in trials[1]["reason"]


def test_a_run_repeats_bit_for_bit_and_seeds_each_trial(crowd_world):
    from crowdnav_bench.baselines.classical import DWAPlanner

    first = run(crowd_world, DWAPlanner(), goals=2, peds=6, seed=3)
    second = run(crowd_world, DWAPlanner(), goals=2, peds=6, seed=3)
    strip = [{k: v for k, v in t.items() if k != "compute_us"} for t in first[0]]
    assert strip == [{k: v for k, v in t.items() if k != "compute_us"} for t in second[0]]
    assert first[1]["metrics"] == second[1]["metrics"]
    planner = Scripted(go_to_goal)
    run(crowd_world, planner, goals=3, peds=2, seed=3)
    assert len(set(planner.seeds)) == 3


def test_path_irregularity_and_personal_space():
    meter = TrialMeter((0.0, 0.0, 0.0), (2.0, 0.0), 0.1)
    meter.step(np.array([1.0, 0.0, math.pi / 2]), 2.0, 0.001)  # a needless quarter turn
    meter.step(np.array([2.0, 0.0, 0.0]), 1.0, 0.001)  # and back; 1.0 m < 1.2 m counts
    rec = meter.record("success", 0.2, None)
    assert rec["path_irregularity"] == pytest.approx(math.pi / 2)  # pi rad over 2 m
    assert rec["personal_space_time"] == pytest.approx(0.1)
    assert rec["min_pedestrian_distance"] == 1.0 and rec["compute_us"] == [1000, 1000]


def test_restart_wait_copes_with_a_robot_outside_the_extent():
    """A robot that failed outside the world's extent (open imported scenarios have no walls
    around them) has no plan to its restart spot: it waits parked at the spot instead."""
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
    from crowdnav_bench.eval.protocol import wait_until_clear
    from crowdnav_bench.sim.global_planner import NoPathError
    from crowdnav_bench.world.schema import Pose

    env = CrowdNavEnv(world="lobby", num_pedestrians=5)
    route = env.world.route
    env.reset(seed=0, options={"start": (*route[0], 0.0), "goal": route[1]})
    e = env.world.extent
    env.sim.place_robot(Pose(e.xmax + 2.0, e.ymin - 2.0, 0.0))
    with pytest.raises(NoPathError):  # what the wait's plain reset used to end the run with
        env.reset(options={"goal": route[1], "keep_crowd": True})
    spot = (*route[1], 0.5)
    wait_until_clear(env, spot)
    assert (env.sim.robot.x, env.sim.robot.y) == route[1]
    assert env.sim.robot.yaw == 0.5
