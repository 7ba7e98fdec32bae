"""A short recorded run shared by the recorder tests, with the simulator's own state beside it.

The run: Lobby, 6 pedestrians, two 4-second trials (both time out, so the second restarts the
robot at the goal it missed), driven by a scripted planner that steers along the global path
and publishes PRIEST-shaped debug arrays, except on every 7th step, when it publishes none.
"""

from __future__ import annotations

import importlib.util
import math
from dataclasses import dataclass, field

import numpy as np
import pytest

HAVE_RERUN = importlib.util.find_spec("rerun") is not None

PEDS = 6
TRIAL_SECONDS = 4.0
GOALS = 2
NO_DEBUG_EVERY = 7


def pytest_configure(config: pytest.Config) -> None:
    # Registered here too, so the suite runs without warnings before pyproject lists the marker.
    config.addinivalue_line("markers", "browser: needs Chromium and Playwright (skipped without)")


class ScriptedPlanner:
    """Steers toward a point of the path ahead; debug: samples fanned around its arc."""

    name = "scripted"
    control_period = 0.1

    def __init__(self) -> None:
        self.debug: dict = {}
        self.calls = 0

    def reset(self, env_info) -> None:
        self.debug = {}

    def act(self, obs):
        self.calls += 1
        px, py = (float(v) for v in obs["path"][min(6, len(obs["path"]) - 1)])
        omega = float(np.clip(2.0 * math.atan2(py, px), -2.0, 2.0))
        if self.calls % NO_DEBUG_EVERY == 0:
            self.debug = {}
        else:
            t = np.linspace(0.0, 2.0, 50)
            bend = np.linspace(-0.5, 0.5, 9)[:, None] * t[None] ** 2
            samples = np.stack([np.broadcast_to(t, bend.shape), bend], -1)
            self.debug = {
                "samples": samples,
                "projected": samples * 0.9,
                "chosen": samples[4],  # starts at the robot: (0, 0) in the robot frame
                "subgoal": np.array([px, py]),
            }
        return 0.8, omega


@dataclass
class Truth:
    """What the simulator held at each logged step."""

    peds: dict[int, int] = field(default_factory=dict)
    ped_pos: dict[int, np.ndarray] = field(default_factory=dict)
    pose: dict[int, np.ndarray] = field(default_factory=dict)
    speed: dict[int, float] = field(default_factory=dict)
    debug_steps: dict[int, bool] = field(default_factory=dict)  # acted-on step -> had debug
    last_step: int = 0
    records: list = field(default_factory=list)
    num_pedestrians: int = PEDS
    no_debug_every: int = NO_DEBUG_EVERY


def spy_recorder(path, truth: Truth):
    """A `Recorder` that also notes the simulator's state at every call (imports rerun)."""
    from crowdnav_bench.recorder import Recorder

    class SpyRecorder(Recorder):
        def __init__(self):
            super().__init__(path)
            self.truth = truth
            self._prev_step: int | None = None

        def _note(self, env) -> int:
            step = round(env.sim.time / env.cfg.control_period)
            self.truth.peds[step] = len(env.sim.ped_pos)
            self.truth.ped_pos[step] = env.sim.ped_pos.copy()
            self.truth.pose[step] = env.sim.robot.pose.copy()
            self.truth.speed[step] = float(env.sim.robot.v)
            self.truth.last_step = max(self.truth.last_step, step)
            return step

        def begin_run(self, env, run_meta=None):
            super().begin_run(env, run_meta)
            self._prev_step = self._note(env)

        def trial_start(self, env, trial):
            super().trial_start(env, trial)
            self._prev_step = self._note(env)

        def log_step(self, env, obs, info=None, planner_debug=None, compute_time=None):
            self.truth.debug_steps[self._prev_step] = bool(planner_debug)
            super().log_step(env, obs, info, planner_debug, compute_time)
            self._prev_step = self._note(env)

    return SpyRecorder()


@pytest.fixture(scope="session")
def recorded(tmp_path_factory):
    """(path of the .rrd, Truth) of the short run."""
    if not HAVE_RERUN:
        pytest.skip("recorder tests need rerun-sdk (the viz extra)")
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
    from crowdnav_bench.recorder.drive import drive

    path = tmp_path_factory.mktemp("rec") / "short.rrd"
    truth = Truth()
    env = CrowdNavEnv("lobby", num_pedestrians=PEDS, time_limit=TRIAL_SECONDS)
    meta = {"run_id": "scripted/lobby/p6/global/s3", "planner": "scripted"}
    truth.records = drive(env, ScriptedPlanner(), GOALS, spy_recorder(path, truth), 3, meta)
    return path, truth
