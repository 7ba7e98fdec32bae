"""DRL-VO: observation wrapper, reward terms, action mapping, training smoke, weight files."""

import math
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from crowdnav_bench.artifacts import checksum_problem, record_checksum  # noqa: E402
from crowdnav_bench.baselines.classical.common import DEFAULT_LIDAR, DEFAULT_ROBOT  # noqa: E402
from crowdnav_bench.baselines.drl_vo.actions import ActionScaler  # noqa: E402
from crowdnav_bench.baselines.drl_vo.checkpoint import (  # noqa: E402
    DrlVoCheckpointError,
    load_checkpoint,
)
from crowdnav_bench.baselines.drl_vo.network import DrlVoLight, DrlVoResNet  # noqa: E402
from crowdnav_bench.baselines.drl_vo.preprocess import (  # noqa: E402
    DrlVoObservation,
    DrlVoPreprocessor,
    PreprocessConfig,
    front_indices,
    observation_space,
    pedestrian_map,
    pool_scan,
    subgoal,
)
from crowdnav_bench.baselines.drl_vo.reward import (  # noqa: E402
    DrlVoReward,
    RewardConfig,
    goal_reward,
    heading_reward,
    obstacle_reward,
    rotation_reward,
    vo_heading,
)
from crowdnav_bench.baselines.drl_vo.settings import TrainSettings  # noqa: E402
from crowdnav_bench.baselines.drl_vo.train import train, validate  # noqa: E402
from crowdnav_bench.baselines.drl_vo.weights import (  # noqa: E402
    DrlVoWeightsError,
    build_policy,
    load_policy,
    save_policy_weights,
)
from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv  # noqa: E402

CFG = PreprocessConfig()
ENV_INFO = {"lidar": DEFAULT_LIDAR, "robot": DEFAULT_ROBOT, "control_period": 0.05}


def raw_obs(scan=None, peds=(), path_x=8.0, goal=(8.0, 0.0)):
    """A raw env observation: open scan, tracks [x, y, vx, vy], a straight path along x."""
    tracks = np.zeros((32, 4), np.float32)
    mask = np.zeros(32, np.float32)
    for i, p in enumerate(peds):
        tracks[i], mask[i] = p, 1.0
    xs = np.minimum(0.25 * np.arange(1, 33), path_x)
    return {
        "scan": np.full(1080, 30.0, np.float32) if scan is None else scan,
        "pedestrians": tracks,
        "pedestrians_mask": mask,
        "goal": np.asarray(goal, np.float32),
        "path": np.stack([xs, np.zeros(32)], 1).astype(np.float32),
        "velocity": np.zeros(2, np.float32),
    }


# ----------------------------------------------------------------------------- observation
def test_front_180_degrees_are_the_720_central_beams():
    assert front_indices(DEFAULT_LIDAR, CFG) == slice(180, 900)


def test_scan_pooling_takes_sector_min_and_mean_of_the_front_beams():
    scan = np.full(1080, 30.0, np.float32)
    scan[180 + 27 : 180 + 36] = np.arange(1, 10)  # sector 3 of the front: beams 27..35
    scan[100] = 0.5  # behind the front 180 degrees: ignored
    scan[180 + 79 * 9] = 45.0  # beyond the 30 m clip
    pooled = pool_scan(scan[front_indices(DEFAULT_LIDAR, CFG)], CFG)
    assert pooled.shape == (2, 80)
    assert pooled[0, 3] == 1.0 and pooled[1, 3] == pytest.approx(5.0)
    assert pooled[0, 0] == 30.0 and pooled[1, 79] == 30.0
    image = DrlVoPreprocessor(ENV_INFO)(raw_obs(scan))["image"]
    assert image[2, 0, 3] == pytest.approx(2 * 1.0 / 30 - 1)  # min row, normalised
    assert image[2, 1, 3] == pytest.approx(2 * 5.0 / 30 - 1)  # mean row
    np.testing.assert_array_equal(image[2, :20], image[2, 20:40])  # 20 x 80 tiled 4 times
    assert image[2, 0, 0] == pytest.approx(1.0)


def test_scan_history_keeps_the_last_ten_scans_oldest_first():
    prep = DrlVoPreprocessor(ENV_INFO)
    near = np.full(1080, 3.0, np.float32)
    first = prep(raw_obs())["image"][2]
    assert np.all(first == 1.0)  # the first scan fills the whole history
    second = prep(raw_obs(near))["image"][2]
    assert np.all(second[:18] == 1.0) and np.all(second[18:20] == pytest.approx(2 * 3 / 30 - 1))
    for _ in range(9):
        latest = prep(raw_obs(near))["image"][2]
    assert np.all(latest == pytest.approx(2 * 3 / 30 - 1))
    prep.reset()
    assert np.all(prep(raw_obs())["image"][2] == 1.0)


def test_pedestrian_lands_in_its_cell_with_normalised_velocity():
    peds = [(5.1, -2.3, 1.0, -0.5), (-1.0, 0.0, 1.0, 1.0), (2.0, 10.5, 1.0, 1.0)]
    tracks, mask = raw_obs(peds=peds)["pedestrians"], raw_obs(peds=peds)["pedestrians_mask"]
    grid = pedestrian_map(tracks, mask, CFG)
    row, col = math.floor(5.1 / 0.25), math.floor((-2.3 + 10) / 0.25)  # 20, 30
    assert (row, col) == (20, 30)
    assert grid[0, row, col] == pytest.approx(0.5) and grid[1, row, col] == pytest.approx(-0.25)
    assert np.count_nonzero(grid) == 2  # behind the robot and beyond 10 m to the side: dropped
    mask[0] = 0.0
    assert not pedestrian_map(tracks, mask, CFG).any()
    fast = pedestrian_map(np.array([[1.0, 0.0, 3.0, -5.0]]), np.ones(1), CFG)
    assert fast[0, 4, 40] == 1.0 and fast[1, 4, 40] == -1.0  # clipped at 2 m/s


def test_subgoal_is_two_metres_along_the_path_or_the_nearer_goal():
    np.testing.assert_allclose(subgoal(raw_obs(), CFG), [1.0, 0.0])
    near = raw_obs(path_x=1.0, goal=(1.0, 0.0))
    np.testing.assert_allclose(subgoal(near, CFG), [0.5, 0.0])


def test_observation_wrapper_on_the_env_fits_its_space():
    env = DrlVoObservation(CrowdNavEnv("lobby", num_pedestrians=5, control_period=0.05))
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    obs, *_ = env.step(np.array([0.5, 0.0]))
    assert env.observation_space.contains(obs)


# ----------------------------------------------------------------------------- reward
def test_goal_obstacle_and_rotation_terms():
    cfg = RewardConfig()
    assert goal_reward("success", 0.1, cfg) == 20.0
    assert goal_reward("timeout", 0.1, cfg) == -20.0
    assert goal_reward(None, 0.5, cfg) == pytest.approx(1.6)
    assert obstacle_reward("pedestrian_collision", 5.0, cfg) == -20.0
    assert obstacle_reward("static_collision", 5.0, cfg) == -20.0
    assert obstacle_reward(None, 0.4, cfg) == pytest.approx(-0.1)
    assert obstacle_reward(None, 1.0, cfg) == 0.0
    assert rotation_reward(1.5, cfg) == pytest.approx(-0.15)
    assert rotation_reward(-1.5, cfg) == pytest.approx(-0.15)
    assert rotation_reward(0.9, cfg) == 0.0


def test_vo_heading_term():
    cfg = RewardConfig()
    assert vo_heading(0.3, 1.0, np.zeros((0, 4)), cfg) == 0.3  # nobody in range: the goal
    assert vo_heading(0.3, 1.0, np.array([[8.0, 0.0, 0.0, 0.0]]), cfg) == 0.3  # beyond 7 m
    # A standing pedestrian 3 m ahead blocks a cone of asin(0.9 / 3) = 17.5 deg; the free
    # heading nearest the goal is the first 5-degree grid heading outside it, 20 deg.
    theta = vo_heading(0.0, 1.0, np.array([[3.0, 0.0, 0.0, 0.0]]), cfg)
    assert abs(theta) == pytest.approx(math.radians(20))
    # A pedestrian ahead walking away as fast as the robot leaves the goal heading free.
    assert vo_heading(0.0, 1.0, np.array([[3.0, 0.0, 1.0, 0.0]]), cfg) == 0.0
    # Overlapping: every heading blocked, the original's fallback pi/2.
    assert vo_heading(0.0, 1.0, np.array([[0.5, 0.0, 0.0, 0.0]]), cfg) == math.pi / 2
    obs = raw_obs(peds=[(3.0, 0.0, 0.0, 0.0)])
    expected = 0.6 * (math.pi / 6 - math.radians(20))
    assert heading_reward(obs, 1.0, cfg) == pytest.approx(expected)
    assert heading_reward(raw_obs(), 1.0, cfg) == pytest.approx(0.6 * math.pi / 6)


def test_reward_wrapper_sums_its_terms():
    env = DrlVoReward(CrowdNavEnv("lobby", num_pedestrians=5, control_period=0.05))
    env.reset(seed=1)
    _, reward, *_, info = env.step(np.array([0.5, 1.5]))
    terms = info["reward_terms"]
    assert set(terms) == {"goal", "obstacle", "rotation", "heading"}
    assert reward == pytest.approx(sum(terms.values()))
    assert terms["rotation"] == pytest.approx(-0.15)


# ----------------------------------------------------------------------------- actions, nets
def test_action_scaling_to_the_robot_limits_and_back():
    scaler = ActionScaler(DEFAULT_ROBOT)
    np.testing.assert_allclose(scaler.to_robot([-1, -1]), [0.0, -2.0])
    np.testing.assert_allclose(scaler.to_robot([1, 1]), [1.0, 2.0])
    np.testing.assert_allclose(scaler.to_robot([0, 0]), [0.5, 0.0])
    np.testing.assert_allclose(scaler.to_robot([3, -3]), [1.0, -2.0])  # clipped
    np.testing.assert_allclose(scaler.to_policy(scaler.to_robot([0.2, -0.6])), [0.2, -0.6])


@pytest.mark.parametrize("cls", [DrlVoLight, DrlVoResNet])
def test_both_networks_give_256_features(cls):
    net = cls(observation_space()).eval()
    batch = {"image": torch.zeros(2, 3, 80, 80), "goal": torch.zeros(2, 2)}
    with torch.no_grad():
        assert net(batch).shape == (2, 256)


# ----------------------------------------------------------------------------- training, weights
def tiny_settings(tmp_path, total: int) -> TrainSettings:
    # A 4 s limit ends every episode within a rollout, so each update writes a curve row
    # whatever the crowd does.
    return TrainSettings(
        num_pedestrians=5, max_goal_distance=8.0, time_limit=4.0, num_envs=1, n_steps=128,
        batch_size=64, n_epochs=1, warm_start="pure_pursuit", bc_steps=128, bc_epochs=1,
        bc_batch=64, total_timesteps=total, curve_window=1, torch_threads=1,
        out_dir=str(tmp_path),
    )  # fmt: skip


def test_learn_smoke_checkpoints_validates_and_resumes(tmp_path):
    import json

    train(replace(tiny_settings(tmp_path, 256), validate_every=128, validate_episodes=1))
    checkpoint = tmp_path / "checkpoints" / "drl_vo_latest.zip"
    assert checkpoint.exists() and (tmp_path / "checkpoints" / "drl_vo_best.pt").exists()
    # One deterministic validation per 128 steps; the best policy is kept, no candidate left.
    state = json.loads((tmp_path / "checkpoints" / "state.json").read_text())
    assert [v[0] for v in state["validations"]] == [128, 256]
    assert state["best_validated"] == max(v[1] for v in state["validations"])
    best = torch.load(tmp_path / "checkpoints" / "drl_vo_best_validated.pt", weights_only=True)
    assert best["meta"]["validated_success"] == state["best_validated"]
    assert not list((tmp_path / "checkpoints").glob("drl_vo_candidate*"))
    rows = (tmp_path / "learning_curve.csv").read_text().splitlines()
    assert rows[0].startswith("timesteps,") and len(rows) >= 2
    assert (tmp_path / "learning_curve.png").exists()
    train(tiny_settings(tmp_path, 384))  # resumes: one more rollout of 128 steps
    assert checksum_problem(checkpoint) is None  # the sidecar follows every checkpoint


def test_validation_scores_planners_by_name_on_a_seeded_chain():
    s = tiny_settings("unused", 0)  # validation writes nothing
    first = validate(["pure_pursuit"], 3, s)["pure_pursuit"]
    assert sum(first.values()) == 3
    assert validate(["pure_pursuit"], 3, s)["pure_pursuit"] == first  # same seed, same chain


def test_resume_loads_the_checkpoint_as_ppo_load_does_without_unpickling(tmp_path, monkeypatch):
    import json

    from stable_baselines3 import PPO
    from stable_baselines3.common import save_util

    s = tiny_settings(tmp_path, 128)
    train(replace(s, warm_start="none"))
    checkpoint = tmp_path / "checkpoints" / "drl_vo_latest.zip"
    state = json.loads((tmp_path / "checkpoints" / "state.json").read_text())
    reference = PPO.load(checkpoint, device="cpu")  # unpickles: our own file, in a test only

    def refuse(*args):
        raise AssertionError("the resume unpickled something")

    monkeypatch.setattr(save_util.cloudpickle, "loads", refuse)
    model = load_checkpoint(checkpoint, state, s)
    assert model.num_timesteps == reference.num_timesteps == 128
    exact = {"rtol": 0, "atol": 0}
    torch.testing.assert_close(model.policy.state_dict(), reference.policy.state_dict(), **exact)
    opt, ref_opt = model.policy.optimizer.state_dict(), reference.policy.optimizer.state_dict()
    torch.testing.assert_close(opt["state"], ref_opt["state"], **exact)
    assert opt["param_groups"] == ref_opt["param_groups"]
    assert model.policy_kwargs == reference.policy_kwargs
    assert type(model.policy) is type(reference.policy)
    assert type(model.rollout_buffer) is type(reference.rollout_buffer)
    assert model.observation_space == reference.observation_space
    assert model.action_space == reference.action_space
    for key in ("n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "ent_coef",
                "vf_coef", "max_grad_norm", "target_kl", "_n_updates"):  # fmt: skip
        assert getattr(model, key) == getattr(reference, key), key
    for schedule in ("clip_range", "lr_schedule"):
        assert getattr(model, schedule)(0.5) == getattr(reference, schedule)(0.5)


def test_resume_refuses_an_unrecorded_or_altered_checkpoint(tmp_path):
    s = tiny_settings(tmp_path, 256)
    checkpoint = tmp_path / "checkpoints" / "drl_vo_latest.zip"
    checkpoint.parent.mkdir()
    checkpoint.write_bytes(b"PK\x03\x04 not really a zip" * 20)
    (tmp_path / "checkpoints" / "state.json").write_text("{}")
    with pytest.raises(DrlVoCheckpointError, match=f"{checkpoint}.*no recorded checksum"):
        train(s)
    record_checksum(checkpoint)
    checkpoint.write_bytes(checkpoint.read_bytes()[:-1] + b"!")
    with pytest.raises(DrlVoCheckpointError, match="does not match.*crowdnav_bench.artifacts"):
        train(s)
    record_checksum(checkpoint)  # recorded, but not a zip: refused before PPO.load
    with pytest.raises(DrlVoCheckpointError, match="not a stable-baselines3 zip"):
        load_checkpoint(checkpoint, {}, s)


def test_weights_round_trip_and_deterministic_planner(tmp_path):
    from crowdnav_bench.baselines.drl_vo.planner import DrlVoPlanner

    policy = build_policy("light")
    path = tmp_path / "w.pt"
    save_policy_weights(policy, path, "light", {"timesteps": 7})
    loaded, meta = load_policy(path)
    assert meta == {"timesteps": 7, "network": "light", "bounded_mean": False}
    for a, b in zip(policy.state_dict().values(), loaded.state_dict().values(), strict=True):
        assert torch.equal(a, b)
    planner = DrlVoPlanner(weights=path)
    planner.reset(ENV_INFO)
    obs = raw_obs(peds=[(3.0, 1.0, -0.5, 0.0)])
    v, w = planner.act(obs)
    assert 0.0 <= v <= 1.0 and -2.0 <= w <= 2.0
    np.testing.assert_array_equal(  # the debug mean is what the command is made from
        ActionScaler(ENV_INFO["robot"]).to_robot(planner.debug["policy_mean"]), [v, w]
    )
    planner.reset(ENV_INFO)
    np.testing.assert_array_equal(planner.act(obs), [v, w])
    with pytest.raises(ValueError, match="control period"):
        planner.reset({**ENV_INFO, "control_period": 0.1})


def test_bounded_mean_stays_in_the_action_box_and_round_trips(tmp_path):
    obs = {"image": torch.zeros(4, 3, 80, 80), "goal": torch.tensor([[1.0, 0.0]] * 4)}
    policies = {bounded: build_policy("light", bounded) for bounded in (False, True)}
    policies[True].load_state_dict(policies[False].state_dict())  # the same tensors
    for policy in policies.values():
        with torch.no_grad():
            policy.action_net.bias.fill_(3.0)  # a head that asks for far past full speed
    means = {}
    for bounded, policy in policies.items():
        with torch.no_grad():
            means[bounded] = policy.get_distribution(obs).distribution.mean
    assert (means[False] > 1.5).all()  # unbounded: outside the box, every sample clips to 1
    assert (means[True] < 1.0).all() and (means[True] > 0.99).all()
    torch.testing.assert_close(means[True], torch.tanh(means[False]))
    path = tmp_path / "bounded.pt"
    save_policy_weights(policies[True], path, "light", {})
    loaded, meta = load_policy(path)
    assert meta["bounded_mean"] and loaded.bounded_mean
    with torch.no_grad():
        torch.testing.assert_close(loaded.get_distribution(obs).distribution.mean, means[True])
    # A file from before the bound (no "bounded_mean" key) loads unbounded.
    payload = torch.load(path, weights_only=True)
    del payload["bounded_mean"]
    torch.save(payload, path)
    record_checksum(path)
    assert load_policy(path)[0].bounded_mean is False


def test_action_stats_script_sees_a_saturated_speed_mean(tmp_path):
    import importlib.util

    root = Path(__file__).resolve().parents[2]
    script = root / "experiments" / "investigations" / "drl_vo_action_stats.py"
    spec = importlib.util.spec_from_file_location("drl_vo_action_stats", script)
    stats = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(stats)
    for bounded in (False, True):
        policy = build_policy("light", bounded)
        with torch.no_grad():
            policy.action_net.bias.copy_(torch.tensor([3.0, 0.0]))  # full speed ahead
        path = tmp_path / f"bounded_{bounded}.pt"
        save_policy_weights(policy, path, "light", {})
        a0 = stats.speed_means(str(path), episodes=1, seed=3)
        assert len(a0) > 10
        assert (a0 > 1.0).all() if not bounded else ((a0 < 1.0) & (a0 > 0.9)).all()


def test_missing_and_corrupt_weights_give_clear_errors(tmp_path):
    with pytest.raises(DrlVoWeightsError, match="not found.*drl_vo.train"):
        load_policy(tmp_path / "absent.pt")
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"\x00not a torch file" * 10)
    with pytest.raises(DrlVoWeightsError, match="no recorded checksum.*drl_vo.train"):
        load_policy(corrupt)
    record_checksum(corrupt)  # past the checksum, torch itself refuses it
    with pytest.raises(DrlVoWeightsError, match="corrupt.*drl_vo.train"):
        load_policy(corrupt)
    foreign = tmp_path / "foreign.pt"
    torch.save({"weights": torch.zeros(3)}, foreign)
    record_checksum(foreign)
    with pytest.raises(DrlVoWeightsError, match="not a DRL-VO weight file"):
        load_policy(foreign)
    wrong = tmp_path / "wrong.pt"
    save_policy_weights(build_policy("light"), wrong, "paper", {})
    with pytest.raises(DrlVoWeightsError, match="does not fit"):
        load_policy(wrong)


def test_registered_lazily_without_importing_torch():
    code = (
        "import sys, crowdnav_bench; from crowdnav_bench.planning import discover, "
        "available_planners; discover(); assert 'drl_vo' in available_planners(); "
        "assert 'torch' not in sys.modules, 'torch imported by discovery'"
    )
    # From the repository root, where `python -c` finds the checkout's crowdnav_bench/ first:
    # the editable install still maps baselines/ into it.
    subprocess.run([sys.executable, "-c", code], check=True, cwd=Path(__file__).parents[2])


def test_continuing_crowd_keeps_the_crowd_between_episodes():
    from crowdnav_bench.baselines.drl_vo.training_env import ContinuingCrowd

    # No pedestrians, so a restart spot is never blocked; every episode times out (a failure).
    base = CrowdNavEnv("lobby", num_pedestrians=0, control_period=0.05, time_limit=0.2)
    env = ContinuingCrowd(base, fresh_every=3)
    clock, starts, goals = [], [], []
    for episode in range(4):
        _, info = env.reset(seed=0) if episode == 0 else env.reset()
        clock.append(info["time"])
        starts.append(info["pose"][:2])
        while True:
            *_, terminated, truncated, info = env.step(np.zeros(2))
            if terminated or truncated:
                break
        goals.append(info["goal_world"])
    assert clock[0] == 0.0 and clock[1] > 0.0 and clock[2] == 0.0 and clock[3] > 0.0
    np.testing.assert_allclose(starts[1], goals[0])  # restarted at the goal it failed to reach


def test_training_env_pins_the_crowd_reaction():
    """The training crowd reacts to the robot as the settings say (default: the evaluator's
    'pedsim'), not as SimConfig's default of the day does."""
    from crowdnav_bench.baselines.drl_vo.training_env import make_raw_env
    from crowdnav_bench.sim.config import SimConfig

    tiny = {"num_pedestrians": 0, "max_goal_distance": 8.0}
    assert TrainSettings().robot_reaction == SimConfig().crowd.robot_reaction == "pedsim"
    env = make_raw_env(TrainSettings(robot_reaction="attentive", **tiny))
    assert env.unwrapped.cfg.crowd.robot_reaction == "attentive"
    with pytest.raises(ValueError, match="robot_reaction"):
        TrainSettings(robot_reaction="polite")


def test_plan_mix_drives_a_seeded_share_of_episodes_on_the_straight_line():
    """no_plan_fraction: some episodes see the straight start-goal line as their path (the
    evaluator's no-plan mode), the others the global plan; the draw repeats with the seed."""
    from crowdnav_bench.baselines.drl_vo.training_env import make_raw_env

    s = TrainSettings(num_pedestrians=0, no_plan_fraction=0.5, fresh_crowd_every=1,
                      min_goal_distance=10.0, max_goal_distance=20.0, time_limit=None)  # fmt: skip
    runs = []
    for _ in range(2):
        env = make_raw_env(s)
        plans = []
        for episode in range(12):
            env.reset(seed=3) if episode == 0 else env.reset()
            base = env.unwrapped
            path = base.global_path
            (ax, ay), rel = path[-1] - path[0], path - path[0]
            straight = np.allclose(ax * rel[:, 1] - ay * rel[:, 0], 0.0, atol=1e-9)
            assert base.global_plan or straight  # without the plan: the straight line
            assert base.time_limit > 60.0  # the evaluator's rule, from the path length
            plans.append(base.global_plan)
        runs.append(plans)
    assert runs[0] == runs[1] and 0 < sum(runs[0]) < 12
    with pytest.raises(ValueError, match="no_plan_fraction"):
        TrainSettings(no_plan_fraction=1.5)
    with pytest.raises(ValueError, match="validation_reaction"):
        TrainSettings(validation_reaction="polite")
    with pytest.raises(ValueError, match="global_search"):
        TrainSettings(global_search="bfs")


def test_validation_crowd_can_differ_from_the_training_crowd():
    from crowdnav_bench.baselines.drl_vo.training_env import make_raw_env

    s = TrainSettings(num_pedestrians=3, validation_reaction="pedsim", validation_peds=5)
    env = make_raw_env(s, s.validation_reaction, s.validation_peds)
    assert env.unwrapped.cfg.crowd.robot_reaction == "pedsim"
    assert env.unwrapped.num_pedestrians == 5
    assert make_raw_env(s).unwrapped.num_pedestrians == 3


def test_training_modules_do_not_import_the_training_script():
    """checkpoint, imitation and training_env read their settings from settings.py and never
    import train.py (which imports them), not even lazily or for type checking."""
    import ast
    from pathlib import Path

    import crowdnav_bench.baselines.drl_vo as package

    for name in ("checkpoint", "imitation", "training_env", "settings"):
        tree = ast.parse((Path(package.__file__).parent / f"{name}.py").read_text())
        imported = {
            (node.level, node.module) for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
        } | {
            (0, alias.name)
            for node in ast.walk(tree)
            if isinstance(node, ast.Import)
            for alias in node.names
        }
        assert (1, "train") not in imported, f"{name}.py imports .train"
        assert (0, "crowdnav_bench.baselines.drl_vo.train") not in imported, name
