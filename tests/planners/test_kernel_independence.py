"""Issue 19: a planner's decisions must not depend on the CPU kernels its libraries pick.

Shown on one machine with switches that are safe to set (never OPENBLAS_CORETYPE):
- no BLAS/LAPACK call inside PRIEST's or a classical planner's reset/act: numpy's BLAS entry
  points are interposed by an LD_PRELOAD shim that counts them, and the same child proves the
  shim sees a deliberate float64 ``a @ b`` and ``np.linalg.solve``;
- the same evaluation cell gives identical trial records (and command digests) with numba
  compiling for a generic x86-64 CPU as for this host (fresh NUMBA_CACHE_DIR each);
- the planners' commands on a fixed observation stream are bit-identical with numpy
  dispatching as on an AVX2 CPU (NPY_DISABLE_CPU_FEATURES) and with glibc's libm taking its
  non-FMA variants (GLIBC_TUNABLES); the simulator itself still uses numpy/libm (not here).
The harness is tests/kernels.py; torch planners add themselves to the lists below.
"""

from __future__ import annotations

import platform
import shutil

import pytest
from kernels import (
    LIBM_NO_FMA,
    blas_shim,
    numpy_disable_above_avx2,
    start_cell,
    start_replay,
    strip_timing,
)

PLANNERS = ["priest", "pure_pursuit", "dwa", "social_force"]

pytestmark = pytest.mark.skipif(
    platform.system() != "Linux" or platform.machine() != "x86_64" or not shutil.which("gcc"),
    reason="the BLAS shim is x86-64 Linux assembly built with gcc",
)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Host (under the counting shim) and generic-CPU children of the cell, run side by side,
    then the observation-replay children on the host's numba cache.

    CPU time: two fresh numba builds of the simulator and PRIEST (about 10 s each on one
    free core) dominate; each cell trial is 6 s of simulated time (60 steps)."""
    tmp = tmp_path_factory.mktemp("kernels")
    shim, shim_env = blas_shim(tmp)
    stream = tmp / "stream.npz"  # recorded by the host child, then replayed to the planners
    host = start_cell(PLANNERS, shim_env, tmp / "numba-host", preload=shim, asm=True,
                      record_to=stream)  # fmt: skip
    generic = start_cell(PLANNERS, {"NUMBA_CPU_NAME": "generic"}, tmp / "numba-generic")
    out = {"host": host.result()}
    out["replay/host"] = {"planners": out["host"]["replay"]}
    # on the numba cache the host child compiled: these switches do not touch numba
    switches = {"numpy_avx2": {"NPY_DISABLE_CPU_FEATURES": numpy_disable_above_avx2()},
                "libm_no_fma": {"GLIBC_TUNABLES": LIBM_NO_FMA}}  # fmt: skip
    children = {f"replay/{k}": start_replay(PLANNERS, stream, env, tmp / "numba-host")
                for k, env in switches.items()}  # fmt: skip
    out["generic"] = generic.result()
    out.update({name: child.result() for name, child in children.items()})
    return out


def test_blas_shim_sees_a_deliberate_product(runs):
    probe = runs["host"]["probe"]
    assert probe["matmul"] >= 1 and probe["solve"] >= 1 and probe["correct"], probe


@pytest.mark.parametrize("planner", PLANNERS)
def test_no_blas_on_the_decision_path(runs, planner):
    result = runs["host"]["planners"][planner]
    assert result["steps"] > 50
    assert result["blas"] == 0, f"{planner}: {result['blas']} BLAS/LAPACK calls in reset/act"


@pytest.mark.parametrize("planner", PLANNERS)
def test_cell_identical_with_numba_generic(runs, planner):
    host = runs["host"]["planners"][planner]
    generic = runs["generic"]["planners"][planner]
    assert host["digest"] == generic["digest"]
    assert strip_timing(host["trials"]) == strip_timing(generic["trials"])


@pytest.mark.parametrize("switch", ["numpy_avx2", "libm_no_fma"])
@pytest.mark.parametrize("planner", PLANNERS)
def test_commands_identical_under_numpy_and_libm_switches(runs, planner, switch):
    if switch == "numpy_avx2" and not numpy_disable_above_avx2():
        pytest.skip("no numpy dispatch target above AVX2 on this CPU: nothing to switch off")
    host = runs["replay/host"]["planners"][planner]
    other = runs[f"replay/{switch}"]["planners"][planner]
    assert host["steps"] == other["steps"] > 0
    assert host["commands"] == other["commands"]


def test_numba_kernels_have_no_fused_multiply_adds(runs):
    """numba contracts a * b + c into an FMA only under fastmath ('contract'): no kernel the
    host child compiled (PRIEST's, the simulator's) holds an FMA instruction."""
    fma = runs["host"]["fma"]
    assert any(k.startswith("crowdnav_bench.planners.priest.linalg") for k in fma), sorted(fma)
    assert any(k.startswith("crowdnav_bench.sim.") for k in fma), sorted(fma)
    assert not any(fma.values()), {k: v for k, v in fma.items() if v}
