"""Edge-case observations fed to every planner that needs no training of its own.

Each planner is made by name through the registry and reset with the env_info the evaluator
gives (``env.env_info()`` plus a seed, from an env at the planner's control period). Every
observation below must give a finite (v, omega) of shape (2,) inside the robot's limits, also
on the calls after it (planners keep warm starts and scan histories), and again once the
observation is normal.
"""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import crowdnav_bench  # noqa: F401 - registers the env ids
from crowdnav_bench.planning import make_planner

PLANNERS = ["pure_pursuit", "dwa", "social_force", "priest", "drl_vo"]
CALLS = 3  # consecutive calls on the same edge case


@functools.cache
def _setup(name: str):
    """(planner, env_info, a real observation, robot limits) for one planner."""
    if name == "drl_vo":
        pytest.importorskip("torch")
        pytest.importorskip("stable_baselines3")
    planner = make_planner(name)
    env = gym.make("CrowdNav-Lobby-v1", num_pedestrians=3, control_period=planner.control_period)
    obs, _ = env.reset(seed=0)
    for _ in range(3):  # moving, with a velocity and a scan history
        obs, *_ = env.step((0.5, 0.2))
    core = env.unwrapped
    info = {**core.env_info(), "seed": 0}
    robot = core.cfg.robot
    spaces = core.observation_space
    env.close()
    return planner, info, obs, robot, spaces


def _assert_command(action, robot) -> None:
    a = np.asarray(action, dtype=np.float64)
    assert a.shape == (2,), a
    assert np.isfinite(a).all(), a
    assert robot.v_min - 1e-9 <= a[0] <= robot.v_max + 1e-9, a
    assert abs(a[1]) <= robot.omega_max + 1e-9, a


def _crowd(n: int, seed: int = 0, spread: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """`n` valid tracks, all within `spread` metres of the robot, walking in all directions."""
    rng = np.random.default_rng(seed)
    peds = np.concatenate(
        [rng.uniform(-spread, spread, (n, 2)), rng.uniform(-1.5, 1.5, (n, 2))], axis=1
    )
    return peds.astype(np.float32), np.ones(n, np.float32)


def _edit(obs: dict, case: str, spaces) -> dict:
    o = {k: np.array(v, copy=True) for k, v in obs.items()}
    scan_max = float(spaces["scan"].high[0])
    rows = spaces["pedestrians"].shape[0]
    if case == "scan_all_max":
        o["scan"][:] = scan_max
    elif case == "scan_all_min":
        o["scan"][:] = 0.1  # the lidar's range_min: touching the robot on every side
    elif case == "scan_all_zero":
        o["scan"][:] = 0.0
    elif case == "scan_some_nan":
        o["scan"][::7] = np.nan
    elif case == "scan_all_nan":
        o["scan"][:] = np.nan
    elif case == "scan_some_inf":
        o["scan"][1::5] = np.inf
    elif case == "no_pedestrians":
        o["pedestrians"][:] = 0.0
        o["pedestrians_mask"][:] = 0.0
    elif case == "full_crowd_close":  # every row of the fixed-size array valid, within 1 m
        o["pedestrians"], o["pedestrians_mask"] = _crowd(rows)
    elif case == "crowd_of_128":  # more rows than the space has: nothing may assume the count
        o["pedestrians"], o["pedestrians_mask"] = _crowd(128)
    elif case == "pedestrian_on_robot":
        o["pedestrians"][:] = 0.0
        o["pedestrians_mask"][:] = 0.0
        o["pedestrians_mask"][0] = 1.0
    elif case == "pedestrian_on_robot_moving":
        o["pedestrians"][:] = 0.0
        o["pedestrians"][0, 2:] = (1.0, 0.0)
        o["pedestrians_mask"][:] = 0.0
        o["pedestrians_mask"][0] = 1.0
    elif case == "crowd_on_robot":  # all rows at the robot's centre
        o["pedestrians"][:] = 0.0
        o["pedestrians_mask"][:] = 1.0
    elif case == "masked_rows_hold_nan":  # invalid rows may hold anything
        o["pedestrians"][:] = np.nan
        o["pedestrians_mask"][:] = 0.0
    elif case == "valid_row_holds_nan":  # a broken track
        o["pedestrians"], o["pedestrians_mask"] = _crowd(rows)
        o["pedestrians"][0] = np.nan
    elif case in ("valid_row_nan_velocity", "valid_row_inf_velocity"):  # a track 1 m ahead
        bad = np.nan if case == "valid_row_nan_velocity" else np.inf
        o["pedestrians"][:] = 0.0
        o["pedestrians_mask"][:] = 0.0
        o["pedestrians"][0] = (1.0, 0.0, bad, -bad)
        o["pedestrians_mask"][0] = 1.0
    elif case == "velocity_nan":
        o["velocity"][:] = np.nan
    elif case == "goal_reached":
        o["goal"][:] = 0.0
        o["path"][:] = 0.0
    elif case == "goal_behind":
        o["goal"][:] = (-5.0, 0.0)
        o["path"][:] = np.linspace((0.0, 0.0), (-5.0, 0.0), len(o["path"]))
    elif case == "goal_at_space_edge":
        o["goal"][:] = spaces["goal"].high
        o["path"][:] = spaces["path"].high
    else:
        raise AssertionError(case)
    return o


CASES = [
    "scan_all_max",
    "scan_all_min",
    "scan_all_zero",
    "scan_some_nan",
    "scan_all_nan",
    "scan_some_inf",
    "no_pedestrians",
    "full_crowd_close",
    "crowd_of_128",
    "pedestrian_on_robot",
    "pedestrian_on_robot_moving",
    "crowd_on_robot",
    "masked_rows_hold_nan",
    "valid_row_holds_nan",
    "valid_row_nan_velocity",
    "valid_row_inf_velocity",
    "velocity_nan",
    "goal_reached",
    "goal_behind",
    "goal_at_space_edge",
]


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("name", PLANNERS)
def test_edge_case_observation_gives_a_valid_command(name, case):
    planner, info, obs, robot, spaces = _setup(name)
    planner.reset(info)
    planner.act(obs)  # a normal step first, so the edge case lands on a warm planner
    bad = _edit(obs, case, spaces)
    for _ in range(CALLS):
        _assert_command(planner.act(bad), robot)
    _assert_command(planner.act(obs), robot)  # and it recovers


def test_full_crowd_case_fills_the_observation_space():
    # The observation space fixes the number of rows; the "full" case uses every one.
    _, _, obs, _, spaces = _setup("pure_pursuit")
    full = _edit(obs, "full_crowd_close", spaces)
    assert full["pedestrians"].shape == spaces["pedestrians"].shape
    assert full["pedestrians_mask"].all()
    assert spaces["pedestrians"].contains(full["pedestrians"])
    assert (np.hypot(*full["pedestrians"][:, :2].T) <= np.sqrt(2)).all()


@pytest.mark.parametrize("name", ["social_force", "drl_vo"])
def test_a_broken_track_is_ignored(name):
    # A valid-flagged row holding NaN made social_force's command NaN and drl_vo's network
    # raise; now the row is dropped, so the command equals the one for the crowd without it.
    planner, info, obs, robot, spaces = _setup(name)
    broken = _edit(obs, "valid_row_holds_nan", spaces)
    without = {**broken, "pedestrians_mask": broken["pedestrians_mask"].copy()}
    without["pedestrians_mask"][0] = 0.0
    planner.reset(info)
    a = planner.act(broken)
    planner.reset(info)
    b = planner.act(without)
    np.testing.assert_array_equal(a, b)


_SCAN_VALUES = st.sampled_from([0.0, 0.1, 0.2, 0.5, 3.0, 29.9, 30.0, np.nan, np.inf, -1.0])


@st.composite
def _random_obs(draw, base: dict, spaces) -> dict:
    o = {k: np.array(v, copy=True) for k, v in base.items()}
    n = len(o["scan"])
    # A few runs of extreme values over a real scan.
    for _ in range(draw(st.integers(0, 4))):
        start = draw(st.integers(0, n - 1))
        o["scan"][start : start + draw(st.integers(1, n))] = draw(_SCAN_VALUES)
    rows = spaces["pedestrians"].shape[0]
    k = draw(st.integers(0, rows))
    coord = st.floats(-15.0, 15.0, allow_nan=False, width=32)
    speed = st.floats(-5.0, 5.0, allow_nan=False, width=32)
    o["pedestrians"][:] = 0.0
    o["pedestrians_mask"][:] = 0.0
    for i in range(k):
        o["pedestrians"][i] = [draw(coord), draw(coord), draw(speed), draw(speed)]
        o["pedestrians_mask"][i] = 1.0
    lim = float(spaces["goal"].high[0])
    goal = st.floats(-lim, lim, allow_nan=False, width=32)
    o["goal"][:] = [draw(goal), draw(goal)]
    if draw(st.booleans()):  # a straight path to the goal, as with global_plan=False
        o["path"][:] = np.linspace(o["goal"] / len(o["path"]), o["goal"], len(o["path"]))
    vel = spaces["velocity"]
    o["velocity"][:] = [
        draw(st.floats(float(vel.low[0]), float(vel.high[0]), width=32)),
        draw(st.floats(float(vel.low[1]), float(vel.high[1]), width=32)),
    ]
    return o


@pytest.mark.parametrize("name", PLANNERS)
def test_random_extreme_observations_give_valid_commands(name):
    planner, info, obs, robot, spaces = _setup(name)

    @settings(
        max_examples=60,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )
    @given(_random_obs(obs, spaces))
    def check(o):
        planner.reset(info)
        _assert_command(planner.act(o), robot)
        _assert_command(planner.act(o), robot)

    check()
