"""The paper's protocol for one run: successive goals through a crowd that keeps running.

Trial i drives from where trial i-1 ended to route goal i. A trial succeeds when the env
reports the goal reached (within the goal tolerance) before any robot-caused or static collision
and within the time limit; pedestrian-caused contacts do not end it, they are counted (and a
trial with none at all is also a success by the paper's stricter count). After a failure the
robot is put at the goal it failed to reach, keeping its heading, and the next trial starts
there; the crowd is never reset within a run. A planner that raises, runs past the spec's
per-call deadline (``step_deadline``), or returns a command that is not two finite numbers,
fails only the current trial (``planner_error``, the reason recorded).

An interaction scenario (a world with an ``interaction`` block, docs/interaction_suite.md) runs
its own protocol instead: ``goals`` short trials, each from the world's start to its one goal
in a crowd respawned from a seed of the run's seed and the trial's index.
"""

from __future__ import annotations

import math
import reprlib
import signal
import sys
import threading
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from crowdnav_bench.eval.latency import LatencyPlan
from crowdnav_bench.eval.metrics import TrialMeter, run_summary
from crowdnav_bench.eval.platform import fingerprint
from crowdnav_bench.eval.social_metrics import SocialMeter
from crowdnav_bench.eval.spec import RunSpec
from crowdnav_bench.sim.global_planner import NoPathError


class PlannerFailure(Exception):
    """The planner broke the interface; the message is the recorded reason."""


class DeadlineExceeded(BaseException):
    """A planner call ran past its deadline.

    A BaseException, like KeyboardInterrupt, so that a planner's own ``except Exception``
    cannot swallow the interruption and carry on hanging.
    """


@contextmanager
def deadline(seconds: float | None, call: str):
    """Interrupt the enclosed planner call after ``seconds`` of wall time.

    A SIGALRM timer raises `DeadlineExceeded` in the running Python code, which also breaks
    blocking sleeps and waits; native code that never returns to the interpreter (an endless
    loop inside a compiled extension) is beyond its reach. Signals reach only the main thread,
    so elsewhere (a run driven from another thread) the call is timed instead and judged when
    it returns; `_run_trial` applies the same check to every call either way.
    """
    if not seconds or not hasattr(signal, "setitimer") or not _in_main_thread():
        yield
        return

    def on_alarm(signum, frame):
        raise _late(call, seconds)

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextmanager
def single_thread():
    """numpy's BLAS/OpenMP pools and torch limited to one thread while a run executes.

    Compute time per step is then comparable across planners and machines and is not inflated
    by workers fighting over cores; torch is limited only if a planner already imported it (the
    evaluator never imports torch itself).
    """
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        torch = sys.modules.get("torch")
        previous = torch.get_num_threads() if torch is not None else None
        if torch is not None:
            torch.set_num_threads(1)
        try:
            yield
        finally:
            if torch is not None and previous is not None:
                torch.set_num_threads(previous)


def trial_seed(run_seed: int, trial: int) -> int:
    """Independent, reproducible seed for the planner's randomness in one trial."""
    return int(np.random.SeedSequence([run_seed, trial]).generate_state(1)[0])


def crowd_seed(run_seed: int, trial: int) -> int:
    """The seed an interaction scenario's trial resets the env (its crowd) with: a stream of
    its own, apart from the planner's `trial_seed`."""
    return int(np.random.SeedSequence([run_seed, trial, 1]).generate_state(1)[0])


def make_env(spec: RunSpec, control_period: float):
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv

    env = CrowdNavEnv(
        world=spec.world,
        num_pedestrians=spec.peds,
        global_plan=spec.global_plan,
        changed_map=spec.changed_map,
        control_period=control_period,
        sim_config=spec.sim() or None,
        version=spec.env_version,
        goal_tolerance=spec.goal_tolerance,
        time_limit=spec.time_limit,
        latency=spec.latency,
    )
    if env.actuation is not None:  # where each trial's latencies come from (eval/latency.py)
        env.latency_plan = LatencyPlan.of(spec)
    return env


def iter_run(spec: RunSpec, planner=None, recorder=None) -> Iterator[dict[str, Any]]:
    """Run one spec; yield a record per finished trial, then the run's record.

    ``planner`` overrides the registry lookup (tests hand in scripted planners); ``recorder``
    (a `crowdnav_bench.recorder.Recorder`) records the run to its file.
    """
    if planner is None:
        from crowdnav_bench.planning import make_planner

        planner = make_planner(spec.base_planner, **spec.settings())
    with single_thread():
        env = make_env(spec, float(planner.control_period))
        if env.world.interaction is not None:
            yield from _interaction_run(spec, env, planner, recorder)
            return
        route = env.world.route
        if not 1 <= spec.goals <= len(route):
            raise ValueError(f"goals must be 1..{len(route)} for world {spec.world!r}")
        began = time.perf_counter()
        trials = []
        start = env.world.robot_start
        options: dict[str, Any] = {"start": (start.x, start.y, start.yaw), "goal": route[0]}
        obs, info = env.reset(seed=spec.seed, options=options)
        if recorder is not None:
            recorder.begin_run(env, {"run_id": spec.run_id, **spec.to_dict()})
        try:
            for i in range(spec.goals):
                if i:
                    if "start" in options:
                        wait_until_clear(env, options["start"])
                    obs, info = env.reset(options=options)
                record = _numbered_trial(spec, i, env, planner, obs, info, recorder)
                trials.append(record)
                yield record
                options = {"goal": route[(i + 1) % len(route)], "keep_crowd": True}
                if not record["success"]:  # put the robot at the goal it failed to reach
                    options["start"] = (*route[i], record["end"][2])
            run = run_record(spec, env, planner, trials, time.perf_counter() - began)
            if recorder is not None:
                recorder.end_run(run)
            yield run
        finally:
            if recorder is not None:
                recorder.end_run()  # closes the file on a crash too; no-op after a normal end


MAX_TRIALS = 10_000  # trials of one interaction-scenario run


def _interaction_run(spec: RunSpec, env, planner, recorder) -> Iterator[dict[str, Any]]:
    """An interaction scenario's run: ``spec.goals`` trials, each a fresh crowd (reset with
    `crowd_seed`) and the robot at the world's start, driving to its one goal."""
    if not 1 <= spec.goals <= MAX_TRIALS:
        raise ValueError(f"goals (trials) must be 1..{MAX_TRIALS} for scenario {spec.world!r}")
    began = time.perf_counter()
    trials = []
    try:
        for i in range(spec.goals):
            obs, info = env.reset(seed=crowd_seed(spec.seed, i))  # the scenario's start and goal
            if recorder is not None:  # each trial restarts the clock: one after another on it
                recorder.time_offset = sum(t["time"] + env.cfg.control_period for t in trials)
                if not i:
                    recorder.begin_run(env, {"run_id": spec.run_id, **spec.to_dict()})
            record = _numbered_trial(spec, i, env, planner, obs, info, recorder)
            trials.append(record)
            yield record
        run = run_record(spec, env, planner, trials, time.perf_counter() - began)
        if recorder is not None:
            recorder.end_run(run)
        yield run
    finally:
        if recorder is not None:
            recorder.end_run()


CLEAR_GAP = 0.3  # m between the robot's disc and any pedestrian's at a restart spot
CLEAR_WAIT = 5.0  # s of crowd time the robot waits, parked, for its restart spot to clear


def _numbered_trial(spec: RunSpec, i: int, env, planner, obs, info, recorder) -> dict[str, Any]:
    """Trial ``i`` of a run from the env as reset for it: driven, recorded, numbered."""
    if recorder is not None:
        recorder.trial_start(env, i)
    record = run_trial(env, planner, obs, info, trial_seed(spec.seed, i), spec.step_deadline,
                       recorder)  # fmt: skip
    record.update(type="trial", run_id=spec.run_id, trial=i)
    if recorder is not None:
        recorder.trial_end(i, record)
    return record


def wait_until_clear(env, spot: tuple[float, float, float]) -> float:
    """Let the crowd run (robot parked where it failed, outside any trial) until nobody stands
    within `CLEAR_GAP` of the robot's disc at ``spot``, at most `CLEAR_WAIT` seconds.

    Teleporting the robot onto a pedestrian would count as that next trial's collision at its
    first step, an artefact of the protocol rather than the planner's doing. The check reads
    the simulator's true positions of everyone: the robot's tracks cover only the people near
    where it waits, which can be 20 m from the spot. Returns the wait.

    Where the robot stopped has no plan to the spot (it left an open scenario's extent, or was
    pushed into a wall), it waits parked at the spot itself instead.
    """
    try:
        env.reset(options={"goal": spot[:2], "keep_crowd": True})
    except NoPathError:
        env.reset(options={"start": spot, "goal": spot[:2], "keep_crowd": True})
    waited, dt = 0.0, env.cfg.control_period
    reach = env.cfg.robot.radius + env.cfg.crowd.radius + CLEAR_GAP
    while waited < CLEAR_WAIT:
        people = env.sim.ped_pos
        if not len(people) or np.hypot(*(people - spot[:2]).T).min() > reach:
            break
        env.step((0.0, 0.0)) if env.actuation is None else env.tick()  # held at (0, 0)
        waited += dt
    return waited


def run_trial(
    env, planner, obs, info, seed: int, step_deadline: float | None = None, recorder=None
) -> dict[str, Any]:
    social = SocialMeter.for_env(env, info["pose"])
    meter = TrialMeter(info["pose"], env.goal, env.cfg.control_period, social)
    late = None
    if env.actuation is not None:  # a compute latency: the trial's latencies, stored with it
        plan = getattr(env, "latency_plan", None) or LatencyPlan(env.latency)
        env.latency_plan, late = plan, plan.next_trial()
    record = _run_trial(env, planner, obs, meter, seed, step_deadline, recorder, late)
    record["time_limit"] = float(env.time_limit)
    if late is not None:
        record["latency_us"] = late.finish()
    return record


def _run_trial(env, planner, obs, meter: TrialMeter, seed, step_deadline, recorder=None,
               late=None):  # fmt: skip
    try:
        _call(planner.reset, {**env.env_info(), "seed": seed}, "reset", step_deadline)
    except (Exception, DeadlineExceeded) as exc:  # noqa: BLE001 - fails its trial, not the run
        return meter.record("planner_error", 0.0, _failure(exc, "reset"))
    if late is not None:
        return _run_late(env, planner, obs, meter, step_deadline, recorder, late)
    while True:
        t0 = time.perf_counter()
        try:
            action = _call(planner.act, obs, "act", step_deadline)
            elapsed = time.perf_counter() - t0
            command = _valid_command(action)
        except (Exception, DeadlineExceeded) as exc:  # noqa: BLE001
            return meter.record("planner_error", env.trial_time, _failure(exc, "act"))
        obs, _, terminated, truncated, info = env.step(command)
        if ended := _measured(env, planner, obs, info, meter, recorder, elapsed,
                              terminated or truncated):  # fmt: skip
            return ended


def _run_late(env, planner, obs, meter: TrialMeter, step_deadline, recorder, late):
    """`_run_trial`'s loop under a compute latency (crowdnav_bench.envs.latency): the planner
    is called at the control ticks it is free, its command takes effect ``late.next(wall)``
    microseconds later, and the command in force holds meanwhile."""
    while True:
        elapsed = None
        if env.actuation.free:
            t0 = time.perf_counter()
            try:
                action = _call(planner.act, obs, "act", step_deadline)
                elapsed = time.perf_counter() - t0
                command = _valid_command(action)
            except (Exception, DeadlineExceeded) as exc:  # noqa: BLE001
                return meter.record("planner_error", env.trial_time, _failure(exc, "act"))
            env.decide(command, late.next(elapsed))
        obs, _, terminated, truncated, info = env.tick()
        if ended := _measured(env, planner, obs, info, meter, recorder, elapsed,
                              terminated or truncated):  # fmt: skip
            return ended


def _measured(env, planner, obs, info, meter: TrialMeter, recorder, elapsed, done: bool):
    """One control period's step into the meters and the recording; the trial's record once
    it is ``done``, else None."""
    meter.step(info["pose"], info["min_pedestrian_distance"], elapsed, info["contacts"])
    meter.social.step_env(env)
    if recorder is not None:
        recorder.log_step(env, obs, info, getattr(planner, "debug", None), elapsed)
    return meter.record(info["outcome"], info["trial_time"], None) if done else None


def _call(method, argument, name: str, seconds: float | None):
    """``method(argument)`` under the step deadline; a late return is judged late too."""
    t0 = time.perf_counter()
    with deadline(seconds, name):
        result = method(argument)
    if seconds and time.perf_counter() - t0 > seconds:
        raise _late(name, seconds)
    return result


def _late(call: str, seconds: float) -> DeadlineExceeded:
    return DeadlineExceeded(f"{call} ran past the {seconds:g} s step deadline")


def _failure(exc: BaseException, call: str) -> str:
    """The recorded reason of a planner_error."""
    if isinstance(exc, PlannerFailure | DeadlineExceeded):
        return str(exc)
    return f"{call} raised {_reason(exc)}"


NUMBER_KINDS = "iuf"  # numpy dtype kinds of a usable command: no strings, bools or objects


def _valid_command(action) -> np.ndarray:
    try:
        raw = np.asarray(action)
    except (TypeError, ValueError) as exc:  # ragged sequences and the like
        raise PlannerFailure(f"act returned {reprlib.repr(action)}, not (v, omega)") from exc
    if raw.dtype.kind not in NUMBER_KINDS:
        raise PlannerFailure(
            f"act returned {reprlib.repr(action)} ({raw.dtype} values), not two numbers"
        )
    arr = raw.astype(np.float64).reshape(-1)
    if arr.shape != (2,):
        raise PlannerFailure(f"act returned shape {raw.shape}, expected (v, omega)")
    if not np.all(np.isfinite(arr)):
        raise PlannerFailure(f"act returned a non-finite command {arr.tolist()}")
    return arr


def _reason(exc: BaseException) -> str:
    frame = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    where = f" at {frame.filename.rsplit('/', 1)[-1]}:{frame.lineno}" if frame else ""
    return f"{type(exc).__name__}: {exc}{where}".replace("\n", " ")


def run_record(spec: RunSpec, env, planner, trials: list, wall: float) -> dict[str, Any]:
    from crowdnav_bench.envs.registration import gym_id
    from crowdnav_bench.sim.config import config_to_dict

    summary = run_summary(trials)
    settings = planner.settings() if hasattr(planner, "settings") else spec.settings()
    described = {
        "name": planner.name,
        "settings": _jsonable(settings),
        "weights": dict(getattr(planner, "weight_files", {})),
    }
    if spec.variant is not None:  # a plain name's record stays as it was
        described["variant"] = spec.variant
    return {
        "type": "run",
        "run_id": spec.run_id,
        "spec": spec.to_dict(),
        **summary,
        "timing": {**summary["timing"], "wall_s": wall},
        "config": {
            "sim": config_to_dict(env.cfg),
            "env_info": env.env_info(),
            "planner": described,
            "env": {"version": env.version.number, "id": gym_id(spec.world, env.version.number)},
            "world_source": str(env.world.source),
            **_latency_config(env),
        },
        "platform": fingerprint(),
    }


def _latency_config(env) -> dict[str, Any]:
    """A latency run's record says its setting, the trials replayed and whether it repeats;
    a lock-step run's record stays as it was."""
    plan = getattr(env, "latency_plan", None)
    return {} if env.actuation is None or plan is None else {"latency": plan.provenance()}


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, np.generic):
        return value.item()
    return value if isinstance(value, str | int | float | bool | type(None)) else repr(value)
