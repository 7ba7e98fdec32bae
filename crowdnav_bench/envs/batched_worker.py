"""The workers of `batched_vector.BatchedAsyncVectorEnv`: `WorkerEnvs` hosts K envs and answers
each command (step, reset, call, set attribute, check spaces, close) for all of them at once,
writing observations into the shared memory the parent reads. `run_worker` serves it over a pipe
in a child process; `InlineWorker` serves it in the parent, so the parent steps a share of the
envs while the child processes step theirs."""

from __future__ import annotations

import sys
import traceback
from typing import Any

import numpy as np
from gymnasium import Env
from gymnasium.spaces import Box, Dict, Space
from gymnasium.vector.utils import (
    CloudpickleWrapper,
    read_from_shared_memory,
    write_to_shared_memory,
)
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


class ObservationWriter:
    """Writes one env's observation into the shared memory, as gymnasium's
    ``write_to_shared_memory`` does (cast to the space's dtype, same bytes), through numpy views
    made once instead of a ``frombuffer`` per entry and step (a Box or a Dict of Boxes; other
    spaces go through gymnasium's function)."""

    def __init__(self, space: Space, shared_memory, num_envs: int) -> None:
        self.space, self.shared_memory = space, shared_memory
        fast = isinstance(space, Box) or (
            isinstance(space, Dict) and all(isinstance(s, Box) for s in space.spaces.values())
        )
        self.views = read_from_shared_memory(space, shared_memory, n=num_envs) if fast else None

    def __call__(self, index: int, obs) -> None:
        if self.views is None:
            write_to_shared_memory(self.space, index, obs, self.shared_memory)
        elif isinstance(self.views, np.ndarray):
            self.views[index] = np.asarray(obs, dtype=self.views.dtype).reshape(
                self.views.shape[1:]
            )
        else:
            for key, view in self.views.items():
                view[index] = np.asarray(obs[key], dtype=view.dtype).reshape(view.shape[1:])


class WorkerEnvs:
    """The envs `indices` of one worker; `handle` answers one command for all of them."""

    def __init__(self, worker_index: int, indices: list[int], shared_memory, num_envs: int,
                 autoreset_mode: AutoresetMode) -> None:  # fmt: skip
        self.num_envs = num_envs
        self.worker_index = worker_index
        self.indices = indices
        self.shared_memory = shared_memory
        self.autoreset_mode = autoreset_mode
        self.current: int | None = indices[0]  # the env an error is reported against
        self.envs: list[Env] = []
        self.autoreset: list[bool] = []

    def open(self, env_fns) -> None:
        """Makes the envs (an error names the one that failed, through `current`)."""
        for index, fn in zip(self.indices, env_fns, strict=True):
            self.current = index
            self.envs.append(fn())
        self.write = ObservationWriter(
            self.envs[0].observation_space, self.shared_memory, self.num_envs
        )
        self.autoreset = [False] * len(self.envs)

    def handle(self, command: str, data: Any) -> Any:
        if command == "step":
            rewards, terms, truncs, infos = [], [], [], []
            for j, (env, action) in enumerate(zip(self.envs, data, strict=True)):
                self.current = self.indices[j]
                obs, reward, terminated, truncated, info, self.autoreset[j] = step_env(
                    env, action, self.autoreset_mode, self.autoreset[j]
                )
                self.write(self.indices[j], obs)
                rewards.append(reward)
                terms.append(terminated)
                truncs.append(truncated)
                infos.append(info)
            return rewards, terms, truncs, infos
        if command == "reset":
            infos = []
            for j, (env, kwargs) in enumerate(zip(self.envs, data, strict=True)):
                self.current = self.indices[j]
                if kwargs is None:  # reset_mask left this env alone
                    infos.append({})
                    continue
                seed, options = kwargs
                obs, info = env.reset(seed=seed, options=options)
                self.write(self.indices[j], obs)
                self.autoreset[j] = False
                infos.append(info)
            return infos
        if command == "_call":
            name, args, kwargs = data
            if name in ("reset", "step", "close", "_setattr", "_check_spaces"):
                raise ValueError(
                    f"Trying to call function `{name}` with `call`, use `{name}` directly."
                )
            out = []
            for j, env in enumerate(self.envs):
                self.current = self.indices[j]
                attr = env.get_wrapper_attr(name)
                out.append(attr(*args, **kwargs) if callable(attr) else attr)
            return out
        if command == "_setattr":
            name, values = data
            for j, (env, value) in enumerate(zip(self.envs, values, strict=True)):
                self.current = self.indices[j]
                env.set_wrapper_attr(name, value)
            return None
        if command == "_check_spaces":
            obs_space, action_space = data
            self.current = None
            return all(
                env.observation_space == obs_space and env.action_space == action_space
                for env in self.envs
            )
        raise RuntimeError(f"Received unknown command `{command}`.")

    def close(self) -> None:
        for env in self.envs:
            env.close()
        self.envs = []

    def error(self) -> tuple:
        """The current exception as the parent expects it: (env, worker, type, message, trace)."""
        exctype, value, _ = sys.exc_info()
        return self.current, self.worker_index, exctype, str(value), traceback.format_exc()


def run_worker(
    worker_index: int,
    indices: list[int],
    env_fns: list[CloudpickleWrapper],
    pipe,
    parent_pipe,
    shared_memory,
    num_envs: int,
    autoreset_mode: AutoresetMode,
) -> None:
    """Hosts the envs `indices`; answers each command with one message ``(result, success)``."""
    parent_pipe.close()
    worker = WorkerEnvs(worker_index, indices, shared_memory, num_envs, autoreset_mode)
    try:
        worker.open(env_fns)
        while True:
            command, data = pipe.recv()
            if command == "close":
                pipe.send((None, True))
                break
            pipe.send((worker.handle(command, data), True))
    except (KeyboardInterrupt, Exception):
        error = worker.error()
        try:
            pipe.send((error, False))
        except Exception:  # noqa: BLE001 - e.g. an exception class that does not pickle
            pipe.send(((error[0], worker_index, RuntimeError, error[3], error[4]), False))
    finally:
        worker.close()


class InlineWorker:
    """A worker in the parent process, behind the same ``send`` / ``recv`` / ``poll`` calls as a
    worker's pipe: ``send`` only stores the command, ``recv`` runs it. The vector env receives
    from this worker first, so the parent steps its envs while the child processes step theirs."""

    def __init__(self, worker_index: int, indices: list[int], env_fns, shared_memory,
                 num_envs: int, autoreset_mode: AutoresetMode) -> None:  # fmt: skip
        self.closed = False
        self._message: tuple[str, Any] | None = None
        self._answer: tuple[Any, bool] | None = None
        self.worker: WorkerEnvs | None = WorkerEnvs(
            worker_index, indices, shared_memory, num_envs, autoreset_mode
        )
        try:
            self.worker.open(env_fns)
        except Exception:  # noqa: BLE001 - reported at the first answer, as a child's would be
            self._answer = (self.worker.error(), False)

    def send(self, message: tuple[str, Any]) -> None:
        self._message = message

    def poll(self, timeout: float | None = None) -> bool:
        return True

    def recv(self) -> tuple[Any, bool]:
        if self._answer is not None:  # a failed start
            answer, self._answer = self._answer, None
            self.close()
            return answer
        command, data = self._message
        self._message = None
        if command == "close":
            self.close()
            return None, True
        try:
            return self.worker.handle(command, data), True
        except Exception:  # noqa: BLE001 - sent back as a child's error would be
            error = self.worker.error()
            self.close()
            return error, False

    def close(self) -> None:
        if self.worker is not None:
            self.worker.close()
            self.worker = None
        self.closed = True
