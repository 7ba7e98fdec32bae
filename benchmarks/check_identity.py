"""Old-vs-new bit-identity check of the simulator: hashes of everything a step produces.

    python benchmarks/check_identity.py --old-rev HEAD [--steps 600] [--sizes 35,55,150]

Runs the same seeded episodes on this checkout and on ``--old-rev`` (installed beside it, as
ab_sites.py does) in child processes and compares, per world and crowd size, SHA-256
digests of every step's pedestrian positions and velocities, robot pose, the full observation
dict (lidar included), reward, flags and info. Random-pair resets (``env.reset()`` without
options) every ``--reset-every`` steps, so crowd spawning, start/goal sampling and the global plan
are covered too; a step whose episode ended resets at once. Exits non-zero on any difference.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import hashlib  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
WORLDS = ("lobby", "autolab", "pedsim/social_contexts.xml")


def _feed(h, value) -> None:
    """Hash a nested value exactly: arrays by dtype, shape and bytes, floats by their bits."""
    if isinstance(value, dict):
        for k in sorted(value):
            h.update(repr(k).encode())
            _feed(h, value[k])
    elif isinstance(value, (list, tuple)):
        h.update(f"[{len(value)}".encode())
        for v in value:
            _feed(h, v)
    elif isinstance(value, np.ndarray):
        h.update(f"{value.dtype}{value.shape}".encode())
        h.update(np.ascontiguousarray(value).tobytes())
    elif isinstance(value, float):
        h.update(np.float64(value).tobytes())
    else:
        h.update(repr(value).encode())


def episode_digests(world: str, peds: int, steps: int, reset_every: int, seed: int) -> dict:
    """Digests of one run: per-step hash chain plus separate reset/step/lidar digests."""
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv

    repo = HERE.parent
    target = str(repo / "worlds" / world) if world.endswith(".xml") else world
    env = CrowdNavEnv(world=target, num_pedestrians=peds)
    rng = np.random.default_rng(seed)
    full, resets, scans, paths = (hashlib.sha256() for _ in range(4))
    obs, info = env.reset(seed=seed)
    sim = env.sim

    def record(h, *values):
        _feed(h, [sim.ped_pos, sim.ped_vel, sim.robot.pose, sim.robot.v, sim.robot.omega, *values])

    record(resets, obs, info, env.global_path)
    _feed(paths, env.global_path)
    for k in range(steps):
        action = rng.uniform([0.0, -2.0], [1.0, 2.0])
        obs, reward, terminated, truncated, info = env.step(action)
        record(full, obs, reward, terminated, truncated, info)
        _feed(scans, obs["scan"])
        if terminated or truncated or (k + 1) % reset_every == 0:
            obs, info = env.reset()
            record(resets, obs, info, env.global_path)
            record(full, obs, info)
            _feed(paths, env.global_path)
    return {
        "all": full.hexdigest(),
        "resets": resets.hexdigest(),
        "scans": scans.hexdigest(),
        "paths": paths.hexdigest(),
    }


def child(args) -> None:
    out = {}
    for world in args.worlds.split(","):
        for n in (int(v) for v in args.sizes.split(",")):
            out[f"{world}/{n}"] = episode_digests(world, n, args.steps, args.reset_every, args.seed)
    print(json.dumps(out))


def run_child(args, site: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(site))
    command = [sys.executable, __file__, "--child", "--steps", str(args.steps), "--sizes",
               args.sizes, "--worlds", args.worlds, "--reset-every", str(args.reset_every),
               "--seed", str(args.seed)]  # fmt: skip
    out = subprocess.run(command, env=env, check=True, capture_output=True, text=True,
                         cwd=tempfile.gettempdir())  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--old-rev", help="git revision to compare against")
    p.add_argument("--old-site", help="an already installed old version (a --target folder)")
    p.add_argument("--new-site", help="the new version's folder (default: this working tree, "
                   "installed afresh into a temp folder)")  # fmt: skip
    p.add_argument("--steps", type=int, default=600)
    p.add_argument("--reset-every", type=int, default=100)
    p.add_argument("--sizes", default="35,55,150")
    p.add_argument("--worlds", default=",".join(WORLDS))
    p.add_argument("--seed", type=int, default=3)
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        child(args)
        return 0
    sys.path.insert(0, str(HERE))
    from ab_sites import install_old, install_tree

    if args.old_site:
        site = Path(args.old_site)
    elif args.old_rev:
        site = install_old(args.old_rev)
    else:
        p.error("--old-rev or --old-site is required")
    new_site = Path(args.new_site) if args.new_site else install_tree("crowdnav_identity_tree")
    old, new = run_child(args, site), run_child(args, new_site)
    bad = 0
    for key in old:
        same = {part: old[key][part] == new[key][part] for part in old[key]}
        bad += not all(same.values())
        verdict = (
            "identical"
            if all(same.values())
            else "DIFFERENT in " + ", ".join(part for part, ok in same.items() if not ok)
        )
        print(f"{key:36s} {args.steps} steps: {verdict}  ({new[key]['all'][:12]})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
