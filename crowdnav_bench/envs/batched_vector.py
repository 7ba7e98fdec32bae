"""A vector env whose worker processes each step several envs per message.

Summary:
    ``BatchedAsyncVectorEnv(env_fns, envs_per_worker=K)`` runs ``len(env_fns)`` envs in
    ``ceil(len(env_fns) / K)`` worker processes, K consecutive envs in each (the last worker takes
    the remainder). One ``step`` sends each worker one message with its K actions; the worker
    steps its K envs in turn, writes their observations straight into shared memory and sends
    back one message with the K rewards, flags and infos. gymnasium's ``AsyncVectorEnv`` (one env
    per worker) pays the pipe round trip and its pickling once per env step; here it is paid
    once per K env steps. ``make_batched_vec(env_id, num_envs, envs_per_worker, **env_kwargs)``
    builds one the way ``gym.make_vec(env_id, num_envs, vectorization_mode="async")`` does.
    ``parent_envs=P`` keeps the first P envs in the calling process, which steps them while the
    workers step the rest: on N cores, N - 1 workers and the parent then keep every core busy
    without a third process competing for one.

Semantics:
    The same as ``AsyncVectorEnv`` with shared memory in the installed gymnasium (1.x): the
    autoreset mode (default ``AutoresetMode.NEXT_STEP``; ``SAME_STEP`` and ``DISABLED`` too),
    ``reset(seed=s)`` seeding env i with ``s + i`` (or a list of seeds, or ``None``),
    ``options["reset_mask"]``, infos merged with ``VectorEnv._add_info`` in env order, rewards
    as float64 and flags as bool arrays, and a deep copy of the observations unless
    ``copy=False``. ``tests/envs/test_batched_vector.py`` checks observations, rewards, flags
    and the ``outcome`` info bit for bit against ``gym.make_vec(..., "async")``.

Processes (the worker loop is `batched_worker.run_worker`):
    The multiprocessing context is gymnasium's: ``context=None`` is the platform default
    (``fork`` on Linux with Python 3.11), as ``AsyncVectorEnv`` uses; ``"spawn"`` and
    ``"forkserver"`` work too (the env factories travel cloudpickled; spawned children inherit
    the environment, ``PYTHONPATH`` included). As in ``AsyncVectorEnv`` the parent makes one env
    first to read the spaces, so a bad env kwarg raises in the parent before any worker starts.

Errors:
    An exception in a worker (making an env, reset, step, call) is re-raised in the parent as
    the same exception type (``RuntimeError`` where that type cannot be rebuilt from a message)
    whose message names the env index and worker, with the worker's traceback as a note. The
    failed worker has exited; the vector env can then only be closed.

Closing:
    ``close()`` asks every live worker to close its envs, waits for the answers and joins every
    process; ``close(terminate=True)`` (also what garbage collection of an unclosed vector env
    does) terminates them instead.
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Callable, Sequence
from copy import deepcopy
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import Env
from gymnasium.error import AlreadyPendingCallError, ClosedEnvironmentError, NoAsyncCallError
from gymnasium.spaces import Box
from gymnasium.vector.utils import (
    CloudpickleWrapper,
    batch_space,
    clear_mpi_env_vars,
    create_shared_memory,
    iterate,
    read_from_shared_memory,
)
from gymnasium.vector.vector_env import AutoresetMode, VectorEnv

from .batched_worker import InlineWorker, run_worker

__all__ = ["BatchedAsyncVectorEnv", "make_batched_vec"]


class BatchedAsyncVectorEnv(VectorEnv):
    """``len(env_fns)`` envs in worker processes of ``envs_per_worker`` envs each (module doc)."""

    def __init__(
        self,
        env_fns: Sequence[Callable[[], Env]],
        envs_per_worker: int = 1,
        parent_envs: int = 0,
        copy: bool = True,
        context: str | None = None,
        daemon: bool = True,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
    ) -> None:
        if int(envs_per_worker) != envs_per_worker or envs_per_worker < 1:
            raise ValueError(f"envs_per_worker must be an integer >= 1, got {envs_per_worker!r}")
        if len(env_fns) < 1:
            raise ValueError("env_fns must hold at least one env factory")
        if int(parent_envs) != parent_envs or not 0 <= parent_envs <= len(env_fns):
            raise ValueError(
                f"parent_envs must be an integer in [0, {len(env_fns)}], got {parent_envs!r}"
            )
        self.env_fns = env_fns
        self.envs_per_worker = int(envs_per_worker)
        self.parent_envs = int(parent_envs)
        self.copy = copy
        self.context = context
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.num_envs = len(env_fns)

        dummy_env = env_fns[0]()
        self.metadata = dict(dummy_env.metadata)
        self.metadata["autoreset_mode"] = self.autoreset_mode
        self.render_mode = dummy_env.render_mode
        self.single_action_space = dummy_env.action_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.single_observation_space = dummy_env.observation_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        dummy_env.close()
        del dummy_env

        ctx = multiprocessing.get_context(context)
        shm = create_shared_memory(self.single_observation_space, n=self.num_envs, ctx=ctx)
        self.observations = read_from_shared_memory(
            self.single_observation_space, shm, n=self.num_envs
        )
        k, p = self.envs_per_worker, self.parent_envs
        self.slices = [slice(0, p)] if p else []
        self.slices += [slice(s, min(s + k, self.num_envs)) for s in range(p, self.num_envs, k)]
        self.parent_pipes: list[Any] = []
        self.processes: list[Any] = []
        self._pending: str | None = None
        with clear_mpi_env_vars():
            for w, sl in enumerate(self.slices[1 if p else 0 :], start=1 if p else 0):
                parent_pipe, child_pipe = ctx.Pipe()
                process = ctx.Process(
                    target=run_worker,
                    name=f"Worker<{type(self).__name__}>-{w}",
                    args=(
                        w,
                        list(range(sl.start, sl.stop)),
                        [CloudpickleWrapper(fn) for fn in env_fns[sl]],
                        child_pipe,
                        parent_pipe,
                        shm,
                        self.num_envs,
                        self.autoreset_mode,
                    ),
                )
                self.parent_pipes.append(parent_pipe)
                self.processes.append(process)
                process.daemon = daemon
                process.start()
                child_pipe.close()
        if p:  # worker 0, in this process, made while the children make theirs; answered first
            inline = InlineWorker(0, list(range(p)), env_fns[:p], shm, self.num_envs,
                                  self.autoreset_mode)  # fmt: skip
            self.parent_pipes.insert(0, inline)
        try:
            self._check_spaces()  # also the first answer: a worker that failed to make an env
        except BaseException:
            self.close_extras()  # the other workers close, then the error goes up
            self.closed = True
            raise

    @property
    def num_workers(self) -> int:
        return len(self.slices)

    # -- reset ---------------------------------------------------------------------------------

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        self.reset_async(seed=seed, options=options)
        return self.reset_wait()

    def reset_async(self, seed=None, options: dict | None = None) -> None:
        self._assert_is_running()
        if seed is None:
            seed = [None] * self.num_envs
        elif isinstance(seed, int):
            seed = [seed + i for i in range(self.num_envs)]
        if len(seed) != self.num_envs:
            raise ValueError(
                f"If seeds are passed as a list the length must match num_envs={self.num_envs} "
                f"but got length={len(seed)}."
            )
        if self._pending is not None:
            raise AlreadyPendingCallError(
                f"Calling `reset_async` while waiting for a pending call to `{self._pending}`",
                self._pending,
            )
        mask = [True] * self.num_envs
        if options is not None and "reset_mask" in options:
            reset_mask = options.pop("reset_mask")
            if not isinstance(reset_mask, np.ndarray):
                raise TypeError(
                    f"`options['reset_mask']` must be a numpy array, got {type(reset_mask)}"
                )
            if reset_mask.shape != (self.num_envs,) or reset_mask.dtype != np.bool_:
                raise ValueError(
                    f"`options['reset_mask']` must be a bool array of shape ({self.num_envs},)"
                )
            if not np.any(reset_mask):
                raise ValueError("`options['reset_mask']` must contain at least one True value")
            mask = reset_mask.tolist()
        for pipe, sl in zip(self.parent_pipes, self.slices, strict=True):
            kwargs = [(seed[i], options) if mask[i] else None for i in range(sl.start, sl.stop)]
            pipe.send(("reset", kwargs))
        self._pending = "reset"

    def reset_wait(self, timeout: float | None = None):
        obs, per_env = self.reset_wait_per_env(timeout)
        infos: dict[str, Any] = {}
        for i, info in enumerate(per_env):
            infos = self._add_info(infos, info, i)
        return obs, infos

    def reset_wait_per_env(self, timeout: float | None = None):
        """`reset_wait` with the infos as one dict per env (for adapters to other APIs)."""
        self._receive_pending("reset", timeout)
        per_env = [info for worker_infos in self._gather() for info in worker_infos]
        return (deepcopy(self.observations) if self.copy else self.observations), per_env

    # -- step ----------------------------------------------------------------------------------

    def step(self, actions):
        self.step_async(actions)
        return self.step_wait()

    def step_async(self, actions) -> None:
        self._assert_is_running()
        if self._pending is not None:
            raise AlreadyPendingCallError(
                f"Calling `step_async` while waiting for a pending call to `{self._pending}`",
                self._pending,
            )
        if isinstance(self.single_action_space, Box) and isinstance(actions, np.ndarray):
            chunks = [actions[sl] for sl in self.slices]  # rows, as `iterate` would give them
        else:
            per_env = list(iterate(self.action_space, actions))
            chunks = [per_env[sl] for sl in self.slices]
        for pipe, chunk in zip(self.parent_pipes, chunks, strict=True):
            pipe.send(("step", chunk))
        self._pending = "step"

    def step_wait(self, timeout: float | None = None):
        obs, rewards, terminations, truncations, per_env = self.step_wait_per_env(timeout)
        infos: dict[str, Any] = {}
        for i, info in enumerate(per_env):
            infos = self._add_info(infos, info, i)
        return obs, rewards, terminations, truncations, infos

    def step_wait_per_env(self, timeout: float | None = None):
        """`step_wait` with the infos as a list of one dict per env (for adapters to other
        APIs, such as stable-baselines3's VecEnv)."""
        self._receive_pending("step", timeout)
        rewards, terminations, truncations, infos = [], [], [], []
        for worker_rewards, worker_terms, worker_truncs, worker_infos in self._gather():
            rewards += worker_rewards
            terminations += worker_terms
            truncations += worker_truncs
            infos += worker_infos
        return (
            deepcopy(self.observations) if self.copy else self.observations,
            np.array(rewards, dtype=np.float64),
            np.array(terminations, dtype=np.bool_),
            np.array(truncations, dtype=np.bool_),
            infos,
        )

    # -- attributes ----------------------------------------------------------------------------

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        self._assert_is_running()
        self._assert_idle("call")
        for pipe in self.parent_pipes:
            pipe.send(("_call", (name, args, kwargs)))
        self._pending = "call"
        self._receive_pending("call", None)
        return tuple(r for worker_results in self._gather() for r in worker_results)

    def render(self):
        return self.call("render")

    def get_attr(self, name: str) -> tuple[Any, ...]:
        return self.call(name)

    def set_attr(self, name: str, values) -> None:
        self._assert_is_running()
        self._assert_idle("set_attr")
        if not isinstance(values, (list, tuple)):
            values = [values] * self.num_envs
        if len(values) != self.num_envs:
            raise ValueError(
                "Values must be a list or tuple with length equal to the number of environments. "
                f"Got `{len(values)}` values for {self.num_envs} environments."
            )
        for pipe, sl in zip(self.parent_pipes, self.slices, strict=True):
            pipe.send(("_setattr", (name, list(values[sl]))))
        self._pending = "set_attr"
        self._receive_pending("set_attr", None)
        self._gather()

    @property
    def np_random_seed(self) -> tuple[int, ...]:
        return self.get_attr("np_random_seed")

    @property
    def np_random(self) -> tuple[np.random.Generator, ...]:
        return self.get_attr("np_random")

    # -- closing -------------------------------------------------------------------------------

    def close_extras(self, timeout: float | None = None, terminate: bool = False) -> None:
        if self._pending is not None and not terminate:
            try:
                self._receive_pending(self._pending, timeout)
                self._gather()
            except multiprocessing.TimeoutError:
                terminate = True
            except Exception:  # noqa: BLE001 - a worker error while closing: close the rest
                pass
        if terminate:
            for process in self.processes:
                if process.is_alive():
                    process.terminate()
        else:
            live = [p for p in self.parent_pipes if p is not None and not p.closed]
            for pipe in live:
                try:
                    pipe.send(("close", None))
                except (BrokenPipeError, EOFError, OSError):
                    pass
            for pipe in live:
                try:
                    pipe.recv()
                except (BrokenPipeError, EOFError, OSError):
                    pass
        for pipe in self.parent_pipes:
            if pipe is not None:
                pipe.close()
        for process in self.processes:
            process.join()

    def __del__(self) -> None:
        if not getattr(self, "closed", True) and hasattr(self, "processes"):
            self.close(terminate=True)

    def __repr__(self) -> str:
        return (
            f"BatchedAsyncVectorEnv(num_envs={self.num_envs}, "
            f"envs_per_worker={self.envs_per_worker}, parent_envs={self.parent_envs})"
        )

    # -- internals -----------------------------------------------------------------------------

    def _assert_is_running(self) -> None:
        if self.closed:
            raise ClosedEnvironmentError(
                f"Trying to operate on `{type(self).__name__}`, after a call to `close()`."
            )

    def _assert_idle(self, what: str) -> None:
        if self._pending is not None:
            raise AlreadyPendingCallError(
                f"Calling `{what}` while waiting for a pending call to `{self._pending}`",
                self._pending,
            )

    def _receive_pending(self, command: str, timeout: float | None) -> None:
        self._assert_is_running()
        if self._pending != command:
            raise NoAsyncCallError(
                f"Calling `{command}_wait` without any prior call to `{command}_async`.", command
            )
        if timeout is not None:
            end = time.perf_counter() + timeout
            for pipe in self.parent_pipes:
                if pipe is None or not pipe.poll(max(end - time.perf_counter(), 0)):
                    self._pending = None
                    raise multiprocessing.TimeoutError(
                        f"The call to `{command}_wait` has timed out after {timeout} second(s)."
                    )

    def _check_spaces(self) -> None:
        for pipe in self.parent_pipes:
            pipe.send(("_check_spaces", (self.single_observation_space, self.single_action_space)))
        self._pending = "check_spaces"
        if not all(self._gather()):
            raise RuntimeError(
                "Some sub-environments have observation or action spaces different from the "
                f"first one's ({self.single_observation_space}, {self.single_action_space})."
            )

    def _gather(self) -> list[Any]:
        """One answer per worker, in worker order; a worker's error re-raised here."""
        answers = []
        for pipe in self.parent_pipes:
            try:
                answers.append(pipe.recv())
            except (EOFError, OSError) as e:  # the worker died without answering
                answers.append(((None, None, type(e), f"worker pipe closed: {e!r}", ""), False))
        self._pending = None
        errors = [(w, a[0]) for w, (a) in enumerate(answers) if not a[1]]
        if not errors:
            return [a[0] for a in answers]
        for w, _ in errors:
            self.parent_pipes[w].close()
            self.parent_pipes[w] = None
        w, (env_index, _, exctype, message, trace) = errors[0]
        where = f"env {env_index} (worker {w})" if env_index is not None else f"worker {w}"
        text = f"{where}: {exctype.__name__}: {message}"
        try:
            exc = exctype(text)
        except Exception:  # noqa: BLE001 - an exception type that takes other arguments
            exc = RuntimeError(text)
        if trace:
            exc.add_note(f"traceback in {where}:\n{trace}")
        raise exc


def make_batched_vec(
    env_id: str,
    num_envs: int,
    envs_per_worker: int = 1,
    vector_kwargs: dict[str, Any] | None = None,
    **env_kwargs: Any,
) -> BatchedAsyncVectorEnv:
    """``num_envs`` envs ``gym.make(env_id, **env_kwargs)`` in workers of ``envs_per_worker``."""

    def make_env() -> Env:
        import crowdnav_bench  # noqa: F401 - registers the env ids in a spawned worker

        return gym.make(env_id, **env_kwargs)

    return BatchedAsyncVectorEnv(
        [make_env] * num_envs, envs_per_worker=envs_per_worker, **(vector_kwargs or {})
    )
