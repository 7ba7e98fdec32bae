"""DAgger warm start for DRL-VO: PRIEST labels the states the DRL-VO policy itself visits.

Plain behaviour cloning fits the states the expert visits; the cloned policy then drifts into
states the expert never showed it and its errors compound. DAgger (Ross, Gordon and Bagnell,
AISTATS 2011) closes that gap by rounds:

* round 0: the expert drives (with noise on the executed command) and labels every state;
* round r >= 1: the policy fitted after round r - 1 drives (deterministic action plus the same
  noise) and the expert labels every state it visits;
* after each round the policy is fitted again, from scratch, on the samples of all rounds.

The expert is the benchmark's ``priest`` planner at DRL-VO's 20 Hz control period. It sees what
every planner sees (scan, tracked pedestrians, global plan); DRL-VO then sees less of it (the
front 180 degrees, pedestrians in a 20 m square ahead). Run

    python -m crowdnav_bench.baselines.drl_vo.imitation            # resumes finished shards

Samples are written in shards (``data/drl_vo_dagger/round{r}_shard{k}.npz``; a rerun skips
shards that exist), each a chain of episodes with the running crowd, seeded from the round and
the shard. The fitted policy of each round goes to ``round{r}.pt`` beside them and the last to
``checkpoints/drl_vo_dagger.pt``, where `train` with ``warm_start="dagger"`` starts PPO from it.
"""

from __future__ import annotations

import argparse
import shutil
import time
from dataclasses import dataclass, field, replace
from multiprocessing import get_context
from pathlib import Path

import numpy as np
import torch

from crowdnav_bench.artifacts import record_checksum
from crowdnav_bench.planning import discover, make_planner
from crowdnav_bench.repository import repo_path

from .actions import ActionScaler
from .preprocess import DrlVoPreprocessor, PreprocessConfig, compose_image, subgoal
from .settings import TrainSettings
from .weights import build_policy, save_policy_weights

HERE = Path(__file__).resolve().parent
SAMPLE_KEYS = ("block", "peds", "mask", "goal", "action", "reward", "done")


@dataclass(frozen=True)
class ImitationSettings:
    expert: str = "priest"
    expert_settings: dict = field(default_factory=lambda: {"control_period": 0.05})
    rounds: int = 3  # round 0 (expert drives) + 2 rounds where the policy drives
    shards: tuple[int, ...] = (16, 12, 12)  # shards per round
    episodes_per_shard: int = 5
    noise: float = 0.1  # std of the noise on executed commands ([-1, 1] units)
    workers: int = 2
    seed: int = 0
    env: dict = field(default_factory=dict)  # TrainSettings fields to override (tests: a tiny env)
    # fitting (the policy mean to the labels, the value head to the discounted returns)
    network: str = "light"
    epochs: int = 15  # the action error still fell at 6 (0.16, 0.14, 0.12 over epochs 4-6)
    batch: int = 256
    lr: float = 1e-3
    gamma: float = 0.995  # of the returns the value head is fitted to (PPO's)
    log_std_init: float = -1.0
    data_dir: str = str(repo_path("data", "drl_vo_dagger"))  # the repository's, not ./data
    out: str = str(HERE / "checkpoints" / "drl_vo_dagger.pt")

    def __post_init__(self) -> None:
        if len(self.shards) != self.rounds or min(self.shards, default=0) < 1:
            raise ValueError(f"shards needs one positive count per round, got {self.shards}")


# ----------------------------------------------------------------------------- recording
def record_episodes(env, expert, driver, episodes: int, noise: float, rng, first_seed: int):
    """Episodes of ``driver`` (the expert when None) with every state labelled by the expert.

    The first episode resets the env with ``first_seed``; the rest continue the running crowd
    (the env's own reset rule). Returns the samples and the episodes' outcomes.
    """
    info0 = env.unwrapped.env_info()
    prep, scaler = DrlVoPreprocessor(info0), ActionScaler(info0["robot"])
    data: dict[str, list] = {k: [] for k in SAMPLE_KEYS}
    outcomes: list[str] = []
    for episode in range(episodes):
        obs, _ = env.reset(seed=first_seed) if episode == 0 else env.reset()
        trial_info = {**env.unwrapped.env_info(), "seed": first_seed + episode}
        expert.reset(trial_info)
        if driver is not None:
            driver.reset(trial_info)
        prep.reset()
        while True:
            block = prep.push_scan(obs["scan"])
            label = scaler.to_policy(expert.act(obs))
            chosen = label if driver is None else scaler.to_policy(driver.act(obs))
            executed = np.clip(chosen + rng.normal(0.0, noise, 2), -1.0, 1.0)
            parts = (block, obs["pedestrians"], obs["pedestrians_mask"], subgoal(obs, prep.cfg),
                     label)  # fmt: skip
            for key, value in zip(SAMPLE_KEYS[:5], parts, strict=True):
                data[key].append(np.asarray(value))
            obs, reward, terminated, truncated, info = env.step(scaler.to_robot(executed))
            data["reward"].append(reward)
            data["done"].append(terminated or truncated)
            if terminated or truncated:
                outcomes.append(info["outcome"])
                break
    arrays = {k: np.asarray(v) for k, v in data.items()}
    arrays["block"] = arrays["block"].astype(np.float16)
    return arrays, outcomes


def _shard_path(s: ImitationSettings, r: int, k: int) -> Path:
    return Path(s.data_dir) / f"round{r}_shard{k}.npz"


def _round_weights(s: ImitationSettings, r: int) -> Path:
    return Path(s.data_dir) / f"round{r}.pt"


def record_shard(s: ImitationSettings, r: int, k: int) -> tuple[Path, list[str], float]:
    """One shard of round r, written atomically; the driver is round r - 1's policy."""
    from .planner import DrlVoPlanner
    from .training_env import make_raw_env

    torch.set_num_threads(1)
    started = time.time()
    discover()
    env = make_raw_env(replace(TrainSettings(), **s.env))
    expert = make_planner(s.expert, **s.expert_settings)
    driver = DrlVoPlanner(weights=_round_weights(s, r - 1)) if r > 0 else None
    rng = np.random.default_rng([s.seed, r, k])
    first_seed = s.seed + 2_000_000 + 10_000 * r + 100 * k
    data, outcomes = record_episodes(env, expert, driver, s.episodes_per_shard, s.noise, rng,
                                     first_seed)  # fmt: skip
    path = _shard_path(s, r, k)
    tmp = path.with_name(path.stem + ".tmp.npz")
    np.savez(tmp, outcomes=np.asarray(outcomes), **data)
    tmp.replace(path)
    return path, outcomes, time.time() - started


def load_shards(paths: list[Path]) -> dict[str, np.ndarray]:
    parts = [dict(np.load(p)) for p in paths]
    return {k: np.concatenate([p[k] for p in parts]) for k in SAMPLE_KEYS}


# ----------------------------------------------------------------------------- fitting
def discounted_returns(reward: np.ndarray, done: np.ndarray, gamma: float) -> np.ndarray:
    out = np.zeros(len(reward), np.float32)
    running = 0.0
    for i in range(len(reward) - 1, -1, -1):
        running = reward[i] + gamma * running * (1.0 - float(done[i]))
        out[i] = running
    return out


def behaviour_clone(policy, data: dict[str, np.ndarray], *, epochs: int, batch: int, lr: float,
                    gamma: float, log_std_init: float, seed: int) -> None:  # fmt: skip
    """Fit an SB3 actor-critic's mean to the expert's actions and its value to the returns.

    ``data["done"]`` must close every episode (the returns do not run across episodes).
    """
    cfg = PreprocessConfig()
    returns = torch.as_tensor(discounted_returns(data["reward"], data["done"], gamma))
    actions = torch.as_tensor(data["action"], dtype=torch.float32)
    optimizer = torch.optim.Adam(policy.parameters(), lr=lr)
    rng = np.random.default_rng(seed)
    n = len(actions)
    policy.train()
    for epoch in range(epochs):
        order, losses = rng.permutation(n), []
        for start in range(0, n - batch + 1, batch):
            idx = order[start : start + batch]
            images = np.stack([
                compose_image(data["block"][i], data["peds"][i], data["mask"][i], cfg)
                for i in idx
            ])  # fmt: skip
            obs = {"image": torch.as_tensor(images), "goal": torch.as_tensor(data["goal"][idx])}
            features = policy.extract_features(obs, policy.features_extractor)
            latent_pi, latent_vf = policy.mlp_extractor(features)
            mean = policy.mean_actions(latent_pi)
            value = policy.value_net(latent_vf).squeeze(1)
            loss_pi = torch.mean((mean - actions[idx]) ** 2)
            loss_vf = torch.mean((value - returns[idx]) ** 2)
            loss = loss_pi + 0.01 * loss_vf  # returns are ~100x larger than actions
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            losses.append((loss_pi.item(), loss_vf.item()))
        pi, vf = np.mean(losses, axis=0)
        print(f"[bc] epoch {epoch + 1}/{epochs}: action mse {pi:.4f}, value mse {vf:.2f}",
              flush=True)  # fmt: skip
    policy.set_training_mode(False)
    with torch.no_grad():
        policy.log_std.fill_(log_std_init)


def fit_round(s: ImitationSettings, r: int) -> Path:
    """Fit a fresh policy on the shards of rounds 0..r and write round r's weights."""
    paths = [_shard_path(s, q, k) for q in range(r + 1) for k in range(s.shards[q])]
    data = load_shards(paths)
    torch.manual_seed(s.seed + r)
    policy = build_policy(s.network)
    started = time.time()
    behaviour_clone(policy, data, epochs=s.epochs, batch=s.batch, lr=s.lr, gamma=s.gamma,
                    log_std_init=s.log_std_init, seed=s.seed + r)  # fmt: skip
    out = _round_weights(s, r)
    meta = {"timesteps": 0, "dagger_round": r, "samples": len(data["action"])}
    save_policy_weights(policy, out, s.network, meta)
    print(f"[fit] round {r}: {len(data['action'])} samples, {time.time() - started:.0f} s "
          f"-> {out}", flush=True)  # fmt: skip
    return out


# ----------------------------------------------------------------------------- DAgger
def run(s: ImitationSettings) -> Path:
    Path(s.data_dir).mkdir(parents=True, exist_ok=True)
    for r in range(s.rounds):
        todo = [k for k in range(s.shards[r]) if not _shard_path(s, r, k).exists()]
        if todo:
            with get_context("fork").Pool(s.workers) as pool:
                jobs = [pool.apply_async(record_shard, (s, r, k)) for k in todo]
                for job in jobs:
                    path, outcomes, seconds = job.get()
                    print(f"[round {r}] {path.name}: {outcomes.count('success')}/"
                          f"{len(outcomes)} success, {seconds:.0f} s", flush=True)  # fmt: skip
        if not _round_weights(s, r).exists():
            fit_round(s, r)
        outcomes = np.concatenate([np.load(_shard_path(s, r, k))["outcomes"]
                                   for k in range(s.shards[r])])  # fmt: skip
        print(f"[round {r}] driver success {np.mean(outcomes == 'success'):.2f} over "
              f"{len(outcomes)} episodes", flush=True)  # fmt: skip
    final = _round_weights(s, s.rounds - 1)
    Path(s.out).parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(final, s.out)
    record_checksum(s.out)
    print(f"[dagger] {final} -> {s.out}", flush=True)
    return Path(s.out)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", default=ImitationSettings.data_dir)
    parser.add_argument("--out", default=ImitationSettings.out, help="final weight file")
    parser.add_argument("--workers", type=int, default=ImitationSettings.workers)
    args = parser.parse_args(argv)
    run(replace(ImitationSettings(), data_dir=args.data_dir, out=args.out, workers=args.workers))


if __name__ == "__main__":
    main()
