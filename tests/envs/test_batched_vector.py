"""``BatchedAsyncVectorEnv``: K envs per worker process, the same results as gymnasium's async."""

from __future__ import annotations

import multiprocessing

import gymnasium as gym
import numpy as np
import pytest
from identical import same

import crowdnav_bench  # noqa: F401 - registers the env ids
from crowdnav_bench.envs.batched_vector import BatchedAsyncVectorEnv, make_batched_vec

ENV_ID = "CrowdNav-Lobby-v1"
# short trips and a short time limit: episodes end (success, collision, timeout) within a few
# dozen steps, so the 150 steps below cross several autoresets in every env
KWARGS = dict(num_pedestrians=5, min_goal_distance=1.0, max_goal_distance=2.5, time_limit=4.0)


def _rollout(vec, steps: int = 150, seed: int = 7):
    rng = np.random.default_rng(seed)
    low, high = vec.single_action_space.low, vec.single_action_space.high
    obs, infos = vec.reset(seed=seed)
    out = [(obs, infos)]
    for _ in range(steps):
        actions = rng.uniform(low, high, size=(vec.num_envs, *low.shape)).astype(low.dtype)
        out.append(vec.step(actions))
    vec.close()
    return out


def test_two_workers_of_two_envs_match_gymnasium_async_bit_for_bit():
    ref = _rollout(gym.make_vec(ENV_ID, num_envs=4, vectorization_mode="async", **KWARGS))
    batched = make_batched_vec(ENV_ID, num_envs=4, envs_per_worker=2, **KWARGS)
    assert batched.num_workers == 2 and batched.metadata["autoreset_mode"].name == "NEXT_STEP"
    got = _rollout(batched)
    ends = sum(int(np.sum(r[2] | r[3])) for r in ref[1:])
    outcomes = {o for r in ref[1:] for o in r[4]["outcome"].tolist() if o is not None}
    assert ends >= 8 and len(outcomes) >= 2  # autoresets happened, and of more than one kind
    for r, g in zip(ref, got, strict=True):
        assert same(r[:-1], g[:-1])  # observations, rewards, terminations, truncations
        assert same(r[-1]["outcome"], g[-1]["outcome"])
        assert same(r[-1]["_outcome"], g[-1]["_outcome"])
        assert same(r[-1], g[-1])  # and the whole merged info


def test_remainder_worker_and_no_copy_match_too():
    ref = _rollout(gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="async", **KWARGS), 40)
    vec = make_batched_vec(ENV_ID, 3, 2, vector_kwargs={"copy": False}, **KWARGS)
    assert [s.stop - s.start for s in vec.slices] == [2, 1]
    rng = np.random.default_rng(7)
    low, high = vec.single_action_space.low, vec.single_action_space.high
    obs, infos = vec.reset(seed=7)
    assert same(ref[0][0], obs) and same(ref[0][1], infos)
    for r in ref[1:]:
        actions = rng.uniform(low, high, size=(3, *low.shape)).astype(low.dtype)
        assert same(r, vec.step(actions))
    vec.close()


def test_a_bad_kwarg_raises_in_the_parent_before_any_worker_starts():
    with pytest.raises(ValueError, match="num_pedestrians must be an integer"):
        make_batched_vec(ENV_ID, num_envs=4, envs_per_worker=2, num_pedestrians=-1)
    assert multiprocessing.active_children() == []


class _FailsOnStep(gym.Wrapper):
    def step(self, action):
        raise ArithmeticError("boom in step")


def test_a_worker_error_names_the_env_and_close_leaves_no_children():
    def good():
        return gym.make(ENV_ID, num_pedestrians=0)

    def bad():
        return _FailsOnStep(gym.make(ENV_ID, num_pedestrians=0))

    vec = BatchedAsyncVectorEnv([good, good, bad, good], envs_per_worker=2)
    vec.reset(seed=0)
    with pytest.raises(ArithmeticError, match=r"env 2 \(worker 1\): ArithmeticError: boom") as e:
        vec.step(vec.action_space.sample())
    assert any("boom in step" in note for note in e.value.__notes__)  # the worker's traceback
    vec.close()
    assert all(not p.is_alive() for p in vec.processes)
    assert multiprocessing.active_children() == []

    def broken():
        raise OSError("cannot make this env")

    with pytest.raises(OSError, match=r"env 3 \(worker 1\): OSError: cannot make this env"):
        BatchedAsyncVectorEnv([good, good, good, broken], envs_per_worker=2)
    assert multiprocessing.active_children() == []


def test_close_joins_every_worker():
    vec = make_batched_vec(ENV_ID, num_envs=4, envs_per_worker=2, num_pedestrians=0)
    vec.reset(seed=1)
    vec.step(vec.action_space.sample())
    vec.close()
    assert [p.exitcode for p in vec.processes] == [0, 0]
    assert multiprocessing.active_children() == []
    with pytest.raises(gym.error.ClosedEnvironmentError):
        vec.step(vec.action_space.sample())


def test_envs_stepped_in_the_parent_match_gymnasium_async_bit_for_bit():
    ref = _rollout(gym.make_vec(ENV_ID, num_envs=4, vectorization_mode="async", **KWARGS), 60)
    vec = make_batched_vec(ENV_ID, 4, 2, vector_kwargs={"parent_envs": 2}, **KWARGS)
    assert [s.stop - s.start for s in vec.slices] == [2, 2] and len(vec.processes) == 1
    assert same(ref, _rollout(vec, 60))
    alone = make_batched_vec(ENV_ID, 2, 1, vector_kwargs={"parent_envs": 2}, **KWARGS)
    assert alone.processes == [] and alone.get_attr("num_pedestrians") == (5, 5)
    alone.close()
    with pytest.raises(ValueError, match="parent_envs"):
        make_batched_vec(ENV_ID, 2, 1, vector_kwargs={"parent_envs": 3}, **KWARGS)


def test_an_error_in_a_parent_env_names_it_too():
    def good():
        return gym.make(ENV_ID, num_pedestrians=0)

    def bad():
        return _FailsOnStep(gym.make(ENV_ID, num_pedestrians=0))

    vec = BatchedAsyncVectorEnv([good, bad, good], envs_per_worker=1, parent_envs=2)
    vec.reset(seed=0)
    with pytest.raises(ArithmeticError, match=r"env 1 \(worker 0\): ArithmeticError: boom"):
        vec.step(vec.action_space.sample())
    vec.close()
    assert multiprocessing.active_children() == []

    def broken():
        raise OSError("cannot make this env")

    with pytest.raises(OSError, match=r"env 1 \(worker 0\): OSError: cannot make this env"):
        BatchedAsyncVectorEnv([good, broken, good], envs_per_worker=1, parent_envs=2)
    assert multiprocessing.active_children() == []
