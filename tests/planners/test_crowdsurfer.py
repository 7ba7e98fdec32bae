"""CrowdSurfer: model shapes and round trips, sampling, weights, preprocessing, training."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from crowdnav_bench.artifacts import record_checksum
from crowdnav_bench.eval.cli import main as eval_main
from crowdnav_bench.planners.crowdsurfer import train_pixelcnn, train_vqvae
from crowdnav_bench.planners.crowdsurfer.data import collect
from crowdnav_bench.planners.crowdsurfer.data.dataset import (
    FOLDER_STRIDE,
    ExpertData,
    keep_shard_fraction,
    load_shards,
    mirror,
    obstacle_ahead,
    split,
)
from crowdnav_bench.planners.crowdsurfer.features import (
    MAP_SIZE,
    FeatureBuilder,
    network_inputs,
    occupancy_map,
)
from crowdnav_bench.planners.crowdsurfer.models import (
    ConditionalPixelCNN,
    PerceptionNet,
    TrajectoryVQVAE,
)
from crowdnav_bench.planners.crowdsurfer.planner import CrowdSurferPlanner
from crowdnav_bench.planners.crowdsurfer.training import (
    CheckpointError,
    load_checkpoint,
    save_checkpoint,
    tensors,
    upgrade_checkpoint,
)
from crowdnav_bench.planners.crowdsurfer.weights import (
    CrowdSurferWeightsError,
    load_models,
    save_weights,
)

# A short expert run: few pedestrians, a small PRIEST budget, one trial per shard; shard 1 has
# unmapped obstacles on the paths, shard 2 more of them and fewer pedestrians.
TINY = collect.CollectSettings(
    peds=4, shards=1, obstacle_shards=1, obstacles=3, sparse_shards=1, sparse_obstacles=4,
    sparse_peds=2, trials_per_shard=1, seed=7, workers=2, expert="priest", expert_samples=30,
    expert_iterations=2,
)  # fmt: skip


def random_batch(b: int, seed: int = 0):
    g = torch.Generator().manual_seed(seed)
    occ = (torch.rand(b, 1, MAP_SIZE, MAP_SIZE, generator=g) > 0.97).float()
    peds = torch.randn(b, 5, 10, 5, generator=g)
    heading = torch.randn(b, 5, generator=g)
    return occ, peds, heading


def write_weights(path, num_latents: int = 4):
    torch.manual_seed(0)
    vq = TrajectoryVQVAE(num_latents=num_latents)
    perception = PerceptionNet()
    prior = ConditionalPixelCNN(num_latents=num_latents)
    sizes = {"num_codes": 64, "num_latents": num_latents}
    save_weights(
        path,
        vqvae={"sizes": {"num_latents": num_latents}, "state_dict": vq.state_dict()},
        perception={"sizes": {}, "state_dict": perception.state_dict()},
        prior={"sizes": sizes, "state_dict": prior.state_dict()},
        meta={"note": "random", "score": np.float32(0.5)},
    )
    return vq, perception, prior


@pytest.mark.parametrize("num_latents", [2, 4, 8])
def test_vqvae_shapes_and_round_trip(num_latents):
    vq = TrajectoryVQVAE(num_latents=num_latents).eval()
    coeffs = torch.randn(6, 2, 11)
    recon, idx, losses = vq(coeffs)
    assert recon.shape == (6, 2, 11) and idx.shape == (6, num_latents) and losses.shape == (2,)
    assert idx.min() >= 0 and idx.max() < 64
    # Indices -> decoder gives exactly the reconstruction of the forward pass.
    torch.testing.assert_close(vq.decode_indices(vq.code_indices(coeffs)), recon)
    # A codebook vector quantises to itself.
    codes = vq.quantizer.codebook.weight[:num_latents][None]
    assert vq.quantizer.indices(codes).tolist() == [list(range(num_latents))]


def test_perception_gives_one_vector_per_scene():
    net = PerceptionNet(out=96).eval()
    out = net(*random_batch(3))
    assert out.shape == (3, 96) and torch.isfinite(out).all()
    single = net(*(x[1:2] for x in random_batch(3)))
    torch.testing.assert_close(single, out[1:2], rtol=1e-5, atol=1e-5)


def test_pixelcnn_logits_at_i_see_only_earlier_indices():
    torch.manual_seed(1)
    prior = ConditionalPixelCNN(num_latents=6).eval()
    idx, cond = torch.randint(0, 64, (3, 6)), torch.randn(3, 128)
    logits = prior(idx, cond)
    assert logits.shape == (3, 64, 6)
    for i in range(6):
        changed = idx.clone()
        changed[:, i] = (changed[:, i] + 1) % 64
        moved = (prior(changed, cond) - logits).abs().amax(dim=(0, 1)) > 1e-6
        assert moved.tolist() == [j > i for j in range(6)]
    other = prior(idx, torch.randn(3, 128))
    assert (other - logits).abs().amax() > 1e-4  # the conditioning reaches every position


def test_sampling_is_autoregressive_and_seeded():
    torch.manual_seed(2)
    prior = ConditionalPixelCNN(num_latents=5).eval()
    cond = torch.randn(1, 128)
    a = prior.sample(cond, 50, torch.Generator().manual_seed(3))
    b = prior.sample(cond, 50, torch.Generator().manual_seed(3))
    assert a.shape == (50, 5) and torch.equal(a, b)
    assert len({tuple(r) for r in a.tolist()}) > 25  # untrained prior: near-uniform, diverse
    # Near zero temperature sampling is greedy decoding, one position after the other.
    greedy = torch.zeros(1, 5, dtype=torch.long)
    for i in range(5):
        greedy[0, i] = prior(greedy, cond)[0, :, i].argmax()
    cold = prior.sample(cond, 4, torch.Generator().manual_seed(0), temperature=1e-6)
    assert (cold == greedy).all()
    independent = prior.sample(cond, 50, torch.Generator().manual_seed(3), autoregressive=False)
    assert independent.shape == (50, 5) and not torch.equal(independent, a)


def test_mirror_reflects_a_scene_across_the_robot_axis():
    occ = np.zeros((1, MAP_SIZE, MAP_SIZE), np.float32)
    occ[0, 60, 70] = 1.0  # x = 1.05 m, y = 2.05 m
    peds = np.zeros((1, 5, 10, 5), np.float32)
    peds[0, -1, 0] = [2.0, 1.0, 0.5, -0.3, 1.0]
    heading = np.array([[0.6, 0.8, 1.0, 0.5, 0.2]], np.float32)
    coeffs = np.ones((1, 2, 11), np.float32)
    occ2, peds2, heading2, coeffs2 = mirror(occ, peds, heading, coeffs)
    assert occ2[0, 60, MAP_SIZE - 1 - 70] == 1.0 and occ2.sum() == 1.0
    np.testing.assert_array_equal(peds2[0, -1, 0], np.float32([2.0, -1.0, 0.5, 0.3, 1.0]))
    np.testing.assert_array_equal(heading2[0], np.array([0.6, -0.8, 1.0, 0.5, -0.2], np.float32))
    np.testing.assert_array_equal(coeffs2[0, 1], -np.ones(11))


def test_obstacle_ahead_needs_a_blocked_way_and_a_clear_side():
    pillar = np.full(1080, 30.0)
    pillar[535:546] = 2.1  # a 0.4 m arc 2.1 m straight ahead
    wall = pillar.copy()
    wall[380:700] = 2.1 / np.cos(np.deg2rad(0.25 * np.arange(-160, 160)))  # across, +-1.8 m
    beside = np.full(1080, 30.0)
    beside[600:606] = 2.0  # 15 degrees to the left, 0.5 m off the axis: not in the way
    maps = np.stack(
        [occupancy_map(s).reshape(-1) for s in (pillar, wall, beside, np.full(1080, 30.0))]
    )
    packed = np.packbits(maps, axis=1)
    np.testing.assert_array_equal(obstacle_ahead(packed), [True, False, False, False])
    np.testing.assert_array_equal(obstacle_ahead(packed, chunk=3), [True, False, False, False])


def test_a_fraction_of_the_shards_is_spread_over_the_shard_ids():
    shard = np.repeat(np.arange(1, 21), 3)  # 20 shards of 3 samples
    n = len(shard)
    zeros = [np.zeros((n, *shape), np.float32) for shape in ((1, 1, 1), (5,), (2, 11))]
    data = ExpertData(np.zeros((n, 1), np.uint8), *zeros, shard)
    assert np.array_equal(np.unique(keep_shard_fraction(data, 0.25).shard), [4, 8, 12, 16, 20])
    half = keep_shard_fraction(data, 0.5)
    assert len(half) == 30 and np.array_equal(np.unique(half.shard), np.arange(2, 21, 2))
    assert len(keep_shard_fraction(data, 1.0)) == n
    with pytest.raises(ValueError, match="train_fraction"):
        keep_shard_fraction(data, 0.0)


def test_occupancy_map_puts_a_return_in_its_cell():
    scan = np.full(1080, 30.0)
    scan[540] = 2.05  # straight ahead
    scan[720] = 3.0  # 45 degrees to the left: x = y = 2.12 m
    grid = occupancy_map(scan)
    assert grid.sum() == 2 and grid[70, 50] and grid[71, 71]


def test_feature_history_moves_past_tracks_into_the_current_frame():
    builder = FeatureBuilder(control_period=0.1)
    obs = {"pedestrians": np.array([[3.0, 0.0, 0.0, 0.0]]), "pedestrians_mask": np.ones(1),
           "velocity": np.array([1.0, 0.0]), "goal": np.array([5.0, 0.0])}  # fmt: skip
    builder(obs)
    # One period later the robot drove 0.1 m ahead: a standing pedestrian is 0.1 m nearer.
    f = builder({**obs, "pedestrians": np.array([[2.9, 0.0, 0.0, 0.0]])})
    np.testing.assert_allclose(f.pedestrians[-2:, 0, :2], [[2.9, 0.0], [2.9, 0.0]], atol=1e-6)
    assert f.pedestrians[:3, :, 4].sum() == 0 and f.pedestrians[-2:, 0, 4].tolist() == [1, 1]
    np.testing.assert_allclose(f.heading, [1.0, 0.0, 1.0, 1.0, 0.0])


def test_weights_round_trip(tmp_path):
    path = tmp_path / "w.pt"
    vq, perception, prior = write_weights(path)
    vq2, perception2, prior2, meta = load_models(path)
    assert meta == {"note": "random", "score": 0.5}
    for a, b in ((vq, vq2), (perception, perception2), (prior, prior2)):
        for (ka, va), (kb, vb) in zip(a.state_dict().items(), b.state_dict().items(), strict=True):
            assert ka == kb and torch.equal(va, vb)


def test_missing_corrupt_and_mismatched_weights_give_clear_errors(tmp_path):
    with pytest.raises(CrowdSurferWeightsError, match="not found.*train_vqvae"):
        load_models(tmp_path / "absent.pt")
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"\x00not a torch file" * 10)
    with pytest.raises(CrowdSurferWeightsError, match="no recorded checksum.*train_pixelcnn"):
        load_models(corrupt)
    record_checksum(corrupt)  # past the checksum, torch itself refuses it
    with pytest.raises(CrowdSurferWeightsError, match="corrupt.*train_pixelcnn"):
        load_models(corrupt)
    foreign = tmp_path / "foreign.pt"
    torch.save({"weights": torch.zeros(3)}, foreign)
    record_checksum(foreign)
    with pytest.raises(CrowdSurferWeightsError, match="not a CrowdSurfer weight file"):
        load_models(foreign)
    wrong = tmp_path / "wrong.pt"
    write_weights(wrong)
    payload = torch.load(wrong, weights_only=True)
    payload["pixelcnn"]["sizes"]["channels"] = 32
    torch.save(payload, wrong)
    with pytest.raises(CrowdSurferWeightsError, match="does not match its recorded checksum"):
        load_models(wrong)
    record_checksum(wrong)
    with pytest.raises(CrowdSurferWeightsError, match="does not fit"):
        load_models(wrong)
    with pytest.raises(CrowdSurferWeightsError, match="not found"):
        CrowdSurferPlanner(weights=tmp_path / "absent.pt")


def test_planner_is_seeded_and_reports_its_samples(tmp_path):
    write_weights(tmp_path / "w.pt")
    planner = CrowdSurferPlanner(weights=tmp_path / "w.pt")
    scan = np.full(1080, 30.0)
    scan[400:680] = 2.5
    obs = {"scan": scan, "goal": np.array([6.0, 0.0]), "velocity": np.array([0.5, 0.0]),
           "pedestrians": np.array([[2.0, 1.0, -0.5, 0.0]]),
           "pedestrians_mask": np.ones(1)}  # fmt: skip
    runs = []
    for _ in range(2):
        planner.reset({"seed": 11})
        runs.append([planner.act(obs) for _ in range(3)])
    np.testing.assert_array_equal(runs[0], runs[1])
    v, w = runs[0][-1]
    assert 0.0 <= v <= 1.0 and abs(w) <= 2.0
    d = planner.debug
    assert d["prior_samples"].shape == (50, 50, 2) and d["refined"].shape == (50, 50, 2)
    assert d["chosen"].shape == (50, 2)


@pytest.fixture(scope="module")
def tiny_data(tmp_path_factory):
    out = tmp_path_factory.mktemp("expert")
    summary = collect.collect(replace(TINY, out=str(out)))
    return out, summary


def test_collection_summary_and_resume(tiny_data):
    out, summary = tiny_data
    assert summary["shards"] == 3 and summary["trials"] == 3
    assert [k["shards"] for k in summary["by_kind"].values()] == [1, 1, 1]
    assert sum(k["samples"] for k in summary["by_kind"].values()) == summary["samples"]
    assert 0 <= summary["obstacle_ahead"] <= summary["samples"]
    assert summary["samples"] == len(load_shards(out).coeffs) > 0
    assert 0.0 < summary["hours_driven"] and 0.0 <= summary["expert_success_rate"] <= 1.0
    stamp = (out / "shard_00000.npz").stat().st_mtime_ns
    assert collect.collect(replace(TINY, out=str(out))) == summary  # finished shards are kept
    assert (out / "shard_00000.npz").stat().st_mtime_ns == stamp
    with pytest.raises(SystemExit, match=r"expert: 'priest' there, 'oracle' now"):
        collect.collect(replace(TINY, out=str(out), expert="oracle"))  # would mix two experts
    moved = out.parent / f"{out.name}_moved"  # run-only settings: workers, the directory
    shutil.copytree(out, moved)
    again = collect.collect(replace(TINY, out=str(moved), workers=1))
    assert again["samples"] == summary["samples"] and again["shards"] == summary["shards"]


def test_two_data_folders_load_as_one_with_their_own_validation_shards(tiny_data, tmp_path):
    out, _ = tiny_data
    other = tmp_path / "other"
    shutil.copytree(out, other)
    one, both = load_shards(out), load_shards(f"{out},{other}")
    assert len(both) == 2 * len(one)
    assert np.array_equal(np.unique(both.shard), [0, 1, 2, FOLDER_STRIDE, FOLDER_STRIDE + 1,
                                                  FOLDER_STRIDE + 2])  # fmt: skip
    val = split(both)[1]
    assert np.array_equal(np.unique(val.shard), [0, FOLDER_STRIDE])  # shard 0 of each folder
    with pytest.raises(FileNotFoundError, match="no expert shards"):
        load_shards(f"{out},{tmp_path / 'missing'}")


def test_preprocessing_identical_in_collection_and_planner(tiny_data, tmp_path):
    """Replays shard 0's trial and captures what the planner feeds its perception net."""
    out, _ = tiny_data
    data = load_shards(out)
    data = data.subset(np.flatnonzero(data.shard == 0))
    write_weights(tmp_path / "w.pt")
    planner = CrowdSurferPlanner(weights=tmp_path / "w.pt")
    planner.reset({})
    seen, exact = [], planner.exact_perception  # what acting feeds the networks

    def record(*inputs):
        seen.append(network_inputs(*inputs))
        return exact(*inputs)

    planner.exact_perception = record
    cfg = replace(TINY, out=str(out))
    env, expert = collect.make_env(cfg, 0), collect.make_expert(cfg)
    obs, _ = env.reset(seed=collect.env_seed(cfg, 0))
    expert.reset({"seed": collect.expert_seed(cfg, 0, 0)})
    for _ in range(len(data.coeffs)):
        planner.condition(obs)
        obs, *_ = env.step(expert.act(obs))
    assert len(seen) == len(data.coeffs) > 100
    for k, planner_inputs in enumerate(seen):
        training_inputs = tensors(data, np.array([k]))[:3]
        for a, b in zip(planner_inputs, training_inputs, strict=True):
            assert torch.equal(torch.from_numpy(a), b), k


def test_tiny_training_run_end_to_end(tiny_data, tmp_path):
    out, _ = tiny_data
    common = ["--data", str(out), "--out-dir", str(tmp_path), "--threads", "1"]
    train_vqvae.main([*common, "--epochs", "2", "--batch-size", "64"])
    rows = (tmp_path / "curves" / "vqvae.csv").read_text().splitlines()
    assert rows[0].startswith("epoch,") and len(rows) == 3
    train_vqvae.main([*common, "--epochs", "3", "--batch-size", "64"])  # resumes for one more
    assert len((tmp_path / "curves" / "vqvae.csv").read_text().splitlines()) == 4
    weights = tmp_path / "cs.pt"
    train_pixelcnn.main([*common, "--epochs", "1", "--val-scenes", "4", "--weights", str(weights)])
    assert (tmp_path / "curves" / "pixelcnn.png").is_file()
    planner = CrowdSurferPlanner(weights=weights)
    assert planner.meta["train_samples"] > 0 and planner.meta["pixelcnn"]["epoch"] == 1
    planner.reset({"seed": 0})
    env = collect.make_env(replace(TINY, out=str(out)), 0)
    obs, _ = env.reset(seed=3)
    v, w = planner.act(obs)
    assert 0.0 <= v <= 1.0 and abs(w) <= 2.0


def interrupted_after(script, monkeypatch, epochs: int):
    """Make ``script`` stop (as Ctrl-C would) right after saving its checkpoint of ``epochs``."""
    save = script.save_checkpoint

    def save_then_stop(payload, path):
        save(payload, path)
        if payload["epoch"] == epochs:
            raise KeyboardInterrupt

    monkeypatch.setattr(script, "save_checkpoint", save_then_stop)


def identical(a, b) -> bool:
    if isinstance(a, torch.Tensor):
        return isinstance(b, torch.Tensor) and a.dtype == b.dtype and torch.equal(a, b)
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(identical(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple):
        return type(a) is type(b) and len(a) == len(b) and all(map(identical, a, b))
    return type(a) is type(b) and a == b


def same_run(a: Path, b: Path, name: str) -> None:
    """Two training runs' checkpoints and curves agree in everything but wall time."""
    ca, cb = (torch.load(d / "checkpoints" / f"{name}.pt", weights_only=True) for d in (a, b))
    assert ca.keys() == cb.keys()
    for key in ca.keys() - {"wall", "settings"}:
        va, vb = ca[key], cb[key]
        if key == "metrics":
            va, vb = ({k: v for k, v in m.items() if k != "wall_s"} for m in (va, vb))
        assert identical(va, vb), key
    rows = [(d / "curves" / f"{name}.csv").read_text().splitlines() for d in (a, b)]
    strip = [[",".join(r.split(",")[:1] + r.split(",")[2:]) for r in rs] for rs in rows]
    assert len(rows[0]) > 2 and strip[0] == strip[1]  # wall_s is the second column


def test_interrupted_training_resumes_exactly(tiny_data, tmp_path, monkeypatch):
    out, _ = tiny_data
    whole, parts = tmp_path / "whole", tmp_path / "parts"
    vq = ["--data", str(out), "--threads", "1", "--epochs", "3", "--batch-size", "64"]
    px = ["--data", str(out), "--threads", "1", "--epochs", "2", "--val-scenes", "4"]
    train_vqvae.main([*vq, "--out-dir", str(whole)])
    train_pixelcnn.main([*px, "--out-dir", str(whole), "--weights", str(whole / "w.pt")])
    with monkeypatch.context() as m:
        interrupted_after(train_vqvae, m, 1)
        with pytest.raises(KeyboardInterrupt):
            train_vqvae.main([*vq, "--out-dir", str(parts)])
    train_vqvae.main([*vq, "--out-dir", str(parts)])
    same_run(whole, parts, "vqvae")
    with monkeypatch.context() as m:
        interrupted_after(train_pixelcnn, m, 1)
        with pytest.raises(KeyboardInterrupt):
            train_pixelcnn.main([*px, "--out-dir", str(parts), "--weights", str(parts / "w.pt")])
    train_pixelcnn.main([*px, "--out-dir", str(parts), "--weights", str(parts / "w.pt")])
    same_run(whole, parts, "pixelcnn")


def test_altered_or_unrecorded_checkpoints_are_refused(tiny_data, tmp_path):
    out, _ = tiny_data
    args = ["--data", str(out), "--out-dir", str(tmp_path), "--threads", "1", "--epochs", "1"]
    train_vqvae.main(args)
    ckpt = tmp_path / "checkpoints" / "vqvae.pt"
    payload = load_checkpoint(ckpt, "VQ-VAE", "")  # weights_only=True
    assert payload["epoch"] == 1 and type(payload["metrics"]["train_recon"]) is float
    good = ckpt.read_bytes()
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 1
    ckpt.write_bytes(bytes(flipped))
    with pytest.raises(CheckpointError, match=f"{ckpt}.*does not match its recorded checksum"):
        train_vqvae.main([*args[:-1], "2"])  # resuming
    with pytest.raises(CheckpointError, match="VQ-VAE checkpoint.*does not match.*train_vqvae"):
        train_pixelcnn.main(args)  # its frozen VQ-VAE
    ckpt.write_bytes(good)
    ckpt.with_name("vqvae.pt.sha256").unlink()
    with pytest.raises(CheckpointError, match="no recorded checksum.*crowdnav_bench.artifacts"):
        train_vqvae.main([*args[:-1], "2"])
    # A checkpoint of the old form (numpy scalars need a pickled global): refused by torch's
    # weights_only loader even with a recorded checksum, then converted once.
    legacy = tmp_path / "legacy.pt"
    torch.save({**payload, "metrics": {"val_ade": np.float64(0.25)}}, legacy)
    record_checksum(legacy)
    with pytest.raises(CheckpointError, match="corrupt or holds more than tensors"):
        load_checkpoint(legacy, "VQ-VAE", "")
    upgrade_checkpoint(legacy)
    assert load_checkpoint(legacy, "VQ-VAE", "")["metrics"] == {"val_ade": 0.25}
    with pytest.raises(TypeError, match=r"checkpoint\['metrics'\]\['x'\] is a ndarray"):
        save_checkpoint({"epoch": 1, "metrics": {"x": np.zeros(2)}}, tmp_path / "bad.pt")


def test_registered_lazily_without_importing_torch():
    code = (
        "import sys, crowdnav_bench; from crowdnav_bench.planning import discover, "
        "available_planners; discover(); assert 'crowdsurfer' in available_planners(); "
        "assert 'torch' not in sys.modules, 'torch imported by discovery'"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=Path(__file__).parents[2])


def test_shipped_prior_passes_an_obstacle_on_both_sides():
    """The diversity figure's scene: the trained prior proposes both ways round the pillar."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "experiments" / "investigations"))
    from crowdsurfer_diversity import scene, sides

    planner = CrowdSurferPlanner(warm_start=False)
    planner.reset({"seed": 0})
    planner.act(scene())
    left, right, _ = sides(planner.debug["prior_samples"])
    assert left >= 5 and right >= 5, (left, right)


def test_homotopy_classes_tell_the_sides_of_a_pedestrian_apart():
    """prior_vs_gaussian.py's class count: left, right and "not passed" are three classes."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "experiments" / "investigations"))
    from prior_vs_gaussian import homotopy_classes

    def line(y: float, reach: float = 1.0) -> np.ndarray:  # straight ahead at lateral offset y
        return np.stack([np.linspace(0.0, 4.0 * reach, 50), np.full(50, y)], axis=1)

    dyn_x, dyn_y = np.full((1, 50), 2.0), np.zeros((1, 50))  # a person standing 2 m ahead
    same_side = np.stack([line(0.5), line(0.6)])
    assert homotopy_classes(same_side, dyn_x, dyn_y, near=2.0, turn=np.pi / 3) == 1
    both = np.stack([line(0.5), line(-0.5), line(0.6)])
    assert homotopy_classes(both, dyn_x, dyn_y, near=2.0, turn=np.pi / 3) == 2
    short = np.stack([line(0.5), line(-0.5), line(0.3, reach=0.1)])  # stops 1.6 m short
    assert homotopy_classes(short, dyn_x, dyn_y, near=2.0, turn=np.pi / 3) == 3


def test_eval_cli_runs_crowdsurfer_with_the_shipped_weights(tmp_path):
    argv = ["--planner", "crowdsurfer", "--world", "lobby", "--peds", "5", "--goals", "2",
            "--time-limit", "30", "--no-progress", "--out", str(tmp_path / "out")]  # fmt: skip
    assert eval_main(argv) == 0
    rows = [json.loads(line) for line in (tmp_path / "out" / "trials.jsonl").open()]
    trials = [r for r in rows if r["type"] == "trial"]
    assert len(trials) == 2 and all(r["outcome"] != "planner_error" for r in trials), trials
