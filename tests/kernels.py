"""Run planners in child processes under CPU-kernel switches and return what they decided.

Issue 19: the vector kernels a library picks for the CPU (OpenBLAS's gemm, numpy's SIMD ``exp``,
glibc's FMA variants of libm, numba's target CPU, torch's ATen capability) must not change a
trial. A child process is the only place such a switch can be set: every one of them is read
once, when its library loads. Used by tests/planners/test_kernel_independence.py; other planners
(the torch ones) join by adding their names and their own switches there.

Parent side:
    run_cell(planners, switch)    -> {planner: [trial records]} of one short evaluation cell
    replay(planners, obs, switch) -> {planner: (K, 2) commands} for a fixed observation stream
    blas_shim(tmp)                -> an LD_PRELOAD library counting numpy's BLAS/LAPACK calls
Each returns the children's results with the BLAS counts (under the shim) in ``blas``.
Child side: ``python tests/kernels.py <request.json>`` (run by the functions above).

Switches (environment overrides; each child also gets its own NUMBA_CACHE_DIR, so no cached
build compiled for another CPU setting is reused). Only switches that make a library take a
more conservative path are used, never OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE: some machines here
need those set to run at all.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve()
TIMING_KEYS = ("compute_us",)  # wall-clock fields of a trial record: differ run to run
CELL = dict(world="lobby", peds=35, seed=0, goals=1, time_limit=6.0)  # 60 steps: CI-sized


def numpy_disable_above_avx2() -> str:
    """NPY_DISABLE_CPU_FEATURES value that makes numpy dispatch as on an AVX2 (x86-64-v3) CPU:
    the dispatch targets this machine has above X86_V3 (the AVX-512 kinds). Empty if none."""
    from numpy._core import _multiarray_umath as umath

    found = umath.__cpu_features__
    above = ("X86_V4", "AVX512_ICL", "AVX512_SPR", "AVX512F", "AVX512_SKX", "AVX512_CLX",
             "AVX512_CNL", "AVX512_KNL", "AVX512_KNM")  # fmt: skip
    return " ".join(n for n in above if n in umath.__cpu_dispatch__ and found.get(n))


# glibc picks libm's exp/log/pow/sin/cos/tan/atan/atan2 variants (FMA, AVX2 or plain SSE2) from
# these bits; disabling them gives the code a CPU without FMA would run.
LIBM_NO_FMA = "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F"


def _env(overrides: Mapping[str, str], cache_dir: Path, preload: Path | None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "NPY_"))}
    env.update({k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")})
    env["NUMBA_CACHE_DIR"] = str(cache_dir)
    env.update(overrides)
    if preload is not None:
        env["LD_PRELOAD"] = str(preload)
    return env


class Child:
    """One child process; ``result()`` waits for it and returns its JSON answer."""

    def __init__(self, request: dict, overrides: Mapping[str, str], cache_dir: Path, preload):
        cache_dir.mkdir(parents=True, exist_ok=True)
        path = cache_dir.parent / f"{cache_dir.name}-request-{os.getpid()}-{id(self)}.json"
        path.write_text(json.dumps(request))
        self.overrides = dict(overrides)
        self.proc = subprocess.Popen(
            [sys.executable, str(HERE), str(path)],
            env=_env(overrides, cache_dir, preload),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )

    def result(self, timeout: float = 300.0) -> dict[str, Any]:
        out, err = self.proc.communicate(timeout=timeout)
        if self.proc.returncode != 0:
            raise RuntimeError(f"child under {self.overrides} failed:\n{err[-3000:]}")
        return json.loads(out.strip().splitlines()[-1])


def start_cell(planners: Sequence[str], overrides: Mapping[str, str], cache_dir: Path,
               preload: Path | None = None, settings: Mapping[str, dict] | None = None,
               asm: bool = False, record_to: Path | None = None,
               **cell: Any) -> Child:  # fmt: skip
    """Start the evaluation cell ``CELL`` (updated by ``cell``) for each planner in one child;
    ``settings`` maps a planner to its planner_settings. With ``asm`` the child also counts
    FMA instructions in every numba kernel it compiled (``fma`` in its answer; the cache dir
    must be fresh: numba cannot inspect code it loaded from its cache). With ``record_to`` it
    first saves ``record_stream(record_to)`` and, after the cell, replays it to the planners
    (``replay`` in its answer): one child less than ``start_replay`` under the same switch."""
    request = {"kind": "cell", "planners": list(planners), "cell": {**CELL, **cell},
               "settings": dict(settings or {}), "asm": asm,
               "record_to": None if record_to is None else str(record_to)}  # fmt: skip
    return Child(request, overrides, cache_dir, preload)


def run_cell(*args: Any, **kwargs: Any) -> dict[str, Any]:
    return start_cell(*args, **kwargs).result()


def start_replay(planners: Sequence[str], stream: Path, overrides: Mapping[str, str],
                 cache_dir: Path, preload: Path | None = None) -> Child:  # fmt: skip
    """Start a child feeding each planner the observations saved by ``record_stream``."""
    request = {"kind": "replay", "planners": list(planners), "stream": str(stream)}
    return Child(request, overrides, cache_dir, preload)


def record_stream(path: Path, steps: int = 40, **cell: Any) -> Path:
    """Observations of ``steps`` control periods of the cell's first trial, the robot driven by
    pure pursuit, saved to ``path`` (npz) with the env_info, in this (the host) process."""
    import numpy as np

    from crowdnav_bench.eval.protocol import make_env
    from crowdnav_bench.eval.spec import RunSpec
    from crowdnav_bench.planning import make_planner

    c = {**CELL, **cell}
    spec = RunSpec(planner="pure_pursuit", world=c["world"], peds=c["peds"], seed=c["seed"])
    driver = make_planner("pure_pursuit")
    env = make_env(spec, driver.control_period)
    start = env.world.robot_start
    options = {"start": (start.x, start.y, start.yaw), "goal": env.world.route[0]}
    obs, _ = env.reset(seed=spec.seed, options=options)
    driver.reset({**env.env_info(), "seed": 0})
    frames: dict[str, list] = {key: [] for key in obs}
    for _ in range(steps):
        for key, value in obs.items():
            frames[key].append(np.asarray(value))
        obs, *_ = env.step(driver.act(obs))
    arrays = {f"obs/{k}": np.stack(v) for k, v in frames.items()}
    np.savez(path, env_info=json.dumps(env.env_info()), **arrays)
    return path


def strip_timing(records: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    return [{k: v for k, v in r.items() if k not in TIMING_KEYS} for r in records]


# ------------------------------------------------------------------------------- BLAS shim

_SHIM_HEAD = r"""
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
/* Each interposed BLAS/LAPACK entry point adds 1 to its counter and jumps to the real function
   with the caller's registers untouched (x86-64), so it works for any signature. */
__attribute__((visibility("hidden"))) void *shim_real[NSYM];
__attribute__((visibility("hidden"))) long shim_count[NSYM];
static const char *shim_names[NSYM] = {NAMES};
long shim_total(void) { long s = 0; for (int i = 0; i < NSYM; i++) s += shim_count[i]; return s; }
const char *shim_name(int i) { return i < NSYM ? shim_names[i] : 0; }
long shim_calls(int i) { return i < NSYM ? shim_count[i] : -1; }
__attribute__((constructor)) static void shim_init(void) {
  const char *lib = getenv("BLAS_SHIM_LIBRARY");
  void *h = lib ? dlopen(lib, RTLD_NOW | RTLD_LOCAL) : 0;
  if (!h) { fprintf(stderr, "blas shim: cannot open %s\n", lib ? lib : "(unset)"); abort(); }
  for (int i = 0; i < NSYM; i++) {
    shim_real[i] = dlsym(h, shim_names[i]);  /* the library's own definition, not ours */
    if (!shim_real[i]) { fprintf(stderr, "blas shim: no %s\n", shim_names[i]); abort(); }
  }
}
"""

_SHIM_ENTRY = r"""
__attribute__((naked)) void {name}(void) {{
  __asm__ volatile("lock incq shim_count+{off}(%rip)\n\tjmp *shim_real+{off}(%rip)");
}}
"""

_CBLAS = [f"{t}{op}" for t in "sdcz" for op in ("gemm", "gemv", "syrk", "axpy")]
_CBLAS += ["sdot", "ddot", "cdotc_sub", "cdotu_sub", "zdotc_sub", "zdotu_sub"]
_LAPACK = [f"{t}{op}" for t in "sdcz" for op in ("gesv", "getrf", "potrf", "gesdd", "gelsd",
           "geqrf", "geev", "copy")]  # fmt: skip
_LAPACK += ["dsyevd", "ssyevd", "cheevd", "zheevd", "dorgqr", "zungqr"]


def numpy_blas() -> tuple[str, list[str]]:
    """Path of numpy's BLAS library and those entry points numpy calls that it exports."""
    import ctypes

    import numpy as np  # loads the library
    from threadpoolctl import threadpool_info

    libs = [i["filepath"] for i in threadpool_info() if i["user_api"] == "blas"]
    # Other packages bring BLAS libraries of their own (scipy.linalg loads scipy's OpenBLAS);
    # numpy's is the one its wheel ships beside it (numpy.libs) or, in a source build, the only
    # one loaded.
    site = Path(np.__file__).resolve().parent.parent
    own = [lib for lib in libs if Path(lib).resolve().is_relative_to(site / "numpy.libs")]
    if len(own) == 1 or len(libs) == 1:
        path = (own or libs)[0]
    else:
        raise RuntimeError(f"cannot tell numpy's BLAS library among {libs}")
    lib = ctypes.CDLL(path)
    # symbol decoration differs per build: scipy-openblas64 uses scipy_cblas_dgemm64_ and
    # scipy_dgesv_64_; a plain OpenBLAS cblas_dgemm and dgesv_
    for pre, cblas_suffix, lapack_suffix in (("scipy_", "64_", "_64_"), ("", "64_", "_64_"),
                                             ("scipy_", "", "_"), ("", "", "_")):  # fmt: skip
        if hasattr(lib, f"{pre}cblas_dgemm{cblas_suffix}"):
            names = [f"{pre}cblas_{n}{cblas_suffix}" for n in _CBLAS]
            names += [f"{pre}{n}{lapack_suffix}" for n in _LAPACK]
            return path, [n for n in names if hasattr(lib, n)]
    raise RuntimeError(f"no known cblas_dgemm symbol in {path}")


def blas_shim(tmp: Path) -> tuple[Path, dict[str, str]]:
    """Compile the counting shim with gcc; returns it and the environment it needs."""
    path, names = numpy_blas()
    source = _SHIM_HEAD.replace("NSYM", str(len(names)))
    source = source.replace("{NAMES}", "{" + ", ".join(f'"{n}"' for n in names) + "}")
    source += "".join(_SHIM_ENTRY.format(name=n, off=8 * i) for i, n in enumerate(names))
    c = tmp / "blas_shim.c"
    so = tmp / "blas_shim.so"
    c.write_text(source)
    subprocess.run(["gcc", "-O1", "-shared", "-fPIC", "-o", str(so), str(c), "-ldl"], check=True)
    return so, {"BLAS_SHIM_LIBRARY": path}


# ------------------------------------------------------------------------------- child side


class _Counter:
    """Reads the shim's counters when it is loaded (LD_PRELOAD), else counts nothing."""

    def __init__(self) -> None:
        import ctypes

        self.lib = None
        if "blas_shim" in os.environ.get("LD_PRELOAD", ""):
            self.lib = ctypes.CDLL(os.environ["LD_PRELOAD"])
            self.lib.shim_total.restype = ctypes.c_long
            self.lib.shim_calls.restype = ctypes.c_long
            self.lib.shim_name.restype = ctypes.c_char_p

    def total(self) -> int:
        return int(self.lib.shim_total()) if self.lib else 0

    def calls(self) -> dict[str, int]:
        out, i = {}, 0
        while self.lib and (name := self.lib.shim_name(i)):
            if self.lib.shim_calls(i):
                out[name.decode()] = int(self.lib.shim_calls(i))
            i += 1
        return out


def _instrument(planner, counter: _Counter, log: dict) -> None:
    """Digest every command and count BLAS calls inside the planner's reset and act only (the
    simulator's own calls between them are not the planner's decision path)."""
    digest = hashlib.sha256()
    for method in ("reset", "act"):
        inner = getattr(planner, method)

        def wrapped(arg, _inner=inner, _method=method):
            before = counter.total()
            result = _inner(arg)
            log["blas"] += counter.total() - before
            if _method == "act":
                import numpy as np

                digest.update(np.asarray(result, dtype=np.float64).tobytes())
                log["steps"] += 1
                log["digest"] = digest.hexdigest()
            return result

        setattr(planner, method, wrapped)


def _child_cell(req: dict, counter: _Counter) -> dict:
    from crowdnav_bench.eval.protocol import iter_run
    from crowdnav_bench.eval.spec import RunSpec
    from crowdnav_bench.planning import make_planner

    out = {}
    for name in req["planners"]:
        c = req["cell"]
        settings = req["settings"].get(name, {})
        spec = RunSpec(planner=name, world=c["world"], peds=c["peds"], seed=c["seed"],
                       goals=c["goals"], time_limit=c["time_limit"], step_deadline=None,
                       planner_settings=json.dumps(settings, sort_keys=True))  # fmt: skip
        planner = make_planner(name, **settings)
        log = {"blas": 0, "steps": 0, "digest": ""}
        _instrument(planner, counter, log)
        trials = [r for r in iter_run(spec, planner=planner) if r["type"] == "trial"]
        out[name] = {"trials": trials, **log}
    return out


def _child_replay(req: dict, counter: _Counter) -> dict:
    import numpy as np

    from crowdnav_bench.planning import make_planner

    data = np.load(req["stream"])
    env_info = json.loads(str(data["env_info"]))
    keys = [k for k in data.files if k.startswith("obs/")]
    steps = len(data[keys[0]])
    out = {}
    for name in req["planners"]:
        planner = make_planner(name)
        log = {"blas": 0, "steps": 0, "digest": ""}
        _instrument(planner, counter, log)
        planner.reset({**env_info, "seed": 0})
        commands = []
        for t in range(steps):
            obs = {k[4:]: data[k][t] for k in keys}
            commands.append(np.asarray(planner.act(obs), dtype=np.float64).tolist())
        out[name] = {"commands": commands, **log}
    return out


def _child(request_path: str) -> None:
    req = json.loads(Path(request_path).read_text())
    counter = _Counter()
    if req.get("record_to"):
        record_stream(Path(req["record_to"]))
    out = {"cell": _child_cell, "replay": _child_replay}[req["kind"]](req, counter)
    answer: dict[str, Any] = {"planners": out}
    if req.get("record_to"):
        answer["replay"] = _child_replay({**req, "stream": req["record_to"]}, counter)
    if counter.lib is not None:
        # The check must be able to fail: a deliberate float64 product and solve must be seen.
        import numpy as np

        a = np.arange(2500.0).reshape(50, 50) / 2500.0
        before = counter.total()
        product = a @ a.T
        seen_matmul = counter.total() - before
        x = np.linalg.solve(product + 50.0 * np.eye(50), np.ones(50))
        seen_solve = counter.total() - before - seen_matmul
        ok = bool(np.allclose((product + 50.0 * np.eye(50)) @ x, 1.0))  # forwarded correctly
        answer["probe"] = {"matmul": seen_matmul, "solve": seen_solve, "correct": ok}
        answer["calls"] = counter.calls()
    if req.get("asm"):
        answer["fma"] = fma_counts()
    print(json.dumps(answer))


FMA = re.compile(r"\bvf(n)?m(add|sub)\w*")  # vfmadd231sd, vfnmsub132pd, vfmaddsub...


def fma_counts() -> dict[str, int]:
    """FMA instructions per compiled numba kernel of crowdnav_bench's loaded modules (numba
    contracts a * b + c into one only under fastmath's 'contract' flag)."""
    from numba.core.dispatcher import Dispatcher

    out = {}
    for name, module in list(sys.modules.items()):
        if not name.startswith("crowdnav_bench"):
            continue
        for attr, obj in vars(module).items():
            if isinstance(obj, Dispatcher) and obj.signatures:
                text = "".join(obj.inspect_asm().values())
                out[f"{name}.{attr}"] = len(FMA.findall(text))
    return out


if __name__ == "__main__":
    _child(sys.argv[1])
