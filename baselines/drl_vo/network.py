"""DRL-VO's feature extractors for stable-baselines3 (input: ``image`` 3x80x80 + ``goal`` 2).

* `DrlVoResNet` ("paper"): our reading of the paper's ResNet-style fusion network. A 3x3 stem
  with max pooling, three bottleneck stages (64, 128, 256 channels at 40, 20 and 10 cells; two
  blocks in the first, expansion 2), a residual path from the stem's output around the later
  stages, global average pooling, then the goal concatenated and one 256-unit layer.
* `DrlVoLight` ("light", the default): the same inputs and 256 features through three plain
  strided convolutions. About 100 times fewer multiply-adds (see docs/drl_vo.md), which is what
  makes PPO affordable on a 2-core CPU; the first layer's 4x4 stride-4 kernel matches one square
  metre of the pedestrian map and two stacked scans of the scan map.

The policy head is [256] and the value head [128] in both cases (the paper's sizes), set in
`policy_kwargs`; `DrlVoPolicy` is SB3's dict-observation actor-critic with an optional bounded
mean.
"""

from __future__ import annotations

import gymnasium as gym
import torch
from stable_baselines3.common.policies import MultiInputActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

FEATURES_DIM = 256


def _conv_bn(cin: int, cout: int, kernel: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, kernel, stride, padding=kernel // 2, bias=False),
        nn.BatchNorm2d(cout),
    )


class Bottleneck(nn.Module):
    """1x1 reduce, 3x3 (strided), 1x1 expand, with a projected shortcut when shapes differ."""

    def __init__(self, cin: int, planes: int, stride: int = 1, expansion: int = 2):
        super().__init__()
        cout = planes * expansion
        self.body = nn.Sequential(
            _conv_bn(cin, planes, 1),
            nn.ReLU(inplace=True),
            _conv_bn(planes, planes, 3, stride),
            nn.ReLU(inplace=True),
            _conv_bn(planes, cout, 1),
        )
        self.shortcut = (
            nn.Identity() if stride == 1 and cin == cout else _conv_bn(cin, cout, 1, stride)
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.relu(self.body(x) + self.shortcut(x))


class _GoalFusion(nn.Module):
    """Concatenate the image features with the goal and map them to the output features."""

    def __init__(self, image_dim: int, features_dim: int):
        super().__init__()
        self.fc = nn.Sequential(nn.Linear(image_dim + 2, features_dim), nn.ReLU())

    def forward(self, image_features: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        return self.fc(torch.cat([image_features, goal], dim=1))


class DrlVoResNet(BaseFeaturesExtractor):
    """The paper's ResNet-style fusion network (slow on CPU; selectable with network="paper")."""

    def __init__(self, observation_space: gym.spaces.Dict, features_dim: int = FEATURES_DIM):
        super().__init__(observation_space, features_dim)
        channels = observation_space["image"].shape[0]
        self.stem = nn.Sequential(
            _conv_bn(channels, 64, 3), nn.ReLU(inplace=True), nn.MaxPool2d(3, 2, 1)
        )
        self.stage1 = nn.Sequential(Bottleneck(64, 64), Bottleneck(128, 64))  # 128 x 40 x 40
        self.stage2 = Bottleneck(128, 128, stride=2)  # 256 x 20 x 20
        self.stage3 = Bottleneck(256, 256, stride=2)  # 512 x 10 x 10
        # Long residual from the stem to the last stage keeps early detail (the paper's
        # cross-stage shortcut), projected to the last stage's shape.
        self.skip = _conv_bn(64, 512, 1, stride=4)
        self.pool = nn.AdaptiveAvgPool2d(1)
        self.fusion = _GoalFusion(512, features_dim)

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        stem = self.stem(observations["image"])
        x = self.stage3(self.stage2(self.stage1(stem)))
        x = torch.relu(x + self.skip(stem))
        return self.fusion(torch.flatten(self.pool(x), 1), observations["goal"])


class DrlVoLight(BaseFeaturesExtractor):
    """Light CNN with the same inputs and outputs (the default)."""

    def __init__(self, observation_space: gym.spaces.Dict, features_dim: int = FEATURES_DIM):
        super().__init__(observation_space, features_dim)
        channels, size, _ = observation_space["image"].shape
        self.cnn = nn.Sequential(
            nn.Conv2d(channels, 32, 4, stride=4),  # 20 x 20, one cell per square metre
            nn.ReLU(),
            nn.Conv2d(32, 64, 3, stride=2, padding=1),  # 10 x 10
            nn.ReLU(),
            nn.Conv2d(64, 32, 3, stride=2, padding=1),  # 5 x 5 (32 channels keep the fc small)
            nn.ReLU(),
            nn.Flatten(),
        )
        with torch.no_grad():
            flat = self.cnn(torch.zeros(1, channels, size, size)).shape[1]
        self.image_fc = nn.Sequential(nn.Linear(flat, features_dim), nn.ReLU())
        self.fusion = _GoalFusion(features_dim, features_dim)

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        image = self.image_fc(self.cnn(observations["image"]))
        return self.fusion(image, observations["goal"])


NETWORKS: dict[str, type[BaseFeaturesExtractor]] = {"light": DrlVoLight, "paper": DrlVoResNet}


class DrlVoPolicy(MultiInputActorCriticPolicy):
    """SB3's actor-critic for dict observations; with ``bounded_mean`` the Gaussian's mean is
    tanh of the action head's output.

    SB3 clips sampled actions to the [-1, 1] box but leaves the mean unbounded. PPO on DRL-VO's
    reward pushed the speed mean past 1 (full speed) in 45 % of the steps of a shipped policy;
    there every sample clips to full speed, so the policy no longer tries slower speeds and
    cannot learn to brake again. A bounded mean stays inside the box, and half the samples
    around it fall inside too. Without ``bounded_mean`` this is exactly "MultiInputPolicy", and
    the state dict is the same either way.
    """

    def __init__(self, *args, bounded_mean: bool = False, **kwargs):
        self.bounded_mean = bool(bounded_mean)
        super().__init__(*args, **kwargs)

    def mean_actions(self, latent_pi: torch.Tensor) -> torch.Tensor:
        mean = self.action_net(latent_pi)
        return torch.tanh(mean) if self.bounded_mean else mean

    def _get_action_dist_from_latent(self, latent_pi: torch.Tensor):
        return self.action_dist.proba_distribution(self.mean_actions(latent_pi), self.log_std)

    def _get_constructor_parameters(self) -> dict:
        return {**super()._get_constructor_parameters(), "bounded_mean": self.bounded_mean}


def policy_kwargs(network: str = "light", bounded_mean: bool = False) -> dict:
    """SB3 ``policy_kwargs`` for a `DrlVoPolicy`: extractor, [256] policy and [128] value heads."""
    if network not in NETWORKS:
        raise ValueError(f"network must be one of {sorted(NETWORKS)}, got {network!r}")
    return {
        "features_extractor_class": NETWORKS[network],
        "features_extractor_kwargs": {"features_dim": FEATURES_DIM},
        "net_arch": {"pi": [256], "vf": [128]},
        "activation_fn": nn.ReLU,
        "bounded_mean": bounded_mean,
    }
