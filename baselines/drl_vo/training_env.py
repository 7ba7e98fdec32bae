"""DRL-VO's training env: the benchmark env with DRL-VO's reward, observation and action, and a
running crowd across episodes as in the evaluator (`ContinuingCrowd`). The settings object is
`settings.TrainSettings`."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv

from .actions import DrlVoAction
from .preprocess import DrlVoObservation
from .reward import DrlVoReward
from .settings import TrainSettings


class ContinuingCrowd(gym.Wrapper):
    """Episodes as in the evaluator: the crowd keeps running from one trial to the next.

    A fresh env reset respawns the crowd at its spawn points, which is not what the robot meets
    in the evaluator's 20 successive goals. Here most episodes keep the running crowd and start
    where the last one ended; after a failure the robot restarts at the goal it failed to reach
    (the evaluator's rule), unless a pedestrian stands there. Every `fresh_every` episodes, and
    whenever a reset passes explicit options or a seed, the env is reset normally.
    """

    def __init__(self, env: gym.Env, fresh_every: int):
        super().__init__(env)
        self.fresh_every = fresh_every
        self._count = 0
        self._last: tuple[str | None, np.ndarray, float] | None = None

    def reset(self, *, seed=None, options=None):
        self._count += 1
        base = self.env.unwrapped
        if seed is not None or options or self._last is None or self._count % self.fresh_every == 0:
            obs, info = self.env.reset(seed=seed, options=options)
        else:
            outcome, goal, yaw = self._last
            keep: dict = {"keep_crowd": True}
            if outcome != "success":
                clear = base.cfg.robot.radius + base.cfg.crowd.radius + 0.3
                peds = np.asarray(base.sim.ped_pos, np.float64).reshape(-1, 2)
                if len(peds) and np.hypot(*(peds - goal).T).min() < clear:
                    self._last = None
                    return self.reset()
                keep["start"] = (float(goal[0]), float(goal[1]), yaw)
            obs, info = self.env.reset(options=keep)
        self._last = None
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            self._last = (info["outcome"], info["goal_world"].copy(), float(info["pose"][2]))
        return obs, reward, terminated, truncated, info


class PlanMix(gym.Wrapper):
    """A share `no_plan_fraction` of the episodes without the global plan (the straight
    start-goal line, the evaluator's no-plan mode), drawn episode by episode from a generator
    seeded at the env's first seeded reset, so a seeded run is reproducible."""

    def __init__(self, env: gym.Env, no_plan_fraction: float):
        super().__init__(env)
        self.no_plan_fraction = float(no_plan_fraction)
        self._rng = np.random.default_rng(0)

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._rng = np.random.default_rng([int(seed), 0x706C616E])  # "plan"
        self.env.unwrapped.global_plan = bool(self._rng.random() >= self.no_plan_fraction)
        return self.env.reset(seed=seed, options=options)


def make_raw_env(s: TrainSettings, reaction: str | None = None, peds: int | None = None):
    """The env with DRL-VO's reward, raw observations and physical actions (`reaction` and
    `peds` override the settings' crowd, for validation)."""
    env = CrowdNavEnv(
        s.world,
        num_pedestrians=s.num_pedestrians if peds is None else peds,
        control_period=s.control_period,
        min_goal_distance=s.min_goal_distance,
        max_goal_distance=s.max_goal_distance,
        time_limit=s.time_limit,
        goal_tolerance=s.goal_tolerance,
        global_search=s.global_search,
        sim_config={"crowd": {"robot_reaction": reaction or s.robot_reaction}},
    )
    if s.no_plan_fraction > 0.0:
        env = PlanMix(env, s.no_plan_fraction)
    if s.fresh_crowd_every > 1:
        env = ContinuingCrowd(env, s.fresh_crowd_every)
    return DrlVoReward(env)


def make_env(s: TrainSettings):
    """The training env: reward, observation and action wrappers, episode statistics."""
    from stable_baselines3.common.monitor import Monitor

    return Monitor(DrlVoAction(DrlVoObservation(make_raw_env(s))), info_keywords=("outcome",))


def make_vec_env(s: TrainSettings, seed: int):
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    factories = [lambda: make_env(s) for _ in range(s.num_envs)]
    if s.envs_per_worker:
        from .vec_env import BatchedVecEnv

        venv = BatchedVecEnv(factories, s.envs_per_worker, s.parent_envs)
    elif s.num_envs == 1:
        venv = DummyVecEnv(factories)
    else:
        venv = SubprocVecEnv(factories, start_method="fork")
    venv.seed(seed)
    return venv
