"""The simulator's results must not depend on the CPU kernels its libraries pick (issue 19's
rule, for the env itself): seeded random rollouts give the same digest of every observation and
reward with numba compiling for a generic x86-64 CPU, with glibc's libm taking its non-FMA
variants, and with numpy dispatching as on an AVX2 CPU, as on this host. The children run from
the repository root, with fresh numba caches."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest
from kernels import LIBM_NO_FMA, numpy_disable_above_avx2

pytestmark = pytest.mark.skipif(
    platform.system() != "Linux" or platform.machine() != "x86_64",
    reason="the switches are x86-64 glibc and numpy dispatch names",
)

TESTS = Path(__file__).resolve().parents[1]
_ROLLOUTS = f"""
import sys
sys.path.insert(0, {str(TESTS)!r})
from helpers import rollout_digest
print(rollout_digest("CrowdNav-Lobby-v1", seed=3, steps=400, num_pedestrians=55),
      rollout_digest("CrowdNav-Freiburg-v1", seed=3, steps=400, num_pedestrians=35,
                     global_search="astar"))
"""


def _digests(tmp_path, name: str, overrides: dict) -> str:
    # libm and numpy switches act at run time: they share the host's numba cache
    cache = "generic" if "NUMBA_CPU_NAME" in overrides else "host"
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "NPY_"))}
    env.update(NUMBA_CACHE_DIR=str(tmp_path / f"numba-{cache}"), OMP_NUM_THREADS="1", **overrides)
    out = subprocess.run([sys.executable, "-c", _ROLLOUTS], env=env, cwd=TESTS.parent,
                         capture_output=True, text=True)  # fmt: skip
    assert out.returncode == 0, f"{name}: {out.stderr}"
    return out.stdout.strip()


def test_rollouts_identical_under_every_kernel_switch(tmp_path):
    switches = {"numba_generic": {"NUMBA_CPU_NAME": "generic"},
                "libm_no_fma": {"GLIBC_TUNABLES": LIBM_NO_FMA}}  # fmt: skip
    avx2 = numpy_disable_above_avx2()
    if avx2:  # only where this CPU has dispatch targets above AVX2
        switches["numpy_avx2"] = {"NPY_DISABLE_CPU_FEATURES": avx2}
    host = _digests(tmp_path, "host", {})
    for name, overrides in switches.items():
        assert _digests(tmp_path, name, overrides) == host, name
