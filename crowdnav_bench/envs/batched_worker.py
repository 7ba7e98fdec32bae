"""The worker process of `batched_vector.BatchedAsyncVectorEnv`: it hosts K envs and answers
each command (step, reset, call, set attribute, check spaces, close) for all of them in one
message, writing observations into the shared memory the parent reads."""

from __future__ import annotations

import sys
import traceback

from gymnasium import Env
from gymnasium.vector.utils import CloudpickleWrapper, write_to_shared_memory
from gymnasium.vector.vector_env import AutoresetMode


def step_env(env: Env, action, autoreset_mode: AutoresetMode, pending_reset: bool):
    """One env's step under `autoreset_mode`, as gymnasium's async worker does it:
    (obs, reward, terminated, truncated, info, whether the next step must reset)."""
    if autoreset_mode == AutoresetMode.NEXT_STEP:
        if pending_reset:
            obs, info = env.reset()
            return obs, 0, False, False, info, False
        obs, reward, terminated, truncated, info = env.step(action)
        return obs, reward, terminated, truncated, info, terminated or truncated
    obs, reward, terminated, truncated, info = env.step(action)
    if autoreset_mode == AutoresetMode.SAME_STEP and (terminated or truncated):
        reset_obs, reset_info = env.reset()
        info = {"final_info": info, "final_obs": obs, **reset_info}
        obs = reset_obs
    return obs, reward, terminated, truncated, info, False


def run_worker(
    worker_index: int,
    indices: list[int],
    env_fns: list[CloudpickleWrapper],
    pipe,
    parent_pipe,
    shared_memory,
    autoreset_mode: AutoresetMode,
) -> None:
    """Hosts the envs `indices`; answers each command with one message ``(result, success)``."""
    parent_pipe.close()
    envs: list[Env] = []
    current: int | None = indices[0]
    try:
        for index, fn in zip(indices, env_fns, strict=True):
            current = index
            envs.append(fn())
        space = envs[0].observation_space
        autoreset = [False] * len(envs)
        while True:
            command, data = pipe.recv()
            if command == "step":
                rewards, terms, truncs, infos = [], [], [], []
                for j, (env, action) in enumerate(zip(envs, data, strict=True)):
                    current = indices[j]
                    obs, reward, terminated, truncated, info, autoreset[j] = step_env(
                        env, action, autoreset_mode, autoreset[j]
                    )
                    write_to_shared_memory(space, indices[j], obs, shared_memory)
                    rewards.append(reward)
                    terms.append(terminated)
                    truncs.append(truncated)
                    infos.append(info)
                pipe.send(((rewards, terms, truncs, infos), True))
            elif command == "reset":
                infos = []
                for j, (env, kwargs) in enumerate(zip(envs, data, strict=True)):
                    current = indices[j]
                    if kwargs is None:  # reset_mask left this env alone
                        infos.append({})
                        continue
                    seed, options = kwargs
                    obs, info = env.reset(seed=seed, options=options)
                    write_to_shared_memory(space, indices[j], obs, shared_memory)
                    autoreset[j] = False
                    infos.append(info)
                pipe.send((infos, True))
            elif command == "close":
                pipe.send((None, True))
                break
            elif command == "_call":
                name, args, kwargs = data
                if name in ("reset", "step", "close", "_setattr", "_check_spaces"):
                    raise ValueError(
                        f"Trying to call function `{name}` with `call`, use `{name}` directly."
                    )
                out = []
                for j, env in enumerate(envs):
                    current = indices[j]
                    attr = env.get_wrapper_attr(name)
                    out.append(attr(*args, **kwargs) if callable(attr) else attr)
                pipe.send((out, True))
            elif command == "_setattr":
                name, values = data
                for j, (env, value) in enumerate(zip(envs, values, strict=True)):
                    current = indices[j]
                    env.set_wrapper_attr(name, value)
                pipe.send((None, True))
            elif command == "_check_spaces":
                obs_space, action_space = data
                current = None
                same = all(
                    env.observation_space == obs_space and env.action_space == action_space
                    for env in envs
                )
                pipe.send((same, True))
            else:
                raise RuntimeError(f"Received unknown command `{command}`.")
    except (KeyboardInterrupt, Exception):
        exctype, value, _ = sys.exc_info()
        error = (current, worker_index, exctype, str(value), traceback.format_exc())
        try:
            pipe.send((error, False))
        except Exception:  # noqa: BLE001 - e.g. an exception class that does not pickle
            pipe.send(((current, worker_index, RuntimeError, str(value), error[4]), False))
    finally:
        for env in envs:
            env.close()
