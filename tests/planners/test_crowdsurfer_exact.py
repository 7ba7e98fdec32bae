"""CrowdSurfer's kernel-independent inference (planners/crowdsurfer/inference.py) against the
torch networks it is built from, on the shipped weights and real observations."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.planners.crowdsurfer import exact_nn
from crowdnav_bench.planners.crowdsurfer.features import FeatureBuilder, network_inputs
from crowdnav_bench.planners.crowdsurfer.inference import (
    ExactDecoder,
    ExactPerception,
    ExactSampler,
)
from crowdnav_bench.planners.crowdsurfer.models import ConditionalPixelCNN
from crowdnav_bench.planners.crowdsurfer.planner import CrowdSurferPlanner
from crowdnav_bench.planners.crowdsurfer.weights import load_models

TOL = 1e-5  # float64 against torch's float32 forward


@pytest.fixture(scope="module")
def models():
    return load_models()


@pytest.fixture(scope="module")
def scenes():
    """Features of 30 consecutive steps of a Lobby trial with 30 pedestrians."""
    env = CrowdNavEnv("lobby", num_pedestrians=30, control_period=0.1)
    obs, _ = env.reset(seed=3)
    features, out = FeatureBuilder(0.1), []
    for k in range(30):
        out.append(features(obs))
        obs, *_ = env.step(np.array([0.6, 0.3 * np.sin(0.2 * k)]))
    return out


def torch_condition(perception, f) -> torch.Tensor:
    with torch.inference_mode():
        inputs = network_inputs(f.occupancy, f.pedestrians, f.heading)
        return perception(*(torch.from_numpy(a) for a in inputs))


def test_scalar_functions_match_numpy_to_an_ulp_or_so():
    x = np.concatenate([np.linspace(-30, 30, 2001), [0.0, -0.0, 1e-9, -1e-9, 700.0, -740.0]])
    got = np.array([exact_nn.exp(v) for v in x])
    np.testing.assert_allclose(got, np.exp(x), rtol=5e-16, atol=0)
    got = np.array([exact_nn.tanh(v) for v in x])
    np.testing.assert_allclose(got, np.tanh(x), rtol=5e-16, atol=3e-16)  # 1 - e cancels near 0
    got = np.array([exact_nn.sigmoid(v) for v in x])
    with np.errstate(over="ignore"):  # exp(740) is inf, and the sigmoid there 0
        np.testing.assert_allclose(got, 1.0 / (1.0 + np.exp(-x)), rtol=1e-15)


def test_perception_matches_torch_on_real_features(models, scenes):
    _, perception, _, _ = models
    exact = ExactPerception(perception)
    for f in scenes:
        want = torch_condition(perception, f)[0].double().numpy()
        got = exact(f.occupancy, f.pedestrians, f.heading)
        np.testing.assert_allclose(got, want, atol=TOL, rtol=TOL)
    assert np.abs(want).max() > 0.1  # the vectors compared are not all zero


def decoder_test_indices(num_codes: int, num_latents: int) -> np.ndarray:
    """Every index combination where there are few (L = 2: all 4,096 pairs); for longer codes,
    every code at every position (the others random) plus 4,096 random combinations."""
    if num_latents <= 2:
        grids = np.meshgrid(*[np.arange(num_codes)] * num_latents, indexing="ij")
        return np.stack(grids, -1).reshape(-1, num_latents)
    rng = np.random.default_rng(0)
    idx = rng.integers(0, num_codes, (num_latents * num_codes + 4096, num_latents))
    for p in range(num_latents):
        idx[p * num_codes : (p + 1) * num_codes, p] = np.arange(num_codes)
    return idx


def test_decoder_matches_torch_for_every_index(models):
    vqvae = models[0]
    idx = decoder_test_indices(vqvae.num_codes, vqvae.num_latents)
    with torch.inference_mode():
        want = vqvae.decode_indices(torch.from_numpy(idx)).double().numpy()
    got = ExactDecoder(vqvae)(idx[::-1])[::-1]  # out of order: the de-duplication keeps rows
    np.testing.assert_allclose(got, want, atol=TOL, rtol=TOL)


def check_draws(prior, conds, autoregressive: bool, temperature: float) -> int:
    """Every drawn index is where torch's softmax CDF (at the indices drawn before it) crosses
    the uniform the sampler was given; only a uniform within 1e-5 of a boundary may differ."""
    sampler, checked, distinct = ExactSampler(prior), 0, 0
    for k, cond in enumerate(conds):
        idx = sampler(cond[0].double().numpy(), 50, np.random.default_rng(k), temperature,
                      autoregressive)  # fmt: skip
        uniforms = np.random.default_rng(k).random(idx.shape)  # the sampler's stream
        seen = torch.from_numpy(idx if autoregressive else np.zeros_like(idx))
        with torch.inference_mode():
            logits = prior(seen, cond.expand(len(idx), -1)).double().numpy()  # (N, K, L)
        p = np.exp((logits - logits.max(1, keepdims=True)) / temperature)
        cdf = np.cumsum(p, axis=1) / p.sum(axis=1, keepdims=True)
        for s, i in np.ndindex(*idx.shape):
            want = int(np.searchsorted(cdf[s, :, i], uniforms[s, i], side="right"))
            if want != idx[s, i]:
                assert np.min(np.abs(cdf[s, :, i] - uniforms[s, i])) < 1e-5, (s, i)
            checked += 1
        distinct += len(np.unique(idx, axis=0))
    # A peaked scene may draw one sequence every time (the shipped L = 4 prior at temperature 0.7
    # does in one scene); over all scenes the draws must vary, or only the mode was compared.
    assert distinct > len(conds)
    return checked


@pytest.mark.parametrize(("autoregressive", "temperature"), [(True, 1.0), (True, 0.7), (False, 1)])
def test_shipped_prior_draws_invert_torch_softmax(models, scenes, autoregressive, temperature):
    _, perception, prior, _ = models
    conds = [torch_condition(perception, f) for f in scenes[::6]]
    checked = check_draws(prior, conds, autoregressive, temperature)
    assert checked == 5 * 50 * prior.num_latents


@pytest.mark.parametrize("autoregressive", [True, False])
def test_longer_code_sequences_draw_as_torch(autoregressive):
    """L = 8 (beyond the causal kernel of 3): the positions kept from earlier passes and the
    prefixes shared between samples must give what a full torch pass gives."""
    torch.manual_seed(0)
    prior = ConditionalPixelCNN(num_latents=8).eval()
    with torch.no_grad():  # a peaked prior, so that samples share prefixes
        prior.head[3].weight.mul_(20.0)
    conds = [torch.randn(1, 128, generator=torch.Generator().manual_seed(k)) for k in range(3)]
    assert check_draws(prior, conds, autoregressive, 1.0) == 3 * 50 * 8


def test_planner_draws_from_a_numpy_stream_seeded_per_trial(scenes):
    planner = CrowdSurferPlanner()
    cond = planner.exact_perception(scenes[0].occupancy, scenes[0].pedestrians,
                                    scenes[0].heading)  # fmt: skip
    draws = []
    for seed in (4, 4, 5):
        planner.reset({"seed": seed})
        draws.append(planner.sample_indices(cond))
    np.testing.assert_array_equal(draws[0], draws[1])
    assert not np.array_equal(draws[0], draws[2])


def test_acting_runs_no_torch_network():
    """Every torch module raises when called: acting must not need one."""
    planner = CrowdSurferPlanner()

    def refuse(module, args):
        raise AssertionError(f"torch module {type(module).__name__} called while acting")

    for net in (planner.vqvae, planner.perception, planner.prior):
        for m in net.modules():
            m.register_forward_pre_hook(refuse)
    env = CrowdNavEnv("lobby", num_pedestrians=10, control_period=planner.control_period)
    obs, _ = env.reset(seed=0)
    planner.reset({**env.env_info(), "seed": 0})
    for _ in range(3):
        v, w = planner.act(obs)
        obs, *_ = env.step(np.array([v, w]))
    assert planner.debug["prior_samples"].shape == (50, 50, 2)
