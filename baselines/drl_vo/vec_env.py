"""stable-baselines3's VecEnv over the benchmark's batched vector env, for DRL-VO's training.

SB3's ``SubprocVecEnv`` runs one env per process and pays a pipe round trip per env step;
`crowdnav_bench.envs.batched_vector.BatchedAsyncVectorEnv` steps several envs per worker
message, with shared-memory observations, and can step a share of them in this process. Here it
runs with gymnasium's same-step autoreset, and its per-env results are turned into SB3's: a
finished env's info carries ``terminal_observation`` and ``TimeLimit.truncated`` and the
observation returned is the next episode's first, as ``SubprocVecEnv`` gives them. Env i is
seeded ``seed + i`` at the first reset after `seed`, as there.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector.vector_env import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from crowdnav_bench.envs.batched_vector import BatchedAsyncVectorEnv


class BatchedVecEnv(VecEnv):
    """``len(env_fns)`` envs, ``envs_per_worker`` per worker process, the first
    ``parent_envs`` of them in this process."""

    def __init__(
        self,
        env_fns: Sequence[Callable[[], gym.Env]],
        envs_per_worker: int,
        parent_envs: int = 0,
    ) -> None:
        self._env_fns = env_fns
        self.venv = BatchedAsyncVectorEnv(
            env_fns, envs_per_worker=envs_per_worker, parent_envs=parent_envs,
            autoreset_mode=AutoresetMode.SAME_STEP,
        )  # fmt: skip
        self._wrappers: set[type] | None = None
        super().__init__(
            len(env_fns), self.venv.single_observation_space, self.venv.single_action_space
        )

    def reset(self):
        seeds = [None if s is None else int(s) for s in self._seeds]
        options = [o or None for o in self._options]
        if any(o is not None for o in options) and any(o != options[0] for o in options):
            raise NotImplementedError("BatchedVecEnv resets every env with the same options")
        self.venv.reset_async(seed=seeds, options=options[0])
        obs, self.reset_infos = self.venv.reset_wait_per_env()
        self._reset_seeds()
        self._reset_options()
        return dict(obs)

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(actions)

    def step_wait(self):
        obs, rewards, terminated, truncated, infos = self.venv.step_wait_per_env()
        out = []
        for i, info in enumerate(infos):
            if terminated[i] or truncated[i]:  # same-step autoreset: info holds both episodes
                final = dict(info["final_info"])
                final["terminal_observation"] = info["final_obs"]
                self.reset_infos[i] = {
                    k: v for k, v in info.items() if k not in ("final_info", "final_obs")
                }
                info = final
            else:
                info = dict(info)
            info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            out.append(info)
        return dict(obs), rewards, terminated | truncated, out

    def close(self) -> None:
        self.venv.close()

    def _all(self, indices) -> list[int]:
        return list(range(self.num_envs)) if indices is None else list(self._get_indices(indices))

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        values = self.venv.get_attr(attr_name)
        return [values[i] for i in self._all(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        wanted = set(self._all(indices))
        current = self.venv.get_attr(attr_name)
        self.venv.set_attr(
            attr_name, [value if i in wanted else current[i] for i in range(self.num_envs)]
        )

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        if indices is not None and self._all(indices) != list(range(self.num_envs)):
            raise NotImplementedError("BatchedVecEnv calls a method on every env or none")
        return list(self.venv.call(method_name, *method_args, **method_kwargs))

    def env_is_wrapped(self, wrapper_class: type, indices=None) -> list[bool]:
        if self._wrappers is None:  # every env comes from the same kind of factory: ask one
            probe = env = self._env_fns[0]()
            self._wrappers = set()
            while isinstance(env, gym.Wrapper):
                self._wrappers.add(type(env))
                env = env.env
            probe.close()
        wrapped = any(issubclass(w, wrapper_class) for w in self._wrappers)
        return [wrapped for _ in self._all(indices)]
