"""What an env is built from, at construction and at a seeded reset: its world (built-ins
cached per process), its prior-map planner and start/goal sampler (shared per world), its
simulator settings, and the pedestrian tracker its perception mode asks for."""

from __future__ import annotations

import functools
import os

import numpy as np

from crowdnav_bench.envs.versions import EnvVersion
from crowdnav_bench.sim.config import SimConfig, replace_nested
from crowdnav_bench.sim.global_planner import GlobalPlanner
from crowdnav_bench.sim.perception import Tracker
from crowdnav_bench.sim.scan_tracker import ScanTracker
from crowdnav_bench.world.grid import FreeSpace
from crowdnav_bench.world.loader import load_world
from crowdnav_bench.world.schema import World


@functools.lru_cache(maxsize=32)
def _builtin_world(name: str) -> World:
    return load_world(name)


@functools.lru_cache(maxsize=16)
def planning_parts(
    world: World, robot_radius: float, search: str
) -> tuple[GlobalPlanner, FreeSpace]:
    """Prior-map planner and start/goal sampler of a world, shared by envs in one process."""
    planner = GlobalPlanner(world, robot_radius, search=search)
    return planner, FreeSpace(world, robot_radius, clearance=0.5)


def resolve_world(world: str | os.PathLike | World) -> World:
    """A `World` from a built-in name, a world-file path (a ``.xml`` one is a PEDSIM scenario,
    imported with the importer's defaults) or a `World` itself."""
    if isinstance(world, World):
        return world
    suffixes = (".yaml", ".yml", ".xml")
    if isinstance(world, str) and os.sep not in world and not world.lower().endswith(suffixes):
        return _builtin_world(world.lower())
    return load_world(world)


PERCEPTION_STREAM = 0x70657263  # "perc": the noisy tracker's stream of the episode seed


def make_tracker(cfg: SimConfig, world: World) -> Tracker | ScanTracker:
    if cfg.perception.mode == "from_scan":
        return ScanTracker(cfg.perception, cfg.lidar, world, cfg.crowd.radius,
                           cfg.tracking_radius, cfg.max_tracked)  # fmt: skip
    return Tracker(cfg.perception, cfg.tracking_radius, cfg.max_tracked)


def perception_rng(np_random, seed: int | None, current):
    """The noisy tracker's Generator: a stream of its own from the episode seed (so it leaves
    the env's ``np_random`` alone), renewed on a seeded reset, kept otherwise."""
    if seed is None and current is not None:
        return None  # keep the running stream
    entropy = np_random.bit_generator.seed_seq.entropy
    return np.random.default_rng(np.random.SeedSequence([entropy, PERCEPTION_STREAM]))


def build_sim_config(
    sim_config: SimConfig | dict | None, control_period: float | None, version: EnvVersion
) -> SimConfig:
    if isinstance(sim_config, SimConfig):
        cfg = sim_config
    else:
        cfg = replace_nested(SimConfig(), crowd=dict(version.crowd))
    if isinstance(sim_config, dict):
        cfg = replace_nested(cfg, **sim_config)
    elif sim_config is not None and not isinstance(sim_config, SimConfig):
        raise TypeError(
            f"sim_config must be a SimConfig or a dict, got {type(sim_config).__name__}"
        )
    if control_period is not None:
        cfg = replace_nested(cfg, control_period=float(control_period))
    cfg.substeps  # noqa: B018 - validates control_period against physics_dt early
    return cfg
