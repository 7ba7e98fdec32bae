"""Train DRL-VO with stable-baselines3 PPO in Lobby (35 pedestrians, random start/goal pairs).

Read top to bottom: settings, warm start, PPO with a callback that records the learning curve
and checkpoints, resume, validation (the training env is in ``training_env.py``). Run

    python -m crowdnav_bench.baselines.drl_vo.train            # resumes if a checkpoint exists
    python -m crowdnav_bench.baselines.drl_vo.train --hours 2.5
    python -m crowdnav_bench.baselines.drl_vo.train --validate a.pt b.pt   # pick weights
    python -m crowdnav_bench.baselines.drl_vo.train --set learning_rate=5e-5  # any setting

Files (under baselines/drl_vo/):
* ``checkpoints/drl_vo_latest.zip`` - the full PPO model (policy, value, optimizer state), with
  its SHA-256 in ``drl_vo_latest.zip.sha256``; ``checkpoints/state.json`` - timesteps,
  cumulative wall time, best success rate so far. A resume checks the checksum and loads the zip
  without unpickling anything (`checkpoint.load_checkpoint`).
* ``checkpoints/drl_vo_best.pt`` - the policy of the best rolling training success rate.
* ``checkpoints/drl_vo_dagger.pt`` - the warm start (written by ``imitation.py``).
* ``weights/drl_vo.pt`` - the planner's weights: a candidate picked with ``--validate``.
* ``learning_curve.csv`` / ``learning_curve.png`` - one row per PPO update.

Warm start: a fresh run clones the ``pure_pursuit`` baseline (``warm_start="pure_pursuit"``,
on states visited with noise injected into its commands, value head included) and starts PPO
from the clone; ``"dagger"`` starts from the policy ``imitation.py`` fits to the ``priest``
planner's commands, ``"weights"`` from any policy file. DRL-VO's public code likewise starts
PPO from a supervised pre-trained model. The policy's Gaussian mean is tanh-bounded
(``bounded_mean``, see `network.DrlVoPolicy`).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import time
from dataclasses import asdict, fields
from pathlib import Path

import numpy as np
import torch

from crowdnav_bench.artifacts import checksum_path, record_checksum
from crowdnav_bench.baselines.classical import PurePursuitPlanner

from .checkpoint import check_checkpoint, load_checkpoint
from .curve import append_curve_row, plot_curve, truncate_curve
from .imitation import behaviour_clone, record_episodes
from .network import DrlVoPolicy, policy_kwargs
from .settings import HERE, TrainSettings
from .training_env import make_raw_env, make_vec_env
from .weights import load_policy, save_policy_weights


def paths(s: TrainSettings) -> dict[str, Path]:
    out = Path(s.out_dir)
    return {
        "checkpoint": out / "checkpoints" / "drl_vo_latest.zip",
        "state": out / "checkpoints" / "state.json",
        # Best rolling training success; the planner's weights/drl_vo.pt is chosen from
        # candidates like this one with --validate and copied by hand.
        "best": out / "checkpoints" / "drl_vo_best.pt",
        "validated": out / "checkpoints" / "drl_vo_best_validated.pt",
        "warm_start": Path(s.warm_start_weights or out / "checkpoints" / "drl_vo_dagger.pt"),
        "curve_csv": out / "learning_curve.csv",
        "curve_png": out / "learning_curve.png",
    }


# ----------------------------------------------------------------------------- warm start
def collect_expert(s: TrainSettings) -> dict[str, np.ndarray]:
    """Pure-pursuit episodes with noisy execution; labels are the expert's clean commands."""
    env = make_raw_env(s)
    rng = np.random.default_rng(s.seed + 12345)
    parts, outcomes = [], []
    while sum(len(p["action"]) for p in parts) < s.bc_steps:
        first_seed = s.seed + 1_000_000 + len(outcomes)
        data, episode = record_episodes(env, PurePursuitPlanner(), None, 1, s.bc_noise, rng,
                                        first_seed)  # fmt: skip
        parts.append(data)
        outcomes += episode
    arrays = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    ok = outcomes.count("success") / max(len(outcomes), 1)
    print(f"[bc] {len(arrays['action'])} expert samples, {len(outcomes)} episodes, "
          f"noisy-expert success {ok:.2f}", flush=True)  # fmt: skip
    return arrays


def warm_start(model, s: TrainSettings) -> None:
    """Give a fresh PPO model its starting policy (see `TrainSettings.warm_start`)."""
    if s.warm_start in ("dagger", "weights"):
        path = paths(s)["warm_start"]
        if not path.exists():
            hint = (
                "run `python -m crowdnav_bench.baselines.drl_vo.imitation` first, or choose "
                "warm_start='pure_pursuit' or 'none'"
                if s.warm_start == "dagger"
                else "warm_start_weights must name an existing policy file"
            )
            raise FileNotFoundError(f"warm start {path} is missing: {hint}")
        cloned, meta = load_policy(path)
        if meta["network"] != s.network:
            raise ValueError(f"{path} holds a {meta['network']!r} network, not {s.network!r}")
        if meta["bounded_mean"] != s.bounded_mean:
            raise ValueError(
                f"{path} was fitted with bounded_mean={meta['bounded_mean']}, the settings ask "
                f"for {s.bounded_mean}: its actions would change; set bounded_mean to match"
            )
        model.policy.load_state_dict(cloned.state_dict())
    elif s.warm_start == "pure_pursuit":
        behaviour_clone(
            model.policy, collect_expert(s), epochs=s.bc_epochs, batch=s.bc_batch, lr=s.bc_lr,
            gamma=s.gamma, log_std_init=s.log_std_init, seed=s.seed,
        )  # fmt: skip
    with torch.no_grad():
        model.policy.log_std.fill_(s.log_std_init)


# ----------------------------------------------------------------------------- callback
def make_callback(s: TrainSettings, state: dict, started: float):
    from stable_baselines3.common.callbacks import BaseCallback

    files = paths(s)

    class CurveAndCheckpoint(BaseCallback):
        """Episode outcomes -> curve rows each update; checkpoints by wall time; best weights."""

        def __init__(self):
            super().__init__()
            self.episodes: list[tuple[str, float, int]] = list(map(tuple, state.get("recent", [])))
            self.last_checkpoint = time.time()
            self.last_row = (time.time(), 0)

        def _on_training_start(self) -> None:
            self.last_row = (time.time(), self.model.num_timesteps)  # resumed runs start late
            every = max(s.validate_every, 1)
            self.next_validation = (self.model.num_timesteps // every + 1) * every

        def _on_step(self) -> bool:
            for info in self.locals["infos"]:
                if "episode" in info:
                    ep = info["episode"]
                    self.episodes.append((str(info.get("outcome")), float(ep["r"]), int(ep["l"])))
                    state["episodes"] += 1
            self.episodes = self.episodes[-s.curve_window :]
            return time.time() - started < s.max_hours * 3600

        def _on_rollout_start(self) -> None:
            torch.set_num_threads(s.torch_threads)

        def _on_rollout_end(self) -> None:
            torch.set_num_threads(s.update_threads or s.torch_threads)  # the update comes next
            if not self.episodes:
                return
            now = time.time()
            outcomes = [e[0] for e in self.episodes]
            k = len(outcomes)
            elapsed = state["wall_s"] + now - started
            rate = (self.model.num_timesteps - self.last_row[1]) / max(now - self.last_row[0], 1e-9)
            self.last_row = (now, self.model.num_timesteps)
            success = outcomes.count("success") / k
            row = {
                "timesteps": self.model.num_timesteps,
                "wall_s": round(elapsed, 1),
                "episodes": state["episodes"],
                "success_rate": round(success, 4),
                "collision_rate": round(sum(o.endswith("collision") for o in outcomes) / k, 4),
                "timeout_rate": round(outcomes.count("timeout") / k, 4),
                "mean_reward": round(float(np.mean([e[1] for e in self.episodes])), 3),
                "mean_length": round(float(np.mean([e[2] for e in self.episodes])), 1),
                "steps_per_s": round(rate, 1),
            }
            append_curve_row(files["curve_csv"], row)
            plot_curve(files["curve_csv"], files["curve_png"])
            print(f"[ppo] {row}", flush=True)
            if k >= s.curve_window and success > state["best_success"]:
                state["best_success"] = success
                meta = {"timesteps": self.model.num_timesteps, "success": success}
                save_policy_weights(self.model.policy, files["best"], s.network, meta)
            if s.validate_every and self.model.num_timesteps >= self.next_validation:
                self.next_validation += s.validate_every
                self.validate_policy()
            if now - self.last_checkpoint > s.checkpoint_minutes * 60:
                self.checkpoint()

        def validate_policy(self) -> None:
            steps = self.model.num_timesteps
            candidate = files["validated"].with_name("drl_vo_candidate.pt")
            save_policy_weights(self.model.policy, candidate, s.network, {"timesteps": steps})
            outcomes = validate([str(candidate)], s.validate_episodes, s)[str(candidate)]
            rate = outcomes.get("success", 0) / s.validate_episodes
            state.setdefault("validations", []).append([steps, rate])
            if rate > state.get("best_validated", -1.0):
                state["best_validated"] = rate
                meta = {"timesteps": steps, "validated_success": rate}
                save_policy_weights(self.model.policy, files["validated"], s.network, meta)
            for path in (candidate, checksum_path(candidate)):
                path.unlink(missing_ok=True)

        def checkpoint(self) -> None:
            save_checkpoint(self.model, state, self.episodes, s, started)
            if s.snapshot_dir:
                steps = self.model.num_timesteps
                snapshot = Path(s.snapshot_dir) / f"drl_vo_{steps}.pt"
                save_policy_weights(self.model.policy, snapshot, s.network, {"timesteps": steps})
            self.last_checkpoint = time.time()

    return CurveAndCheckpoint()


def save_checkpoint(model, state: dict, episodes: list, s: TrainSettings, started: float) -> None:
    """Model and state, each written to a temporary file first so a kill never corrupts them."""
    files = paths(s)
    files["checkpoint"].parent.mkdir(parents=True, exist_ok=True)
    tmp = files["checkpoint"].with_name("drl_vo_latest.tmp.zip")
    model.save(tmp)
    os.replace(tmp, files["checkpoint"])
    record_checksum(files["checkpoint"])
    snapshot = {**state, "timesteps": model.num_timesteps,
                "wall_s": round(state["wall_s"] + time.time() - started, 1),
                "recent": [list(e) for e in episodes], "settings": asdict(s)}  # fmt: skip
    tmp_state = files["state"].with_suffix(".tmp")
    tmp_state.write_text(json.dumps(snapshot, indent=1))
    os.replace(tmp_state, files["state"])
    print(f"[ckpt] {model.num_timesteps} steps -> {files['checkpoint']}", flush=True)


# ----------------------------------------------------------------------------- main
def train(s: TrainSettings) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.utils import set_random_seed

    torch.set_num_threads(s.torch_threads)
    files = paths(s)
    started = time.time()
    resume = files["checkpoint"].exists() and files["state"].exists()
    if resume:
        check_checkpoint(files["checkpoint"])  # before the env workers start
    state = json.loads(files["state"].read_text()) if resume else {}
    state.setdefault("wall_s", 0.0)
    state.setdefault("best_success", 0.0)
    state.setdefault("episodes", 0)
    # A resumed run reseeds with the step count so it does not replay the first run's episodes.
    seed = s.seed + int(state.get("timesteps", 0))
    set_random_seed(seed)
    venv = make_vec_env(s, seed)
    if resume:
        model = load_checkpoint(files["checkpoint"], state, s, env=venv)
        truncate_curve(files["curve_csv"], model.num_timesteps)
        print(f"[resume] {model.num_timesteps} steps from {files['checkpoint']}", flush=True)
    else:
        model = PPO(
            DrlVoPolicy, venv, learning_rate=s.learning_rate, n_steps=s.n_steps,
            batch_size=s.batch_size, n_epochs=s.n_epochs, gamma=s.gamma,
            gae_lambda=s.gae_lambda, clip_range=s.clip_range, ent_coef=s.ent_coef,
            vf_coef=s.vf_coef, max_grad_norm=s.max_grad_norm, target_kl=s.target_kl,
            policy_kwargs={**policy_kwargs(s.network, s.bounded_mean),
                           "log_std_init": s.log_std_init},
            seed=seed, device="cpu", verbose=0,
        )  # fmt: skip
        if s.warm_start != "none":
            warm_start(model, s)
            save_policy_weights(model.policy, files["best"], s.network, {"timesteps": 0})
    callback = make_callback(s, state, started)
    # `kill PID` (SIGTERM) ends a run like Ctrl-C: the finally clause below still checkpoints.
    signal.signal(signal.SIGTERM, _interrupt)
    remaining = max(s.total_timesteps - model.num_timesteps, 0)
    try:
        model.learn(remaining, callback=callback, reset_num_timesteps=not resume)
    finally:
        callback.checkpoint()
        venv.close()


# ----------------------------------------------------------------------------- validation
def validate(weights: list[str], episodes: int, s: TrainSettings | None = None) -> dict:
    """Deterministic success rate of weight files on fixed training-distribution episodes.

    The rolling training success is measured with sampled actions over a window that spans
    several policy versions, so the shipped weights are chosen with this instead: for every
    file the same chain of ``episodes`` trials (training settings, running crowd, first reset
    seeded with ``s.validation_seed``, 5000 by default; the crowd of ``s.validation_reaction``
    and ``s.validation_peds`` where they are set). An entry that is not a ``.pt`` file is
    taken as a registered planner's name (e.g. ``pure_pursuit``), for reference figures.
    """
    from crowdnav_bench.planning import make_planner

    from .planner import DrlVoPlanner

    s = s or TrainSettings()
    results = {}
    for path in weights:
        env = make_raw_env(s, s.validation_reaction, s.validation_peds)
        planner = DrlVoPlanner(weights=path) if path.endswith(".pt") else make_planner(path)
        outcomes = []
        for i in range(episodes):
            obs, _ = env.reset(seed=s.validation_seed) if i == 0 else env.reset()
            planner.reset({**env.unwrapped.env_info(), "seed": i})
            while True:
                obs, _, terminated, truncated, info = env.step(planner.act(obs))
                if terminated or truncated:
                    outcomes.append(info["outcome"])
                    break
        results[path] = {o: outcomes.count(o) for o in sorted(set(outcomes))}
        rate = outcomes.count("success") / episodes
        print(f"[validate] {path}: success {rate:.2f} over {episodes} episodes "
              f"{results[path]}", flush=True)  # fmt: skip
    return results


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=TrainSettings.max_hours)
    parser.add_argument("--timesteps", type=int, default=TrainSettings.total_timesteps)
    parser.add_argument("--network", choices=("light", "paper"), default="light")
    parser.add_argument("--out-dir", default=str(HERE))
    parser.add_argument("--snapshot-dir", help="also write the policy here at every checkpoint")
    parser.add_argument("--validate-every", type=int, default=TrainSettings.validate_every,
                        metavar="STEPS",
                        help="validate the deterministic policy every STEPS env steps")  # fmt: skip
    parser.add_argument("--validate", nargs="+", metavar="WEIGHTS",
                        help="score weight files (.pt) or registered planners by name")  # fmt: skip
    parser.add_argument("--episodes", type=int, default=50, help="episodes for --validate")
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                        help="override a TrainSettings field, e.g. learning_rate=3e-5")  # fmt: skip
    args = parser.parse_args(argv)
    flags = {"max_hours": args.hours, "total_timesteps": args.timesteps, "network": args.network,
             "out_dir": args.out_dir, "snapshot_dir": args.snapshot_dir,
             "validate_every": args.validate_every}  # fmt: skip
    try:  # --set wins over the flag for the same field
        s = TrainSettings(**{**flags, **parse_overrides(args.set)})
    except ValueError as exc:
        raise SystemExit(f"bad training settings: {exc}") from None
    if args.validate:
        validate(args.validate, args.episodes, s)
        return
    train(s)


def parse_overrides(items: list[str]) -> dict:
    """``FIELD=VALUE`` strings -> TrainSettings keyword arguments, typed like the field."""
    known = {f.name: f for f in fields(TrainSettings) if f.name != "extra"}
    out: dict = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or name not in known:
            raise SystemExit(f"--set {item!r}: expected FIELD=VALUE, FIELD one of {sorted(known)}")
        field_type, default = str(known[name].type), known[name].default
        try:
            if text.lower() == "none" and "None" in field_type:
                out[name] = None
            elif field_type == "bool":
                out[name] = {"true": True, "false": False}[text.lower()]
            elif field_type.startswith("float"):
                out[name] = float(text)
            elif field_type.startswith("int"):
                out[name] = int(text)
            else:
                out[name] = text
        except (KeyError, ValueError):
            msg = f"--set {item!r}: {text!r} does not read as {field_type} (default {default!r})"
            raise SystemExit(msg) from None
    return out


if __name__ == "__main__":
    main()
