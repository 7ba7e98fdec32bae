"""DRL-VO's kernel-independent action (baselines/drl_vo/inference.py) against SB3's torch
policy: the shipped weights on real observations, and both networks with batch norm."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from crowdnav_bench.baselines.drl_vo.inference import ExactPolicy  # noqa: E402
from crowdnav_bench.baselines.drl_vo.planner import DrlVoPlanner  # noqa: E402
from crowdnav_bench.baselines.drl_vo.weights import build_policy  # noqa: E402
from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv  # noqa: E402

TOL = 1e-5  # float64 against torch's float32 forward


def torch_mean(policy, image: np.ndarray, goal: np.ndarray) -> np.ndarray:
    batch = {"image": torch.as_tensor(image)[None], "goal": torch.as_tensor(goal)[None]}
    with torch.inference_mode():
        return policy._predict(batch, deterministic=True)[0].double().numpy()


def test_shipped_policy_matches_torch_along_a_lobby_trial():
    planner = DrlVoPlanner()
    env = CrowdNavEnv("lobby", num_pedestrians=55, control_period=planner.control_period)
    obs, _ = env.reset(seed=2)
    planner.reset({**env.env_info(), "seed": 2})
    means = []
    for _ in range(60):
        net_obs = planner._prep(obs)
        mean = planner.exact(net_obs["image"], net_obs["goal"])
        np.testing.assert_allclose(mean, torch_mean(planner.policy, **net_obs), atol=TOL)
        means.append(mean)
        obs, _, terminated, truncated, _ = env.step(planner._scaler.to_robot(mean))
        if terminated or truncated:
            break
    assert len(means) > 20 and np.ptp(np.array(means), axis=0).min() > 1e-3  # it steers


@pytest.mark.parametrize(("network", "bounded"), [("light", False), ("paper", True)])
def test_both_networks_with_batch_norm_statistics_match_torch(network, bounded):
    torch.manual_seed(1)
    policy = build_policy(network, bounded)
    with torch.no_grad():  # non-trivial running statistics, so the folding is exercised
        for m in policy.modules():
            if isinstance(m, torch.nn.BatchNorm2d):
                m.running_mean.uniform_(-0.5, 0.5)
                m.running_var.uniform_(0.5, 2.0)
                m.weight.uniform_(0.5, 1.5)
                m.bias.uniform_(-0.2, 0.2)
    policy.set_training_mode(False)
    exact = ExactPolicy(policy)
    rng = np.random.default_rng(0)
    for _ in range(2):
        image = rng.uniform(-1, 1, (3, 80, 80)).astype(np.float32)
        image[:2] *= rng.random((2, 80, 80)) < 0.05  # sparse pedestrian channels, as in use
        goal = rng.uniform(-1, 1, 2).astype(np.float32)
        np.testing.assert_allclose(exact(image, goal), torch_mean(policy, image, goal), atol=TOL)


def test_acting_runs_no_torch_module():
    planner = DrlVoPlanner()

    def refuse(module, args):
        raise AssertionError(f"torch module {type(module).__name__} called while acting")

    for m in planner.policy.modules():
        m.register_forward_pre_hook(refuse)
    env = CrowdNavEnv("lobby", num_pedestrians=10, control_period=planner.control_period)
    obs, _ = env.reset(seed=0)
    planner.reset(env.env_info())
    for _ in range(3):
        obs, *_ = env.step(planner.act(obs))
    assert planner.debug["policy_mean"].dtype == np.float64
