"""Collect CrowdSurfer's expert demonstrations: a privileged PRIEST drives, we keep what it drove.

Run ``python -m crowdnav_bench.planners.crowdsurfer.data.collect`` (``--help`` for settings).

The expert is `PriestOracle` (``planners/priest/oracle.py``): PRIEST with a large budget (160
samples x 12 iterations), the global plan, and the crowd's simulated future instead of a
constant-velocity extrapolation of the tracks (one rollout of the crowd serves 5 planning steps).
``--expert priest`` is the earlier expert: the same PRIEST on the simulator's ground-truth
pedestrian tracks (positions and velocities, no perception noise). It drives the robot in Lobby
with 35 pedestrians between random start/goal pairs, trial after trial through a running crowd.
Every control step's observation goes through CrowdSurfer's `FeatureBuilder`; a sample pairs the
features at time t with the trajectory the robot *actually drove* over the next 5 s, in the robot
frame at t, fitted to the degree-10 Bernstein basis. Only windows that end before the trial ends
are kept, and a trial that ends in a collision also loses its last `COLLISION_MARGIN` seconds
before the window end, so the data holds no driving that led into a collision.

Shards from number `shards` on (`obstacle_shards` of them) add `obstacles` unmapped obstacles on
likely paths (`obstacles.py`), placed from the shard's seed; the global plan ignores them, so
there the expert shows how to leave the path and pass an obstacle. The last `sparse_shards`
shards place `sparse_obstacles` obstacles among only `sparse_peds` pedestrians, and each trial
drives the route an obstacle was placed on, so it has to leave the path to pass it. In the full
crowd with random trials a pedestrian is nearly always close by and the robot seldom meets an
obstacle, so a clear view of one ahead (the expert passing it on one side or the other) is rare.

Work is split into shards (one env seed and a fixed number of trials each), written atomically
as ``shard_NNNNN.npz``; a rerun skips finished shards, so collection resumes where it stopped.
Shards run in parallel worker processes; ``summary.json`` totals what was collected.
"""

from __future__ import annotations

import json
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from crowdnav_bench.repository import repo_path

from ..options import parse_settings
from .dataset import obstacle_ahead

HORIZON = 5.0  # s of driven trajectory per sample
COLLISION_MARGIN = 2.0  # s of driving before a collision that no sample may contain
DEGREE = 10
PLACEMENT_ATTEMPTS = 3  # of placing a shard's obstacles, each continuing the shard's rng
ROUTE_END_CLEARANCE = 1.0  # m from a sparse shard's trial start or goal to any obstacle


@dataclass(frozen=True)
class CollectSettings:
    out: str = str(repo_path("data", "crowdsurfer_oracle"))  # the shipped weights' data
    world: str = "lobby"
    peds: int = 35
    shards: int = 96
    obstacle_shards: int = 40
    obstacles: int = 8
    sparse_shards: int = 24
    sparse_obstacles: int = 16
    sparse_peds: int = 5
    trials_per_shard: int = 8
    seed: int = 1000
    workers: int = 2
    expert: str = "oracle"  # PriestOracle (the crowd's simulated future), or "priest" (tracks)
    expert_samples: int = 160
    expert_iterations: int = 12
    expert_every: int = 5  # oracle: planning steps served by one rollout of the crowd
    # oracle: cap the speed to what stops short of the wall / the person ahead
    # (PriestOracle.command)
    expert_wall_brake: bool = False
    expert_pedestrian_brake: bool = False
    control_period: float = 0.1


def fit_window(poses: np.ndarray, control_period: float) -> np.ndarray:
    """Bernstein coefficients (2, DEGREE + 1) of world poses (k, 3) driven from poses[0] on,
    expressed in the robot frame of poses[0]; time runs 0, dt, 2 dt, ... over `HORIZON`."""
    from crowdnav_bench.planners.priest.bernstein import bernstein_matrix

    x0, y0, th = poses[0]
    c, s = np.cos(th), np.sin(th)
    dx, dy = poses[:, 0] - x0, poses[:, 1] - y0
    local = np.stack([c * dx + s * dy, -s * dx + c * dy], axis=1)
    tau = np.arange(len(poses)) * control_period / HORIZON
    coeffs, *_ = np.linalg.lstsq(bernstein_matrix(DEGREE, tau), local, rcond=None)
    return coeffs.T


def window_starts(num_poses: int, steps: int, outcome: str | None, control_period: float):
    """Start indices of the kept windows of one trial with poses 0..num_poses-1."""
    last = num_poses - 1 - steps
    if outcome in ("pedestrian_collision", "static_collision"):
        last -= int(round(COLLISION_MARGIN / control_period))
    return range(0, max(last + 1, 0))


SHARD_KINDS = ("plain", "obstacle", "sparse_obstacle")


def shard_kind(cfg: CollectSettings, shard: int) -> str:
    """Which of `SHARD_KINDS` shard number `shard` is (they are numbered in that order)."""
    if shard < cfg.shards:
        return "plain"
    return "obstacle" if shard < cfg.shards + cfg.obstacle_shards else "sparse_obstacle"


def make_env(cfg: CollectSettings, shard: int):
    return make_trials(cfg, shard)[0]


def make_trials(cfg: CollectSettings, shard: int):
    """The env of shard `shard` and, for sparse obstacle shards, the reset options of each trial
    (start and goal of the route an obstacle was placed on; None: random trials)."""
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv, resolve_world

    from .obstacles import reach, with_path_obstacles

    world, kind = resolve_world(cfg.world), shard_kind(cfg, shard)
    peds, obstacles = {
        "plain": (cfg.peds, 0), "obstacle": (cfg.peds, cfg.obstacles),
        "sparse_obstacle": (cfg.sparse_peds, cfg.sparse_obstacles),
    }[kind]  # fmt: skip
    routes = ()
    if obstacles:
        rng = np.random.default_rng(env_seed(cfg, shard))
        for attempt in range(PLACEMENT_ATTEMPTS):
            try:  # a crowded draw can leave no room for the last few; draw again from rng
                world, routes = with_path_obstacles(world, rng, obstacles)
                break
            except ValueError:
                if attempt == PLACEMENT_ATTEMPTS - 1:
                    raise
    env = CrowdNavEnv(
        world=world, num_pedestrians=peds, global_plan=True, changed_map=kind != "plain",
        control_period=cfg.control_period,
    )  # fmt: skip
    if kind != "sparse_obstacle":
        return env, None
    # A later obstacle may have been placed on an earlier route's end; such routes are skipped.
    centres = np.array([o.center for o in world.unmapped_obstacles])
    sizes = np.array([reach(o) for o in world.unmapped_obstacles])

    def clear(p: np.ndarray) -> bool:
        return bool(np.all(np.hypot(*(centres - p).T) - sizes >= ROUTE_END_CLEARANCE))

    # Facing the route's end: the trial's first seconds go to the obstacle, not to turning.
    trials = [{"start": (*a, float(np.arctan2(*(b - a)[::-1]))), "goal": tuple(b)}
              for a, b in routes if clear(a) and clear(b)]  # fmt: skip
    if not trials:
        raise ValueError(f"shard {shard}: every obstacle route starts or ends at an obstacle")
    return env, [trials[k % len(trials)] for k in range(cfg.trials_per_shard)]


def make_expert(cfg: CollectSettings, env=None):
    """The expert that drives: PRIEST on the ground-truth tracks (``expert="priest"``), or
    `PriestOracle` on the crowd's simulated future (``"oracle"``; it reads `env`'s simulator)."""
    budget = {"num_samples": cfg.expert_samples, "iterations": cfg.expert_iterations}
    if cfg.expert == "oracle":
        from crowdnav_bench.planners.priest.oracle import PriestOracle

        if env is None:
            raise ValueError("the oracle expert needs the env it drives in")
        return PriestOracle(
            env=env, every=cfg.expert_every, wall_brake=cfg.expert_wall_brake,
            pedestrian_brake=cfg.expert_pedestrian_brake, **budget,
        )  # fmt: skip
    if cfg.expert != "priest":
        raise ValueError(f"expert must be 'priest' or 'oracle', got {cfg.expert!r}")
    from crowdnav_bench.planners.priest import PriestPlanner

    return PriestPlanner(**budget)


def env_seed(cfg: CollectSettings, shard: int) -> int:
    return cfg.seed + shard


def expert_seed(cfg: CollectSettings, shard: int, trial: int) -> int:
    return cfg.seed * 7919 + shard * 101 + trial


def collect_shard(settings: CollectSettings, shard: int) -> dict:
    from ..features import FeatureBuilder

    cfg = settings
    env, routes = make_trials(cfg, shard)
    expert = make_expert(cfg, env)
    builder = FeatureBuilder(cfg.control_period)
    steps = int(round(HORIZON / cfg.control_period))
    rows: dict[str, list] = {"occupancy": [], "pedestrians": [], "heading": [], "coeffs": []}
    outcomes: list[str] = []
    driven = 0
    for trial in range(cfg.trials_per_shard):
        options = dict(routes[trial]) if routes else {}
        if not trial:
            obs, info = env.reset(seed=env_seed(cfg, shard), options=options)
        else:
            keep = outcomes[-1] not in ("pedestrian_collision", "static_collision")
            obs, info = env.reset(options={**options, "keep_crowd": True} if keep else options)
        expert.reset({"seed": expert_seed(cfg, shard, trial)})
        builder.reset()
        feats, poses = [], [info["pose"].copy()]
        while True:
            f = builder(obs)
            feats.append(f)
            obs, _, terminated, truncated, info = env.step(expert.act(obs))
            poses.append(info["pose"].copy())
            if terminated or truncated:
                break
        outcomes.append(info["outcome"])
        driven += len(feats)
        poses = np.asarray(poses)
        for k in window_starts(len(poses), steps, info["outcome"], cfg.control_period):
            rows["occupancy"].append(np.packbits(feats[k].occupancy.reshape(-1)))
            rows["pedestrians"].append(feats[k].pedestrians)
            rows["heading"].append(feats[k].heading)
            rows["coeffs"].append(fit_window(poses[k : k + steps + 1], cfg.control_period))
    n = len(rows["coeffs"])
    arrays = {
        "occupancy": np.asarray(rows["occupancy"], np.uint8).reshape(n, -1),
        "pedestrians": np.asarray(rows["pedestrians"], np.float32).reshape(n, 5, 10, 5),
        "heading": np.asarray(rows["heading"], np.float32).reshape(n, -1),
        "coeffs": np.asarray(rows["coeffs"], np.float32).reshape(n, 2, DEGREE + 1),
    }
    stats = {
        "shard": shard,
        "samples": n,
        "steps": driven,
        "trials": len(outcomes),
        "successes": outcomes.count("success"),
        "pedestrian_collisions": outcomes.count("pedestrian_collision"),
        "static_collisions": outcomes.count("static_collision"),
        "timeouts": outcomes.count("timeout"),
    }
    path = Path(cfg.out) / f"shard_{shard:05d}.npz"
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez_compressed(tmp, **arrays, stats=json.dumps(stats))
    os.replace(tmp, path)
    return stats


def _totals(stats: list[dict], control_period: float) -> dict:
    total = {k: sum(s[k] for s in stats) for k in stats[0] if k != "shard"} if stats else {}
    return {
        "shards": len(stats),
        **total,
        "hours_driven": total.get("steps", 0) * control_period / 3600.0,
        "expert_success_rate": total.get("successes", 0) / max(total.get("trials", 0), 1),
    }


def summarise(out: Path, settings: CollectSettings) -> dict:
    stats = []
    for path in sorted(out.glob("shard_*.npz")):
        with np.load(path, allow_pickle=False) as data:  # stats: a JSON string
            shard = json.loads(str(data["stats"]))
            # Samples with an obstacle to pass ahead: what the obstacle shards are for.
            shard["obstacle_ahead"] = int(obstacle_ahead(data["occupancy"]).sum())
        stats.append(shard)
    by_kind = {
        kind: _totals([s for s in stats if shard_kind(settings, s["shard"]) == kind],
                      settings.control_period)
        for kind in SHARD_KINDS
    }  # fmt: skip
    summary = {
        "settings": asdict(settings),
        **_totals(stats, settings.control_period),
        "by_kind": by_kind,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


# Settings that do not change what a shard holds: a resume may differ in these.
RUN_ONLY = ("workers", "out")


def check_settings(out: Path, settings: CollectSettings) -> None:
    """Record the settings in ``out/settings.json``, or refuse to add shards to a directory
    collected with other settings (a resume skips finished shards, which would then mix data
    from two experts or worlds), naming the fields that differ."""
    path = out / "settings.json"
    mine = {k: v for k, v in asdict(settings).items() if k not in RUN_ONLY}
    if not path.exists():
        if any(out.glob("shard_*.npz")):
            raise SystemExit(f"{out}: holds shards but no settings.json; collect into a new --out")
        path.write_text(json.dumps(mine, indent=2) + "\n")
        return
    stored = {k: v for k, v in json.loads(path.read_text()).items() if k not in RUN_ONLY}
    differ = sorted(k for k in mine.keys() | stored.keys() if mine.get(k) != stored.get(k))
    if differ:
        detail = ", ".join(f"{k}: {stored.get(k)!r} there, {mine.get(k)!r} now" for k in differ)
        raise SystemExit(f"{path}: collected with other settings ({detail}); use a new --out")


def collect(settings: CollectSettings) -> dict:
    from tqdm import tqdm

    out = Path(settings.out)
    out.mkdir(parents=True, exist_ok=True)
    check_settings(out, settings)
    total = settings.shards + settings.obstacle_shards + settings.sparse_shards
    todo = [i for i in range(total) if not (out / f"shard_{i:05d}.npz").exists()]
    if todo:
        with ProcessPoolExecutor(settings.workers) as pool:
            jobs = [pool.submit(_collect_one_thread, settings, i) for i in todo]
            bar = tqdm(as_completed(jobs), total=len(jobs), desc="expert shards", unit="shard")
            for job in bar:
                s = job.result()
                bar.set_postfix(samples=s["samples"], success=f"{s['successes']}/{s['trials']}")
    return summarise(out, settings)


def _collect_one_thread(settings: CollectSettings, shard: int) -> dict:
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):  # one shard per core
        return collect_shard(settings, shard)


def main(argv: list[str] | None = None) -> None:
    settings = parse_settings(CollectSettings, argv, __doc__.split("\n")[0])
    t0 = time.perf_counter()
    summary = collect(settings)
    summary.pop("settings")
    print(json.dumps(summary, indent=2))
    print(f"wall time {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
