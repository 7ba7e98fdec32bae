"""``info_keys``: a narrower info changes nothing else the env returns, in one process or async."""

import gymnasium as gym
import numpy as np
import pytest
from identical import same

from crowdnav_bench.envs.crowd_nav_env import INFO_KEYS, CrowdNavEnv


def _rollout(info_keys, steps: int = 150, seed: int = 4):
    """Every observation, reward, flag and info of a seeded random rollout with resets."""
    env = CrowdNavEnv("lobby", num_pedestrians=20, info_keys=info_keys, time_limit=4.0)
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    out = [(obs, info)]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(rng.uniform([0, -2], [1, 2]))
        out.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            obs, info = env.reset()
            out.append((obs, info))
    return out


@pytest.mark.parametrize("keys", [("outcome",), (), ("contacts", "pose")])
def test_narrow_info_gives_identical_rollouts_and_a_subset_of_the_full_info(keys):
    full, narrow = _rollout(None), _rollout(keys)
    assert len(full) == len(narrow) and len(full) > 152  # the 4 s limit forced resets
    for f, n in zip(full, narrow, strict=True):
        assert same(f[:-1], n[:-1])  # observation, reward, flags bit for bit
        assert list(f[-1]) == list(INFO_KEYS)
        assert list(n[-1]) == [k for k in INFO_KEYS if k in keys]  # in INFO_KEYS order
        assert same({k: f[-1][k] for k in n[-1]}, n[-1])


def test_info_keys_accepts_one_name_and_refuses_unknown_ones():
    env = CrowdNavEnv("lobby", num_pedestrians=0, info_keys="outcome")
    _, info = env.reset(seed=0)
    assert list(info) == ["outcome"]
    assert list(CrowdNavEnv("lobby", num_pedestrians=0).reset(seed=0)[1]) == list(INFO_KEYS)
    with pytest.raises(ValueError, match=r"unknown info key\(s\) \['poses'\]; known: outcome"):
        CrowdNavEnv("lobby", num_pedestrians=0, info_keys=("outcome", "poses"))


def test_async_vector_env_with_lean_info_and_no_copy_matches_the_default():
    def run(**kwargs):
        vec = gym.make_vec(
            "CrowdNav-Lobby-v1", num_envs=2, vectorization_mode="async", num_pedestrians=5,
            **kwargs,
        )  # fmt: skip
        vec.action_space.seed(1)
        obs, infos = vec.reset(seed=1)
        out = [({k: v.copy() for k, v in obs.items()}, infos)]
        for _ in range(20):
            obs, reward, terminated, truncated, infos = vec.step(vec.action_space.sample())
            out.append(
                ({k: v.copy() for k, v in obs.items()}, reward, terminated, truncated, infos)
            )
        vec.close()
        return out

    default = run()
    lean = run(info_keys=("outcome",), vector_kwargs={"copy": False})
    for d, n in zip(default, lean, strict=True):
        assert same(d[:-1], n[:-1])
        assert set(n[-1]) == {"outcome", "_outcome"}
        assert same(d[-1]["outcome"], n[-1]["outcome"])
