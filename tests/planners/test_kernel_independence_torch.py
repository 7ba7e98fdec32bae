"""Issue 19 for the torch planners: CrowdSurfer's and DRL-VO's decisions must not depend on the
CPU kernels torch, numba, numpy or libm pick.

With the harness of tests/kernels.py (children, fresh NUMBA_CACHE_DIR each, never
OPENBLAS_CORETYPE), on one machine:
- the same evaluation cell gives identical trial records and command digests on the host, with
  numba compiling for a generic x86-64 CPU and torch's ATen kernels at AVX2, and with torch at
  its most conservative kernels (ATen ``default``, oneDNN at SSE4.1, MKL in its compatible
  mode); a probe child shows those torch switches do move torch's own forward pass, so the
  identity is not vacuous;
- no numpy BLAS/LAPACK call inside their reset/act, and no FMA in their numba kernels;
- their commands on a fixed observation stream are bit-identical with numpy dispatching as on
  an AVX2 CPU and with glibc's libm taking its non-FMA variants.
"""

from __future__ import annotations

import json
import platform
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from kernels import (
    LIBM_NO_FMA,
    blas_shim,
    numpy_disable_above_avx2,
    start_cell,
    start_replay,
    strip_timing,
)

ROOT = Path(__file__).resolve().parents[2]  # the repository root: subprocesses start there
PLANNERS = ["crowdsurfer", "drl_vo"]
# What the torch planners used to depend on (each moved the shipped networks' outputs here).
TORCH_CONSERVATIVE = {"ATEN_CPU_CAPABILITY": "default", "ONEDNN_MAX_CPU_ISA": "SSE41",
                      "MKL_CBWR": "COMPATIBLE"}  # fmt: skip
GENERIC = {"NUMBA_CPU_NAME": "generic", "ATEN_CPU_CAPABILITY": "avx2"}

pytestmark = pytest.mark.skipif(
    platform.system() != "Linux" or platform.machine() != "x86_64" or not shutil.which("gcc"),
    reason="the BLAS shim is x86-64 Linux assembly built with gcc",
)

# Torch's own forward of both shipped networks on fixed inputs, and the ATen capability in use.
PROBE = """
import hashlib, json, torch
from crowdnav_bench.baselines.drl_vo.weights import load_policy
from crowdnav_bench.planners.crowdsurfer.weights import load_models
torch.set_num_threads(1)
g = torch.Generator().manual_seed(0)
policy, _ = load_policy()
_, perception, _, _ = load_models()
with torch.inference_mode():
    obs = {"image": torch.rand(1, 3, 80, 80, generator=g) * 2 - 1, "goal": torch.zeros(1, 2)}
    a = policy._predict(obs, deterministic=True)
    occ = (torch.rand(1, 1, 100, 100, generator=g) > 0.97).float()
    c = perception(occ, torch.randn(1, 5, 10, 5, generator=g), torch.randn(1, 5, generator=g))
h = hashlib.sha256(a.numpy().tobytes() + c.numpy().tobytes()).hexdigest()
print(json.dumps({"digest": h, "capability": torch.backends.cpu.get_cpu_capability()}))
"""


def probe(env_overrides: dict[str, str]) -> dict:
    import os

    env = {**os.environ, "OMP_NUM_THREADS": "1", **env_overrides}
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True,
                         text=True, check=True, cwd=ROOT).stdout  # fmt: skip
    return json.loads(out.strip().splitlines()[-1])


def record_stream(path, period: float, steps: int = 30):
    """Observations of a Lobby trial at DRL-VO's control period (its reset refuses another),
    driven by pure pursuit, in the format of kernels.record_stream (which records at pure
    pursuit's own period); CrowdSurfer replays the same stream."""
    import numpy as np

    from crowdnav_bench.eval.protocol import make_env
    from crowdnav_bench.eval.spec import RunSpec
    from crowdnav_bench.planning import make_planner

    driver = make_planner("pure_pursuit")
    env = make_env(RunSpec(planner="pure_pursuit", world="lobby", peds=35, seed=0), period)
    start = env.world.robot_start
    obs, _ = env.reset(seed=0, options={"start": (start.x, start.y, start.yaw),
                                        "goal": env.world.route[0]})  # fmt: skip
    driver.reset({**env.env_info(), "seed": 0})
    frames: dict[str, list] = {key: [] for key in obs}
    for _ in range(steps):
        for key, value in obs.items():
            frames[key].append(np.asarray(value))
        obs, *_ = env.step(driver.act(obs))
    np.savez(path, env_info=json.dumps(env.env_info()),
             **{f"obs/{k}": np.stack(v) for k, v in frames.items()})  # fmt: skip
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Host (under the BLAS-counting shim) and generic children side by side; then, on the
    host's numba cache, the torch-conservative cell and the replays under numpy/libm switches."""
    from crowdnav_bench.baselines.drl_vo.planner import CONTROL_PERIOD

    tmp = tmp_path_factory.mktemp("kernels_torch")
    shim, shim_env = blas_shim(tmp)
    host = start_cell(PLANNERS, shim_env, tmp / "numba-host", preload=shim, asm=True)
    generic = start_cell(PLANNERS, GENERIC, tmp / "numba-generic")
    out = {"probe/host": probe({}), "probe/torch": probe(TORCH_CONSERVATIVE)}
    out["host"] = host.result()
    children = {"torch": start_cell(PLANNERS, TORCH_CONSERVATIVE, tmp / "numba-host")}
    stream = record_stream(tmp / "stream.npz", CONTROL_PERIOD)
    switches = {"host": {}, "numpy_avx2": {"NPY_DISABLE_CPU_FEATURES": numpy_disable_above_avx2()},
                "libm_no_fma": {"GLIBC_TUNABLES": LIBM_NO_FMA}}  # fmt: skip
    for k, env in switches.items():
        children[f"replay/{k}"] = start_replay(PLANNERS, stream, env, tmp / "numba-host")
    out["generic"] = generic.result()
    out.update({name: child.result() for name, child in children.items()})
    return out


def test_torch_switches_move_torch_itself(runs):
    """Otherwise identical records under them would show nothing."""
    assert runs["probe/torch"]["capability"] == "DEFAULT"
    assert runs["probe/torch"]["digest"] != runs["probe/host"]["digest"]


@pytest.mark.parametrize("switch", ["generic", "torch"])
@pytest.mark.parametrize("planner", PLANNERS)
def test_cell_identical_under_kernel_switches(runs, planner, switch):
    host = runs["host"]["planners"][planner]
    other = runs[switch]["planners"][planner]
    assert host["steps"] >= 50
    assert host["digest"] == other["digest"]
    assert strip_timing(host["trials"]) == strip_timing(other["trials"])


@pytest.mark.parametrize("planner", PLANNERS)
def test_no_blas_on_the_decision_path(runs, planner):
    probe = runs["host"]["probe"]
    assert probe["matmul"] >= 1 and probe["solve"] >= 1 and probe["correct"], probe
    blas = runs["host"]["planners"][planner]["blas"]
    assert blas == 0, f"{planner}: {blas} BLAS/LAPACK calls in reset/act"


def test_numba_kernels_have_no_fused_multiply_adds(runs):
    fma = runs["host"]["fma"]
    assert any(k.startswith("crowdnav_bench.planners.crowdsurfer.exact_nn") for k in fma), fma
    assert not any(fma.values()), {k: v for k, v in fma.items() if v}


@pytest.mark.parametrize("switch", ["numpy_avx2", "libm_no_fma"])
@pytest.mark.parametrize("planner", PLANNERS)
def test_commands_identical_under_numpy_and_libm_switches(runs, planner, switch):
    if switch == "numpy_avx2" and not numpy_disable_above_avx2():
        pytest.skip("no numpy dispatch target above AVX2 on this CPU: nothing to switch off")
    host = runs["replay/host"]["planners"][planner]
    other = runs[f"replay/{switch}"]["planners"][planner]
    assert host["steps"] == other["steps"] == 30
    assert host["commands"] == other["commands"]
