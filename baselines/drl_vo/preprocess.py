"""DRL-VO's observation: pooled scan history, pedestrian kinematic map and sub-goal.

One `DrlVoPreprocessor` turns the env's raw observations into the network's input, both during
training (through `DrlVoObservation`, a gymnasium wrapper) and at inference (inside the
``drl_vo`` planner), so the two can never drift apart.

Layout of the output (all float32, normalised to [-1, 1] as in DRL-VO's MaxAbsScaler step):

* ``image`` (3, 80, 80): channels 0 and 1 are the pedestrian kinematic map (vx, vy in the robot
  frame), channel 2 the scan map.
  - Pedestrian map: 80 x 80 cells of 0.25 m over 20 m ahead (x in [0, 20)) by 20 m wide
    (y in [-10, 10)); cell [row, col] = [floor(x / 0.25), floor((y + 10) / 0.25)] holds the
    velocity of the pedestrian in it, divided by 2 m/s and clipped (empty cells read 0, as in
    the original, where the scaler maps a zero velocity to 0).
  - Scan map: the front 180 deg of the scan (720 beams, right to left), clipped to 30 m, for
    each of the last 10 control steps pooled into 80 sectors of 9 beams: row 2k holds the
    sector minima of scan k (oldest first), row 2k + 1 the sector means; the 20 x 80 block is
    tiled 4 times along the rows to 80 x 80 and scaled as 2 r / 30 - 1.
* ``goal`` (2,): the sub-goal 2 m of arc ahead on the global path (the trial goal when it is
  nearer), robot frame, divided by 2 m and clipped.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from crowdnav_bench.baselines.classical.common import path_point


@dataclass(frozen=True)
class PreprocessConfig:
    """DRL-VO's input geometry (Xie and Dames, T-RO 2023); changing it changes the network."""

    front_fov: float = math.pi  # rad of the scan kept, centred on the heading
    front_beams: int = 720
    history: int = 10  # scans stacked (0.5 s at the planner's 20 Hz)
    bins: int = 80
    tiles: int = 4  # 2 * history * tiles rows = 80
    scan_clip: float = 30.0  # m; the scaler maps [0, scan_clip] to [-1, 1]
    map_cells: int = 80
    cell_size: float = 0.25  # m
    velocity_scale: float = 2.0  # m/s mapped to 1
    subgoal_distance: float = 2.0  # m of arc along the global path
    goal_scale: float = 2.0  # m mapped to 1

    def __post_init__(self) -> None:
        if self.front_beams % self.bins:
            raise ValueError(f"front_beams {self.front_beams} is not a multiple of bins")
        if 2 * self.history * self.tiles != self.map_cells:
            raise ValueError("2 * history * tiles must equal map_cells (a square input)")


def front_indices(lidar: Mapping[str, Any], cfg: PreprocessConfig) -> slice:
    """The beams covering [-front_fov / 2, front_fov / 2), as a slice of the env's scan."""
    increment = float(lidar["angle_increment"])
    start = round((-cfg.front_fov / 2 - float(lidar["angle_min"])) / increment)
    stop = start + cfg.front_beams
    if start < 0 or stop > int(lidar["num_beams"]):
        raise ValueError(
            f"the scan ({lidar['num_beams']} beams from {lidar['angle_min']:.3f} rad) does not "
            f"cover DRL-VO's front {math.degrees(cfg.front_fov):.0f} deg in {cfg.front_beams} beams"
        )
    return slice(start, stop)


def pool_scan(front: np.ndarray, cfg: PreprocessConfig) -> np.ndarray:
    """(2, bins) sector minima and means of one front scan, in metres, clipped to scan_clip."""
    r = np.clip(np.nan_to_num(front, nan=cfg.scan_clip, posinf=cfg.scan_clip), 0, cfg.scan_clip)
    sectors = r.reshape(cfg.bins, -1)
    return np.stack([sectors.min(axis=1), sectors.mean(axis=1)]).astype(np.float32)


def scan_map(block: np.ndarray, cfg: PreprocessConfig) -> np.ndarray:
    """(map_cells, map_cells) normalised scan map from the (2 * history, bins) pooled block."""
    tiled = np.tile(np.asarray(block, np.float32), (cfg.tiles, 1))
    return (2.0 * tiled / cfg.scan_clip - 1.0).astype(np.float32)


def pedestrian_map(pedestrians: np.ndarray, mask: np.ndarray, cfg: PreprocessConfig) -> np.ndarray:
    """(2, map_cells, map_cells) normalised (vx, vy) of the tracked pedestrians ahead."""
    out = np.zeros((2, cfg.map_cells, cfg.map_cells), np.float32)
    peds = np.asarray(pedestrians, np.float64)
    # A valid-flagged row with NaN or inf is a broken track: its NaN velocity would reach the
    # network and make its action NaN. Drop it, as the classical planners do.
    peds = peds[(np.asarray(mask) > 0.5) & np.isfinite(peds).all(axis=1)]
    if len(peds) == 0:
        return out
    half_width = cfg.map_cells * cfg.cell_size / 2.0
    rows = np.floor(peds[:, 0] / cfg.cell_size).astype(np.int64)
    cols = np.floor((peds[:, 1] + half_width) / cfg.cell_size).astype(np.int64)
    inside = (rows >= 0) & (rows < cfg.map_cells) & (cols >= 0) & (cols < cfg.map_cells)
    # Tracks come nearest first; writing them in reverse lets the nearest win a shared cell.
    rows, cols, vel = rows[inside][::-1], cols[inside][::-1], peds[inside][::-1, 2:4]
    scaled = np.clip(vel / cfg.velocity_scale, -1.0, 1.0)
    out[0, rows, cols] = scaled[:, 0]
    out[1, rows, cols] = scaled[:, 1]
    return out


def compose_image(
    block: np.ndarray, pedestrians: np.ndarray, mask: np.ndarray, cfg: PreprocessConfig
) -> np.ndarray:
    """(3, map_cells, map_cells) network image from a pooled scan block and the tracks.

    Behaviour cloning stores only these compact parts per sample and rebuilds images per batch.
    """
    image = np.empty((3, cfg.map_cells, cfg.map_cells), np.float32)
    image[:2] = pedestrian_map(pedestrians, mask, cfg)
    image[2] = scan_map(block, cfg)
    return image


def subgoal(obs: Mapping[str, np.ndarray], cfg: PreprocessConfig) -> np.ndarray:
    """(2,) normalised sub-goal: `subgoal_distance` of arc along the path ahead."""
    point = path_point(obs, cfg.subgoal_distance)
    return np.clip(point / cfg.goal_scale, -1.0, 1.0).astype(np.float32)


def observation_space(cfg: PreprocessConfig = PreprocessConfig()) -> spaces.Dict:
    n = cfg.map_cells
    return spaces.Dict(
        {
            "image": spaces.Box(-1.0, 1.0, (3, n, n), np.float32),
            "goal": spaces.Box(-1.0, 1.0, (2,), np.float32),
        }
    )


class DrlVoPreprocessor:
    """Stateful (scan history) conversion of env observations to DRL-VO's input.

    Call `reset` at the start of every trial, then once per control step with the raw
    observation. The first scan of a trial fills the whole history, as the original does before
    ten scans have arrived.
    """

    def __init__(self, env_info: Mapping[str, Any], cfg: PreprocessConfig = PreprocessConfig()):
        self.cfg = cfg
        self.front = front_indices(env_info["lidar"], cfg)
        self._history: deque[np.ndarray] = deque(maxlen=cfg.history)

    def reset(self) -> None:
        self._history.clear()

    def __call__(self, obs: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        block = self.push_scan(obs["scan"])
        image = compose_image(block, obs["pedestrians"], obs["pedestrians_mask"], self.cfg)
        return {"image": image, "goal": subgoal(obs, self.cfg)}

    def push_scan(self, scan: np.ndarray) -> np.ndarray:
        """Add one raw scan to the history; returns the (2 * history, bins) pooled block."""
        pooled = pool_scan(np.asarray(scan)[self.front], self.cfg)
        if not self._history:
            self._history.extend([pooled] * self.cfg.history)
        else:
            self._history.append(pooled)
        return np.concatenate(list(self._history), axis=0)


class DrlVoObservation(gym.ObservationWrapper):
    """Gymnasium wrapper: the env's raw observation -> DRL-VO's ``image`` and ``goal``."""

    def __init__(self, env: gym.Env, cfg: PreprocessConfig = PreprocessConfig()):
        super().__init__(env)
        self.preprocessor = DrlVoPreprocessor(env.unwrapped.env_info(), cfg)
        self.observation_space = observation_space(cfg)

    def reset(self, **kwargs):
        self.preprocessor.reset()
        return super().reset(**kwargs)

    def observation(self, observation):
        return self.preprocessor(observation)
