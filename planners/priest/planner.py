"""PriestPlanner: observation -> planning problem -> CEM + projection -> (v, ω) command."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from crowdnav_bench import fpmath

from . import linalg
from .config import PriestConfig
from .obstacles import ObstacleField, downsample_scan, nearest_pedestrians
from .optimizer import InitialDistribution, PlanningProblem, PlanResult, PriestOptimizer
from .prediction import PedestrianPredictor


def _array(obs: Mapping[str, Any], key: str, shape: tuple[int, ...]) -> np.ndarray:
    """obs[key] as float64, or zeros of ``shape`` if missing; non-finite entries become 0."""
    value = obs.get(key)
    if value is None:
        return np.zeros(shape)
    return np.nan_to_num(np.asarray(value, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)


def subgoal_and_reference(
    goal: np.ndarray, path: np.ndarray, lookahead: float, reach: float, max_points: int = 20
) -> tuple[np.ndarray, np.ndarray]:
    """Sub-goal ``lookahead`` metres along the global path (the goal if the path is missing or
    shorter), and up to ``max_points`` path points within ``reach`` for the cross-track cost."""
    path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if len(path) == 0 or not np.any(path):
        path = goal[None] * np.linspace(0.0, 1.0, 13)[1:, None]  # straight line to the goal
    pts = np.vstack([np.zeros((1, 2)), path])
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    s = min(lookahead, arc[-1])
    subgoal = np.array([np.interp(s, arc, pts[:, 0]), np.interp(s, arc, pts[:, 1])])
    near = path[arc[1:] <= reach]
    if len(near) == 0:
        near = path[:1]
    step = max(1, -(-len(near) // max_points))
    return subgoal, near[::step]


class PriestPlanner:
    """PRIEST with the Gaussian, goal-directed initialisation (planner name ``priest``)."""

    name = "priest"

    def __init__(
        self,
        config: PriestConfig | None = None,
        initial: InitialDistribution | None = None,
        predictor: PedestrianPredictor | None = None,
        **overrides: Any,
    ) -> None:
        self.predictor: PedestrianPredictor | None = None  # the plain constant velocity
        config = config or PriestConfig()
        self.config = config.updated(**overrides) if overrides else config
        self.control_period = self.config.control_period
        self.optimizer = PriestOptimizer(self.config, initial)
        self.basis = self.optimizer.basis
        self._shift = self.basis.time_shift(self.control_period)
        self._cmd_rows = self.basis.rows_at([self.config.lookahead_time, self.control_period])
        self.debug: dict[str, Any] = {}
        self._compile()
        self.predictor = predictor  # after the throw-away plan: a predictor may need an env
        self.reset({})

    def _compile(self) -> None:
        """One throw-away plan on a made-up scene (a wall ahead, two people, a second step for
        the warm start), so numba compiles every kernel here and not in the first `act`, whose
        10 s step deadline a fresh machine's compilation could exceed. `reset` forgets it."""
        scan = np.full(1080, 30.0)
        scan[500:580] = 2.0
        peds = np.zeros((32, 4))
        peds[:2] = [[3.0, 1.0, -1.0, 0.0], [2.0, -1.5, 0.0, 1.0]]
        mask = np.zeros(32)
        mask[:2] = 1.0
        obs = {"scan": scan, "pedestrians": peds, "pedestrians_mask": mask,
               "goal": np.array([6.0, 0.5]), "path": np.array([[1.0, 0.1], [2.0, 0.2]]),
               "velocity": np.array([0.3, 0.1])}  # fmt: skip
        self.reset({})
        self.act(obs)
        self.act(obs)

    def reset(self, env_info: Mapping[str, Any] | None = None) -> None:
        """New trial: reseed (``env_info['seed']`` if given) and forget the previous plan."""
        if self.predictor is not None and hasattr(self.predictor, "reset"):
            self.predictor.reset(env_info)
        seed = (env_info or {}).get("seed", self.config.seed)
        self.rng = np.random.default_rng(seed)
        self._previous: np.ndarray | None = None
        self._last_cmd = np.zeros(2)
        self.debug = {}

    def problem(self, obs: Mapping[str, Any]) -> PlanningProblem:
        cfg = self.config
        v0, w0 = _array(obs, "velocity", (2,))[:2]
        v0 = float(np.clip(v0, 0.0, cfg.v_max))
        # Unicycle at t = 0: velocity along the heading, centripetal acceleration v ω.
        acc0 = np.array([0.0, v0 * w0])
        acc0 *= min(1.0, cfg.a_max / max(np.hypot(*acc0), 1e-9))
        initial_state = np.array([[0.0, v0, acc0[0]], [0.0, 0.0, acc0[1]]])
        scan = _array(obs, "scan", (0,))
        static = downsample_scan(scan, cfg.max_static, cfg.static_range)
        warm = self.warm_start()
        if self.predictor is None:  # the observed tracks, extrapolated at constant velocity
            peds = _array(obs, "pedestrians", (0, 4))
            mask = obs.get("pedestrians_mask")
            peds = nearest_pedestrians(peds, mask, cfg.max_dynamic)
            field = ObstacleField.build(
                static, peds, self.basis.times, cfg.static_axis, cfg.dynamic_axis,
                cfg.grid_extent, cfg.grid_resolution,
            )  # fmt: skip
        else:
            dyn_x, dyn_y = self.predictor(obs, self.basis.times, warm)
            field = ObstacleField.from_tracks(
                static, dyn_x, dyn_y, cfg.static_axis, cfg.dynamic_axis, cfg.grid_extent,
                cfg.grid_resolution,
            )  # fmt: skip
        goal = _array(obs, "goal", (2,))[:2]
        subgoal, reference = subgoal_and_reference(
            goal, _array(obs, "path", (0, 2)), cfg.subgoal_distance, cfg.v_max * cfg.horizon
        )
        return PlanningProblem(initial_state, subgoal, reference, field, warm)

    def warm_start(self) -> np.ndarray | None:
        """Previous plan, shifted one control period in time and moved into the new frame
        by dead reckoning of the last command (Bernstein coefficients transform like points)."""
        if self._previous is None:
            return None
        v, w = self._last_cmd
        dt = self.control_period
        th = w * dt
        sh, ch = fpmath.sincos(0.5 * th)
        move = v * dt * np.array([ch, sh])
        s, c = fpmath.sincos(th)
        rot = np.array([[c, s], [-s, c]])
        shifted = linalg.matmul(self._previous, self._shift.T)
        return linalg.matmul(rot, shifted - move[:, None])

    def act(self, obs: Mapping[str, Any], initial_coeffs: np.ndarray | None = None) -> np.ndarray:
        problem = self.problem(obs)
        result = self.optimizer.optimize(problem, self.rng, initial_coeffs=initial_coeffs)
        v0, w0 = _array(obs, "velocity", (2,))[:2]
        cmd = self.command(result, float(v0), float(w0))
        self._previous = result.coeffs
        self._last_cmd = cmd
        self.debug = {
            "samples": result.samples,
            "projected": result.projected,
            "chosen": result.pos,
            "costs": result.costs,
            "residual": result.residual_history[-1],
            "subgoal": problem.subgoal,
            "static_points": problem.obstacles.grid.points,
        }
        return cmd

    def command(self, result: PlanResult, v0: float, w0: float) -> np.ndarray:
        """Heading error to a look-ahead point -> ω; trajectory speed one period ahead, slowed
        by the heading error -> v; then the robot's rate and range limits."""
        cfg = self.config
        P, V, _ = self._cmd_rows
        target = linalg.matmul(result.coeffs, P[0])
        speed = float(np.hypot(*linalg.matmul(result.coeffs, V[1])))
        heading = fpmath.atan2(target[1], target[0]) if np.hypot(*target) > 1e-3 else 0.0
        v = speed * max(fpmath.sincos(heading)[1], 0.0)
        w = cfg.heading_gain * heading
        dt = self.control_period
        v0 = float(np.clip(np.nan_to_num(v0), 0.0, cfg.v_max))
        w0 = float(np.clip(np.nan_to_num(w0), -cfg.omega_max, cfg.omega_max))
        v = np.clip(v, v0 - cfg.dv_max * dt, v0 + cfg.dv_max * dt)
        w = np.clip(w, w0 - cfg.domega_max * dt, w0 + cfg.domega_max * dt)
        v = float(np.clip(np.nan_to_num(v), 0.0, cfg.v_max))
        w = float(np.clip(np.nan_to_num(w), -cfg.omega_max, cfg.omega_max))
        return np.array([v, w])
