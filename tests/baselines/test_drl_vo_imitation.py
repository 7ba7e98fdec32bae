"""DRL-VO's DAgger warm start: who drives, who labels, resumable seeded shards, PPO's start."""

from dataclasses import replace

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from crowdnav_bench.baselines.drl_vo.imitation import (  # noqa: E402
    ImitationSettings,
    discounted_returns,
    record_episodes,
    record_shard,
    run,
)
from crowdnav_bench.baselines.drl_vo.settings import TrainSettings  # noqa: E402
from crowdnav_bench.baselines.drl_vo.train import (  # noqa: E402
    main,
    parse_overrides,
    train,
)
from crowdnav_bench.baselines.drl_vo.training_env import make_raw_env  # noqa: E402
from crowdnav_bench.baselines.drl_vo.weights import (  # noqa: E402
    build_policy,
    load_policy,
    save_policy_weights,
)

TINY_ENV = {"num_pedestrians": 5, "max_goal_distance": 8.0, "time_limit": 3.0}


class Constant:
    """A planner that always commands the same (v, omega) and notes the robot's positions."""

    def __init__(self, env, v: float, omega: float):
        self.env, self.command, self.positions = env, np.array([v, omega]), []

    def reset(self, env_info):
        self.positions = []

    def act(self, obs):
        self.positions.append(self.env.unwrapped.sim.robot.pose[:2].copy())
        return self.command


def travelled(planner: Constant) -> float:
    return float(np.hypot(*(planner.positions[-1] - planner.positions[0])))


def test_the_driver_drives_and_the_expert_labels():
    env = make_raw_env(replace(TrainSettings(), **TINY_ENV))
    rng = np.random.default_rng(0)
    # The driver turns on the spot; the expert would drive straight at full speed.
    expert, driver = Constant(env, 1.0, 0.0), Constant(env, 0.0, 2.0)
    data, outcomes = record_episodes(env, expert, driver, 1, 0.0, rng, 7)
    np.testing.assert_array_equal(data["action"], np.tile([1.0, 0.0], (len(data["action"]), 1)))
    assert outcomes == ["timeout"] and data["done"][-1] and not data["done"][:-1].any()
    assert len(driver.positions) == len(data["action"]) and travelled(driver) < 0.05
    # Without a driver the expert drives: the robot leaves its start.
    record_episodes(env, expert, None, 1, 0.0, rng, 7)
    assert travelled(expert) > 0.5


def test_returns_stop_at_episode_ends():
    returns = discounted_returns(np.array([1.0, 1.0, 1.0]), np.array([False, True, True]), 0.5)
    np.testing.assert_allclose(returns, [1.5, 1.0, 1.0])


def tiny_imitation(tmp_path) -> ImitationSettings:
    return ImitationSettings(
        expert="pure_pursuit", expert_settings={}, rounds=2, shards=(1, 1), episodes_per_shard=1,
        workers=1, epochs=1, batch=16, env=TINY_ENV, data_dir=str(tmp_path / "dagger"),
        out=str(tmp_path / "dagger.pt"),
    )  # fmt: skip


def test_dagger_rounds_resume_repeat_and_warm_start_ppo(tmp_path):
    s = tiny_imitation(tmp_path)
    out = run(s)
    policy, meta = load_policy(out)
    assert meta["dagger_round"] == 1
    assert meta["samples"] == sum(
        len(np.load(tmp_path / "dagger" / f"round{r}_shard0.npz")["action"]) for r in (0, 1)
    )
    # A rerun keeps the finished shards and fits.
    shard = tmp_path / "dagger" / "round1_shard0.npz"
    stamp = shard.stat().st_mtime_ns
    run(s)
    assert shard.stat().st_mtime_ns == stamp
    # Recording a shard again gives the same samples, bit for bit.
    first = dict(np.load(shard))
    shard.unlink()
    second = np.load(record_shard(s, 1, 0)[0])
    assert set(first) == set(second.files)
    for key, value in first.items():
        np.testing.assert_array_equal(value, second[key], err_msg=key)
    # PPO starts from the DAgger policy, with its own exploration noise.
    ppo = TrainSettings(
        **TINY_ENV, num_envs=1, n_steps=64, batch_size=64, n_epochs=1, total_timesteps=64,
        curve_window=1, warm_start="dagger", warm_start_weights=str(out), bounded_mean=False,
        out_dir=str(tmp_path / "ppo"),
        snapshot_dir=str(tmp_path / "snapshots"),
    )  # fmt: skip
    train(ppo)
    assert load_policy(tmp_path / "snapshots" / "drl_vo_64.pt")[1]["timesteps"] == 64
    best, _ = load_policy(tmp_path / "ppo" / "checkpoints" / "drl_vo_best.pt")
    for (name, a), b in zip(policy.state_dict().items(), best.state_dict().values(), strict=True):
        if name == "log_std":
            np.testing.assert_allclose(b.numpy(), ppo.log_std_init)
        else:
            torch.testing.assert_close(a, b, rtol=0, atol=0, msg=name)


def test_a_missing_dagger_warm_start_says_how_to_make_it(tmp_path):
    s = TrainSettings(
        **TINY_ENV, num_envs=1, n_steps=64, batch_size=64, total_timesteps=64,
        warm_start="dagger", warm_start_weights=str(tmp_path / "nope.pt"), out_dir=str(tmp_path),
    )  # fmt: skip
    with pytest.raises(FileNotFoundError, match=r"nope\.pt is missing: run .*imitation"):
        train(s)
    with pytest.raises(ValueError, match="warm_start must be"):
        replace(s, warm_start="bc")
    with pytest.raises(ValueError, match="needs warm_start_weights"):
        replace(s, warm_start="weights", warm_start_weights=None)
    with pytest.raises(FileNotFoundError, match=r"nope\.pt is missing: warm_start_weights must"):
        train(replace(s, warm_start="weights"))
    unbounded = tmp_path / "unbounded.pt"
    save_policy_weights(build_policy("light"), unbounded, "light", {})
    with pytest.raises(ValueError, match="fitted with bounded_mean=False, the settings ask"):
        train(replace(s, warm_start="weights", warm_start_weights=str(unbounded)))


def test_set_overrides_are_typed_like_the_settings_fields():
    got = parse_overrides(
        ["learning_rate=3e-5", "n_steps=2048", "target_kl=none", "warm_start=weights"]
    )
    assert got == {"learning_rate": 3e-5, "n_steps": 2048, "target_kl": None,
                   "warm_start": "weights"}  # fmt: skip
    assert isinstance(got["n_steps"], int)
    with pytest.raises(SystemExit, match="FIELD one of"):
        parse_overrides(["no_such_field=1"])
    with pytest.raises(SystemExit, match="FIELD=VALUE"):
        parse_overrides(["learning_rate"])
    with pytest.raises(SystemExit, match="'2.5' does not read as int"):
        parse_overrides(["n_steps=2.5"])
    # A field that also has a flag (--hours) may be --set too; bad settings end in one line.
    with pytest.raises(SystemExit, match="bad training settings: warm_start must be one of"):
        main(["--set", "max_hours=0.5", "--set", "warm_start=bc", "--validate", "x.pt"])
