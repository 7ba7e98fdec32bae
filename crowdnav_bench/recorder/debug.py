"""Planner debug layers: a planner's robot-frame trajectories drawn in the world frame.

Planners never import rerun (docs/architecture.md, "Rules the code keeps"); they leave arrays
in ``planner.debug`` and this module turns the ones it knows into line strips. Known keys and
how they are drawn, after the CrowdSurfer paper's qualitative figure:

* ``prior`` / ``prior_samples`` (CrowdSurfer's VQ-VAE samples), ``samples`` (PRIEST's Gaussian
  samples), ``rollouts`` (DWA): grey;
* ``projected`` / ``refined`` (after PRIEST's projection): green;
* ``chosen`` (the trajectory driven), or DWA's ``rollouts[best]``: red;
* ``subgoal`` / ``target`` (a single point): a small red-outlined marker.

Trajectory arrays are ``(N, T, 2)`` (or ``(T, 2)`` for one), robot frame at the moment the
planner acted. Layers are thinned (at most `DebugConfig.max_trajectories` per layer, every
``time_stride``-th point) because hundreds of samples per step would dominate the file size.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import rerun as rr

from crowdnav_bench.recorder import entities as E


@dataclass(frozen=True)
class Layer:
    name: str
    colour: E.RGB
    radius: float  # m, half-width of the drawn line
    draw_order: float  # higher on top; rerun draws 2D lines at 20 and points at 30 by default


# Above the walls and the global path (lines, 20), below pedestrians and robot (points, 30).
PRIOR = Layer("prior", E.PRIOR_COLOUR, 0.01, 21.0)
SAMPLES = Layer("samples", E.PRIOR_COLOUR, 0.01, 21.0)
REFINED = Layer("refined", E.REFINED_COLOUR, 0.015, 22.0)
CHOSEN = Layer("chosen", E.CHOSEN_COLOUR, 0.04, 23.0)
KNOWN: dict[str, Layer] = {
    "prior": PRIOR,
    "prior_samples": PRIOR,
    "samples": SAMPLES,
    "rollouts": SAMPLES,
    "projected": REFINED,
    "refined": REFINED,
    "chosen": CHOSEN,
}
POINT_KEYS = ("subgoal", "target")
STYLE = {layer.name: layer for layer in KNOWN.values()}
LAYER_NAMES = (*sorted(STYLE), "subgoal")


@dataclass(frozen=True)
class DebugConfig:
    max_trajectories: int = 24
    time_stride: int = 2

    def __post_init__(self) -> None:
        if self.max_trajectories < 1 or self.time_stride < 1:
            raise ValueError("max_trajectories and time_stride must be >= 1")


def to_world(points: np.ndarray, pose: Sequence[float]) -> np.ndarray:
    """Robot-frame points (..., 2) to the world frame at ``pose`` (x, y, yaw)."""
    x, y, yaw = (float(v) for v in pose)
    c, s = math.cos(yaw), math.sin(yaw)
    # row vectors: [px, py] @ [[c, s], [-s, c]] = [c px - s py, s px + c py]
    return np.asarray(points, dtype=np.float64) @ np.array([[c, s], [-s, c]]) + (x, y)


def _trajectories(value: Any) -> np.ndarray | None:
    arr = np.asarray(value) if value is not None else None
    if arr is None or arr.dtype.kind not in "fiu" or arr.shape[-1:] != (2,):
        return None
    if arr.ndim == 2:
        arr = arr[None]
    if arr.ndim != 3 or arr.shape[1] < 2:
        return None
    return arr


@functools.lru_cache(maxsize=64)
def _thin_index(n: int, points: int, cfg: DebugConfig) -> tuple[np.ndarray, np.ndarray]:
    """Which trajectories and which points of each to keep; the same shapes recur every step."""
    rows = np.arange(n)
    if n > cfg.max_trajectories:  # evenly spread, so the subset shows the whole distribution
        rows = np.linspace(0, n - 1, cfg.max_trajectories).round().astype(int)
    keep = np.arange(0, points, cfg.time_stride)
    if keep[-1] != points - 1:  # keep the end point: where a trajectory leads matters
        keep = np.append(keep, points - 1)
    return rows, keep


def _thin(arr: np.ndarray, cfg: DebugConfig) -> np.ndarray:
    rows, keep = _thin_index(arr.shape[0], arr.shape[1], cfg)
    return arr[rows[:, None], keep[None, :]]


def robot_frame_layers(debug: Mapping[str, Any]) -> dict[str, tuple[Layer, np.ndarray]]:
    """The known trajectory layers of one ``planner.debug``, robot frame, unthinned."""
    out: dict[str, tuple[Layer, np.ndarray]] = {}
    for key, layer in KNOWN.items():
        arr = _trajectories(debug.get(key))
        if arr is not None and layer.name not in out:
            out[layer.name] = (layer, arr)
    best = debug.get("best")
    rollouts = _trajectories(debug.get("rollouts"))
    if "chosen" not in out and rollouts is not None and isinstance(best, int | np.integer):
        if 0 <= int(best) < len(rollouts):
            out["chosen"] = (CHOSEN, rollouts[int(best)][None])
    return out


def debug_layers(
    debug: Mapping[str, Any] | None, pose: Sequence[float], cfg: DebugConfig
) -> dict[str, np.ndarray]:
    """Layer name -> world-frame float32 array for everything drawable in ``debug``:
    (M, T, 2) strips for trajectory layers, (1, 2) for the ``subgoal`` point."""
    if not debug:
        return {}
    out: dict[str, np.ndarray] = {}
    for name, (_, arr) in robot_frame_layers(debug).items():
        out[name] = to_world(_thin(arr, cfg), pose).astype(np.float32)
    for key in POINT_KEYS:
        try:
            point = np.asarray(debug.get(key, ()), dtype=np.float64)
        except (TypeError, ValueError):
            continue
        if point.shape == (2,) and np.all(np.isfinite(point)):
            out["subgoal"] = to_world(point[None], pose).astype(np.float32)
            break
    return out


def layer_style(name: str) -> rr.AsComponents:
    """Static look of one layer; the per-step rows carry only geometry."""
    if name == "subgoal":
        return rr.Points2D.from_fields(radii=0.08, colors=E.CHOSEN_COLOUR, draw_order=31.0)
    layer = STYLE[name]
    return rr.LineStrips2D.from_fields(
        radii=layer.radius, colors=layer.colour, draw_order=layer.draw_order
    )


def layer_archetype(name: str) -> type[rr.AsComponents]:
    return rr.Points2D if name == "subgoal" else rr.LineStrips2D


def layer_fields(name: str, value: np.ndarray) -> dict[str, np.ndarray]:
    """The per-step fields of a layer's row (an empty row clears the layer at that step)."""
    return {"positions": value} if name == "subgoal" else {"strips": value}


def empty_layer(name: str, like: np.ndarray | None) -> np.ndarray:
    if name == "subgoal":
        return np.zeros((0, 2), np.float32)
    points = like.shape[1] if like is not None and like.ndim == 3 else 2
    return np.zeros((0, points, 2), np.float32)
