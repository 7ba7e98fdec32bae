"""Bad actions given to ``CrowdNav-Lobby-v1``: clipped when finite, refused otherwise.

A refused action must raise a ValueError that names the action before anything moves, so the
episode can go on exactly as if the bad call had never happened; an out-of-range finite action
must drive the robot exactly as the nearest action inside the box does.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import crowdnav_bench  # noqa: F401 - registers the env ids

ENV_ID = "CrowdNav-Lobby-v1"
SEED = 3
WARMUP = [(0.6, 0.3)] * 5  # the robot is moving when the bad action comes


def _env():
    env = gym.make(ENV_ID, num_pedestrians=3)
    env.reset(seed=SEED)
    for action in WARMUP:
        env.step(action)
    return env


def _snapshot(env) -> dict:
    """Everything a step reads or changes: robot, crowd, clocks, random state."""
    core = env.unwrapped
    sim = core.sim
    return {
        "robot": (sim.robot.x, sim.robot.y, sim.robot.yaw, sim.robot.v, sim.robot.omega),
        "peds": (sim.ped_pos.copy(), sim.ped_vel.copy()),
        "body": (tuple(sim.physics.robot_body.position), sim.physics.robot_body.angle),
        "clock": (sim.time, core.trial_time),
        "rng": core.np_random.bit_generator.state,
    }


def _same(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, tuple | list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b)
    return a == b


def _step_all(env, actions):
    out = []
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        out.append((obs, reward, terminated, truncated, info["pose"]))
    return out


@pytest.fixture(scope="module")
def twin():
    """An env that only ever sees good actions: the reference every test compares with."""
    env = _env()
    before = _snapshot(env)
    trace = _step_all(env, [(0.8, -0.5), (0.2, 1.0), (1.0, 0.0)])
    env.close()
    return before, trace


NOT_FINITE = [
    (np.nan, 0.0),
    (0.5, np.nan),
    (np.inf, 0.0),
    (0.5, -np.inf),
    (np.nan, np.inf),
    np.array([np.nan, np.nan], dtype=np.float32),
]
WRONG_SHAPE = [(), (1.0,), (0.5, 0.1, 0.0), np.zeros((2, 2)), np.zeros(0), 0.5]
NOT_NUMBERS = [
    "fast", {"v": 1.0, "omega": 0.0}, [[1.0, 2.0], 3.0], (1 + 2j, 0.0), None,
    ("0.5", "0.1"), np.array(["0.5", "0.1"]), (True, False),  # numpy would make these floats
]  # fmt: skip


@pytest.mark.parametrize("action", NOT_FINITE + WRONG_SHAPE + NOT_NUMBERS, ids=repr)
def test_refused_action_names_itself_and_changes_nothing(twin, action):
    before, trace = twin
    env = _env()
    assert _same(_snapshot(env), before)  # the twin really is this env's double
    with pytest.raises(ValueError, match=r"\(v, omega\)") as info:
        env.step(action)
    message = str(info.value)
    if any(action is a for a in NOT_FINITE):
        assert "must be finite" in message
        assert ("nan" in message) == bool(np.isnan(action).any())
        assert ("inf" in message) == bool(np.isinf(action).any())
    elif any(action is a for a in WRONG_SHAPE):
        assert f"got shape {np.shape(action)}" in message
    else:
        assert repr(action)[:20] in message
    assert _same(_snapshot(env), before)
    # The episode goes on exactly as if the bad call had not been made.
    assert _same(_step_all(env, [(0.8, -0.5), (0.2, 1.0), (1.0, 0.0)]), trace)
    env.close()


@pytest.mark.parametrize(
    ("action", "clipped"),
    [
        ((5.0, 9.0), (1.0, 2.0)),
        ((-3.0, -9.0), (0.0, -2.0)),
        ((1e308, -1e308), (1.0, -2.0)),
        ((0.5, 2.000001), (0.5, 2.0)),
        (np.array([[0.7, -0.2]]), (0.7, -0.2)),  # a batch of one is flattened
        (np.array([2, 3], dtype=np.int64), (1.0, 2.0)),
        (np.array([1.5, -0.1], dtype=np.float16), (1.0, np.float16(-0.1))),
    ],
    ids=repr,
)
def test_finite_actions_are_clipped_to_the_box(action, clipped):
    env, reference = _env(), _env()
    space = env.action_space
    assert space.contains(np.asarray(clipped, dtype=np.float32))
    got = _step_all(env, [action, action])
    want = _step_all(reference, [clipped, clipped])
    assert _same(got, want)
    assert np.isfinite(got[-1][1]) and np.isfinite(got[-1][4]).all()
    env.close()
    reference.close()


def test_clipping_bounds_are_the_robot_limits():
    env = _env()
    robot = env.unwrapped.cfg.robot
    space = env.action_space
    assert space.shape == (2,)
    assert space.low.tolist() == [robot.v_min, -robot.omega_max]
    assert space.high.tolist() == [robot.v_max, robot.omega_max]
    for _ in range(30):  # long enough for the smoother to reach the limits
        obs, *_ = env.step((1e9, -1e9))
    assert obs["velocity"].tolist() == pytest.approx([robot.v_max, -robot.omega_max])
    env.close()


def test_many_random_out_of_box_actions_keep_the_simulation_finite():
    env = _env()
    rng = np.random.default_rng(0)
    for _ in range(40):
        action = rng.normal(0.0, 50.0, 2)
        obs, reward, terminated, truncated, info = env.step(action)
        assert env.observation_space.contains(obs)
        assert np.isfinite(reward) and np.isfinite(info["pose"]).all()
        if terminated or truncated:
            env.reset(seed=SEED)
    env.close()
