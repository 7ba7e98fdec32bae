"""DRL-VO's training on the benchmark's batched vector env (vec_env.BatchedVecEnv) gives what
SB3's SubprocVecEnv gives."""

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from crowdnav_bench.baselines.drl_vo.settings import TrainSettings  # noqa: E402


def _sb3_rollout(venv, steps: int, seed: int = 11):
    """Observations, rewards, dones and the SB3 info entries of a seeded random-action run."""
    rng = np.random.default_rng(seed)
    venv.seed(seed)
    out = [venv.reset()]
    for _ in range(steps):
        obs, rewards, dones, infos = venv.step(rng.uniform(-1, 1, (venv.num_envs, 2)))
        kept = [{k: info[k] for k in ("terminal_observation", "TimeLimit.truncated", "outcome",
                                      "episode") if k in info} for info in infos]  # fmt: skip
        for k in kept:
            k.get("episode", {}).pop("t", None)  # wall-clock time since the start
        out.append((obs, rewards, dones, kept))
    venv.close()
    return out


def test_batched_vec_env_gives_what_subproc_vec_env_gives():
    """SB3's SubprocVecEnv against the batched vector env (2 envs in one worker, and one env in
    the training process beside one worker): the same observations, rewards, dones, terminal
    observations and episode records, bit for bit, across several episode ends."""
    from identical import same

    from crowdnav_bench.baselines.drl_vo.training_env import make_vec_env

    s = TrainSettings(num_pedestrians=3, min_goal_distance=1.0, max_goal_distance=2.5,
                      time_limit=3.0, fresh_crowd_every=2)  # fmt: skip
    ref = _sb3_rollout(make_vec_env(s, seed=0), 200)
    ends = sum(int(step[2].sum()) for step in ref[1:])
    assert ends >= 6
    for batched in (replace(s, envs_per_worker=2), replace(s, envs_per_worker=1, parent_envs=1)):
        assert same(ref, _sb3_rollout(make_vec_env(batched, seed=0), 200))
    with pytest.raises(ValueError, match="parent_envs"):
        TrainSettings(parent_envs=1)
