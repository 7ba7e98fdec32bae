"""DRL-VO's PPO training checkpoint: checked against its recorded checksum, and loaded
without unpickling anything (every cloudpickled entry of the zip is rebuilt from the code)."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np

from crowdnav_bench.artifacts import verify_artifact

from .network import DrlVoPolicy, policy_kwargs
from .preprocess import observation_space
from .settings import TrainSettings

RESUME_OVERRIDES = (
    "learning_rate", "batch_size", "n_epochs", "gamma", "gae_lambda", "clip_range", "ent_coef",
    "vf_coef", "max_grad_norm", "target_kl",
)  # fmt: skip
RESTART = "if you do not trust it, delete it and state.json to train from scratch"


class DrlVoCheckpointError(RuntimeError):
    """The PPO checkpoint to resume from is unrecorded, altered or holds unexpected objects."""


def check_checkpoint(path: Path) -> None:
    """Refuse a checkpoint that is not the file this project's training wrote."""
    verify_artifact(path, "DRL-VO", DrlVoCheckpointError, RESTART, "training checkpoint")


def load_checkpoint(path: Path, state: dict, s: TrainSettings, env=None):
    """PPO.load without unpickling: the checksum is checked, and every entry SB3 stores
    cloudpickled in the zip's "data" is rebuilt here (``custom_objects`` entries are used
    instead of deserialising); the .pth state dicts inside load with ``weights_only=True``.
    Anything else pickled in there is refused. The settings' PPO hyperparameters override the
    stored ones, so a tuned rerun resumes with them (n_steps stays: the rollout buffer's size
    is part of the checkpoint's run).
    """
    from stable_baselines3 import PPO

    check_checkpoint(path)
    stored = state.get("settings", {})  # the network the checkpoint was trained with
    # Runs from before the mean bound stored no "bounded_mean" and trained without it.
    network, bounded = stored.get("network", s.network), stored.get("bounded_mean", False)
    rebuilt = {
        "policy_class": DrlVoPolicy,  # "MultiInputPolicy" before the mean bound: the same
        "policy_kwargs": {**policy_kwargs(network, bounded),
                          "log_std_init": stored.get("log_std_init", s.log_std_init)},
        "observation_space": observation_space(),
        "action_space": gym.spaces.Box(-1.0, 1.0, (2,), np.float32),  # DrlVoAction's
        # As PPO.load(env=...) leaves them: the first rollout resets the envs and the buffers.
        "_last_obs": None, "_last_episode_starts": None,
        "ep_info_buffer": None, "ep_success_buffer": None,  # SB3's log only; ours: state.json
        "rollout_buffer_class": None,  # chosen again from the spaces: DictRolloutBuffer
        "lr_schedule": None,  # rebuilt from learning_rate by PPO's set-up
        **{k: getattr(s, k) for k in RESUME_OVERRIDES},  # clip_range: rebuilt the same way
    }  # fmt: skip
    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
    except (zipfile.BadZipFile, KeyError, ValueError) as exc:
        raise DrlVoCheckpointError(
            f"DRL-VO training checkpoint {path} is not a stable-baselines3 zip "
            f"({type(exc).__name__}: {exc}); delete it and state.json to train from scratch"
        ) from exc
    pickled = {k for k, v in data.items() if isinstance(v, dict) and ":serialized:" in v}
    if pickled - rebuilt.keys():
        raise DrlVoCheckpointError(
            f"DRL-VO training checkpoint {path} holds pickled entries this loader does not "
            f"rebuild ({', '.join(sorted(pickled - rebuilt.keys()))}); it was not written by "
            "this project's training (or by another stable-baselines3 version)"
        )
    return PPO.load(path, env=env, device="cpu", custom_objects=rebuilt)
