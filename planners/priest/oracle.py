"""PriestOracle: a *privileged* PRIEST that plans against the crowd's simulated future.

Not a benchmark planner (it is not registered: it reads the simulator, which no planner under
evaluation may). It is the expert for CrowdSurfer's demonstrations (issue 20, item 1): where
plain PRIEST extrapolates the observed tracks at constant velocity, this one gives PRIEST's
pedestrian constraints the positions the simulator itself will produce.

How the future is obtained (`CrowdRollout`). At a planning step the state of the env's
`Simulator` (pedestrian positions and velocities, the crowd's route bookkeeping, the robot's
pose and driven speeds) is loaded into a private scratch `Simulator` of the same world, and the
scratch copy is stepped forward over PRIEST's horizon with the robot driving

* ``robot_motion="plan"`` (default): the previous plan (the warm start), followed with PRIEST's
  own command law (bearing of the plan's point ``lookahead_time`` ahead, the plan's speed, the
  rate and range limits), so the crowd reacts to a robot doing about what it will do;
* ``robot_motion="parked"``: zero commands (the robot brakes and stands).

The recorded positions are interpolated linearly to PRIEST's sample times and moved into the
robot frame; the pedestrians whose future comes within reach of the robot over the horizon
(``max_pedestrians`` of them, nearest approach first) become PRIEST's dynamic obstacles.

What is approximated, and measured in
``experiments/investigations/expert_success.py --prediction-error``:

1. The robot's motion in the rollout is the previous plan, not the one about to be chosen (nor
   the re-plans of the next steps); the pedestrians react to the robot (``attentive``), so
   their future depends a little on it. This is the only approximation of substance.
2. Loading the state into the scratch copy does not carry pymunk's contact cache (the impulses
   accumulated between touching bodies), so where pedestrians press on each other the copy
   drifts from the original by about a millimetre over the horizon (the test measures it for a
   parked robot). `copy.deepcopy` of the simulator loses the same cache and costs ~30 ms; the
   state load costs ~1 ms.
3. With ``every=k > 1`` one rollout (k - 1 steps longer) serves k planning steps.

Cost: a rollout is ~50 simulator steps (about 0.25 ms each on one core) plus the state load;
PRIEST's larger budget dominates (``ms/step`` in ``experiments/investigations/expert_success.py``).

Use: ``PriestOracle(env=env)`` or ``PriestOracle()`` then ``planner.attach(env)`` (or
``planner.reset({"env": env, ...})``); afterwards ``act(obs)`` as any planner, with ``obs`` the
env's latest observation. Only + - * / and `crowdnav_bench.fpmath` in what feeds the plan.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from crowdnav_bench import fpmath

from . import linalg
from .config import PriestConfig
from .planner import PriestPlanner

# The expert's budget: above every run-time planner (PRIEST 110 x 10-12, CrowdSurfer's former
# expert 160 x 12).
ORACLE_SAMPLES = 240
ORACLE_ITERATIONS = 16
ROBOT_MOTIONS = ("plan", "parked")
# The speed governors (``wall_brake``, ``pedestrian_brake``): the margin (m) they keep between
# the robot's edge and a wall or a person when stopped, and the extra half-width (m) of the
# straight corridor ahead they watch.
BRAKE_MARGIN = 0.1
CORRIDOR_SLACK = 0.1


def load_state(scratch, sim) -> None:
    """Put `sim`'s dynamic state into `scratch` (a `Simulator` of the same world and settings):
    robot, pedestrians (positions, velocities), crowd bookkeeping, clock. pymunk's contact cache
    is not carried (module docstring, point 2)."""
    scratch.robot = copy.copy(sim.robot)
    scratch.ped_pos = sim.ped_pos.copy()
    scratch.ped_vel = sim.ped_vel.copy()
    scratch.time = sim.time
    scratch.crowd.state = copy.deepcopy(sim.crowd.state)
    scratch.crowd.behaviours = copy.deepcopy(sim.crowd.behaviours)
    ph, src = scratch.physics, sim.physics
    ph.set_pedestrians(sim.ped_pos)
    for body, other in zip(ph.ped_bodies, src.ped_bodies, strict=True):
        body.velocity = other.velocity
        body.angle = other.angle
        body.angular_velocity = other.angular_velocity
    rb, orb = ph.robot_body, src.robot_body
    rb.position = orb.position
    rb.angle = orb.angle
    rb.velocity = orb.velocity
    rb.angular_velocity = orb.angular_velocity
    ph.space.reindex_shapes_for_body(rb)
    ph.time = src.time


class CrowdRollout:
    """The `PedestrianPredictor` of `PriestOracle`: the simulator's own future of the crowd."""

    def __init__(
        self,
        config: PriestConfig,
        basis,
        env=None,
        robot_motion: str = "plan",
        every: int = 1,
        max_pedestrians: int = 20,
        reach_slack: float = 1.0,
    ) -> None:
        if robot_motion not in ROBOT_MOTIONS:
            raise ValueError(f"robot_motion must be one of {ROBOT_MOTIONS}, got {robot_motion!r}")
        if int(every) != every or every < 1:
            raise ValueError(f"every must be an integer >= 1, got {every!r}")
        self.config = config
        self.basis = basis
        self.robot_motion = robot_motion
        self.every = int(every)
        self.max_pedestrians = int(max_pedestrians)
        self.reach_slack = float(reach_slack)
        self.env = None
        self.scratch = None
        self.last: dict[str, Any] = {}
        self.rollouts = 0
        if env is not None:
            self.attach(env)
        self.reset()

    def attach(self, env) -> None:
        """Read the future from `env` (a `CrowdNavEnv`, or anything with a ``sim``)."""
        from crowdnav_bench.sim.simulator import Simulator

        sim = env.sim
        self.env = env
        self.scratch = Simulator(sim.world, sim.cfg, sim.num_pedestrians, sim.changed_map)
        self.dt = sim.cfg.control_period
        self.reset()

    def reset(self, env_info: Mapping[str, Any] | None = None) -> None:
        if env_info and env_info.get("env") is not None and env_info["env"] is not self.env:
            self.attach(env_info["env"])
        self._future: np.ndarray | None = None  # (S + 1, N, 2) world positions
        self._start_time = math.nan

    # ----------------------------------------------------------------- rollout
    def rollout(self, warm_start: np.ndarray | None, steps: int) -> np.ndarray:
        """World positions (steps + 1, N, 2) of every pedestrian, now and after each control
        period, from the scratch copy driven as ``robot_motion`` says."""
        sim = self.env.sim
        scratch = self.scratch
        load_state(scratch, sim)
        follow = self.robot_motion == "plan" and warm_start is not None
        if follow:
            targets, speeds = self._plan_targets(warm_start, sim.robot, steps)
        out = np.empty((steps + 1, len(sim.ped_pos), 2))
        out[0] = sim.ped_pos
        for j in range(steps):
            cmd = self._follow(scratch.robot, targets[j], speeds[j]) if follow else (0.0, 0.0)
            scratch.step(cmd)
            out[j + 1] = scratch.ped_pos
        self.rollouts += 1
        return out

    def _plan_targets(self, coeffs: np.ndarray, robot, steps: int):
        """World points the command law steers at (the plan's point `lookahead_time` ahead of
        each rollout step) and the plan's speed one period after it, (steps, 2) and (steps,)."""
        cfg, dt, h = self.config, self.dt, self.basis.horizon
        t = np.arange(steps) * dt
        P = self.basis.rows_at(np.minimum(t + cfg.lookahead_time, h))[0]
        V = self.basis.rows_at(np.minimum(t + dt, h))[1]
        local = linalg.matmul(P, coeffs.T)  # (steps, 2), robot frame of the planning instant
        vel = linalg.matmul(V, coeffs.T)
        speeds = np.sqrt(vel[:, 0] * vel[:, 0] + vel[:, 1] * vel[:, 1])
        s, c = fpmath.sincos(robot.yaw)
        world = np.empty_like(local)
        world[:, 0] = robot.x + (c * local[:, 0] - s * local[:, 1])
        world[:, 1] = robot.y + (s * local[:, 0] + c * local[:, 1])
        return world, speeds

    def _follow(self, robot, target: np.ndarray, speed: float) -> tuple[float, float]:
        """`PriestPlanner.command`'s law for a plan fixed in the world."""
        cfg, dt = self.config, self.dt
        s, c = fpmath.sincos(robot.yaw)
        dx, dy = target[0] - robot.x, target[1] - robot.y
        tx, ty = c * dx + s * dy, -s * dx + c * dy
        heading = fpmath.atan2(ty, tx) if tx * tx + ty * ty > 1e-6 else 0.0
        v = speed * max(fpmath.sincos(heading)[1], 0.0)
        w = cfg.heading_gain * heading
        v0 = min(max(robot.v, 0.0), cfg.v_max)
        w0 = min(max(robot.omega, -cfg.omega_max), cfg.omega_max)
        v = min(max(v, v0 - cfg.dv_max * dt), v0 + cfg.dv_max * dt)
        w = min(max(w, w0 - cfg.domega_max * dt), w0 + cfg.domega_max * dt)
        return min(max(v, 0.0), cfg.v_max), min(max(w, -cfg.omega_max), cfg.omega_max)

    # ----------------------------------------------------------------- prediction
    def future(self, warm_start: np.ndarray | None) -> tuple[np.ndarray, int]:
        """The rollout covering the current instant and the index of the current instant in it
        (a new rollout every `every` planning steps)."""
        if self.env is None:
            raise RuntimeError("PriestOracle needs the env: PriestOracle(env=...) or attach(env)")
        sim = self.env.sim
        offset = round((sim.time - self._start_time) / self.dt) if self._future is not None else -1
        if not 0 <= offset < self.every or len(self._future[0]) != len(sim.ped_pos):
            steps = int(math.ceil(self.basis.horizon / self.dt - 1e-9)) + self.every - 1
            self._future = self.rollout(warm_start, steps)
            self._start_time = sim.time
            offset = 0
        return self._future, offset

    def predict_world(self, times: np.ndarray, warm_start: np.ndarray | None) -> np.ndarray:
        """Every pedestrian's world position at `times` from now, (N, T, 2)."""
        future, offset = self.future(warm_start)
        f = offset + np.asarray(times, dtype=np.float64) / self.dt
        k = np.minimum(np.floor(f).astype(np.intp), len(future) - 2)
        a = (f - k)[None, :, None]
        track = np.transpose(future, (1, 0, 2))  # (N, S + 1, 2)
        return track[:, k] + a * (track[:, k + 1] - track[:, k])

    def __call__(
        self, obs: Mapping[str, Any], times: np.ndarray, warm_start: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        cfg = self.config
        world = self.predict_world(times, warm_start)
        robot = self.env.sim.robot
        s, c = fpmath.sincos(robot.yaw)
        dx, dy = world[..., 0] - robot.x, world[..., 1] - robot.y
        x, y = c * dx + s * dy, -s * dx + c * dy  # (N, T) robot frame
        # Who can meet the robot: within the distance it can drive by then (plus the ellipse).
        reach = cfg.v_max * np.asarray(times)[None, :] + cfg.dynamic_axis + self.reach_slack
        gap = np.min(np.sqrt(x * x + y * y) - reach, axis=1)
        order = np.argsort(gap, kind="stable")
        keep = order[gap[order] <= 0.0][: self.max_pedestrians]
        self.last = {"indices": keep, "world": world}
        return x[keep], y[keep]


class PriestOracle(PriestPlanner):
    """PRIEST against the simulated future of the crowd (privileged; see the module docstring).

    ``env``: the `CrowdNavEnv` it drives in (or attach later); ``robot_motion``, ``every``,
    ``max_pedestrians``, ``reach_slack``: `CrowdRollout` settings; ``wall_brake``,
    ``pedestrian_brake``: the speed governors (`command`); other keywords override
    `PriestConfig` (default budget ``ORACLE_SAMPLES`` x ``ORACLE_ITERATIONS``).
    """

    name = "priest_oracle"

    def __init__(
        self,
        env=None,
        config: PriestConfig | None = None,
        robot_motion: str = "plan",
        every: int = 1,
        max_pedestrians: int = 20,
        reach_slack: float = 1.0,
        wall_brake: bool = False,
        pedestrian_brake: bool = False,
        **overrides: Any,
    ) -> None:
        if config is None:  # the expert's budget unless a config says otherwise
            overrides = {
                "num_samples": ORACLE_SAMPLES,
                "iterations": ORACLE_ITERATIONS,
                **overrides,
            }
        # Off for the base class's throw-away compile plan (no env yet).
        self.wall_brake = self.pedestrian_brake = False
        self._beam_dirs: tuple[np.ndarray, np.ndarray] | None = None
        super().__init__(config, **overrides)
        self.wall_brake, self.pedestrian_brake = bool(wall_brake), bool(pedestrian_brake)
        self.predictor = CrowdRollout(
            self.config, self.basis, env, robot_motion, every, max_pedestrians, reach_slack
        )

    def attach(self, env) -> None:
        self.predictor.attach(env)
        self._beam_dirs = None

    def wall_gap(self) -> float:
        """How far (m) the robot can drive straight ahead before it touches static geometry:
        the simulator's scan without the pedestrians (privileged: walls behind people count),
        its hits as points (`gap_ahead`)."""
        sim = self.predictor.env.sim
        if self._beam_dirs is None:  # fpmath, not numpy's SIMD sin/cos: the same bits anywhere
            self._beam_dirs = fpmath.sincos_array(sim.lidar.angles)
        ranges = sim.lidar.scan(sim.robot.pose, np.zeros((0, 2)))
        hit = ranges < sim.lidar.cfg.range_max
        sin, cos = self._beam_dirs
        return gap_ahead(ranges[hit] * cos[hit], ranges[hit] * sin[hit], self.config.robot_radius)

    def pedestrian_gap(self) -> float:
        """How far (m) the robot can drive straight ahead before it touches a pedestrian where
        they are now (the simulator's positions, privileged), each a disc of PRIEST's
        ``pedestrian_radius``."""
        sim = self.predictor.env.sim
        robot = sim.robot
        s, c = fpmath.sincos(robot.yaw)
        dx, dy = sim.ped_pos[:, 0] - robot.x, sim.ped_pos[:, 1] - robot.y
        x, y = c * dx + s * dy, -s * dx + c * dy
        cfg = self.config
        return gap_ahead(x, y, cfg.robot_radius + cfg.pedestrian_radius)

    def command(self, result, v0: float, w0: float) -> np.ndarray:
        """PRIEST's command law, then (with ``wall_brake`` / ``pedestrian_brake``) the speed
        capped to what still stops the robot `BRAKE_MARGIN` short of the wall / the person
        straight ahead when braking at ``dv_max``. PRIEST alone follows a plan that slows or
        turns back (a goal behind it at a wall, someone ahead) at the plan's own gentle
        deceleration, and re-planning postpones the stop until it is too late: the expert's
        collisions of the v0 collection (docs/crowdsurfer.md, "Expert data")."""
        cmd = super().command(result, v0, w0)
        gaps = [math.inf]
        if self.wall_brake:
            gaps.append(self.wall_gap())
        if self.pedestrian_brake:
            gaps.append(self.pedestrian_gap())
        cfg = self.config
        room = max(min(gaps) - BRAKE_MARGIN, 0.0)
        cap = math.sqrt(2.0 * cfg.dv_max * room)  # inf with neither governor on
        fastest_stop = max(min(v0, cfg.v_max) - cfg.dv_max * cfg.control_period, 0.0)
        cmd[0] = max(min(cmd[0], cap), fastest_stop)
        return cmd


def gap_ahead(x: np.ndarray, y: np.ndarray, radius: float) -> float:
    """How far (m) the robot, a disc driving straight along +x, can go before its edge meets a
    point (x, y) (robot frame) of an obstacle of the combined ``radius``. A point in the swept
    path counts where the disc would touch it; one up to `CORRIDOR_SLACK` beside that path at
    its own distance ahead (a robot that turns a little could meet it); inf if none."""
    ahead = (x > 0.0) & (np.abs(y) < radius + CORRIDOR_SLACK)
    if not np.any(ahead):
        return math.inf
    x, y = x[ahead], y[ahead]
    return float(np.min(x - np.sqrt(np.maximum(radius * radius - y * y, 0.0))))
