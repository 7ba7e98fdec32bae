"""The platform fingerprint stored with every sweep: what could make numbers differ by machine.

The benchmark's arithmetic is written so that results do not depend on the CPU's vector kernels
(docs/reproducibility.md), but a results file should still say where it
was measured: the CPU and its instruction sets, numpy's BLAS and the core type it picked, the
versions of numpy, torch and numba and the kernels torch and numba target. ``--resume`` compares
it, so a sweep is never finished on another platform without being asked to.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import importlib.util
import json
import os
import platform
import subprocess
import sys
from pathlib import Path
from typing import Any

# Instruction sets that decide which vector kernels BLAS, torch and numba may pick.
ISA_FLAGS = ("sse4_2", "avx", "fma", "avx2", "avx512f", "avx512_bf16", "avx512_fp16", "amx_tile")
KERNEL_ENV = ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "ATEN_CPU_CAPABILITY", "NUMBA_CPU_NAME",
              "NUMBA_CPU_FEATURES", "MKL_CBWR", "ONEDNN_MAX_CPU_ISA")  # fmt: skip


def fingerprint() -> dict[str, Any]:
    """A JSON-ready description of this machine's numerics. Imports nothing heavy: torch's
    capability is read only if torch is already loaded."""
    model, flags = _cpu()
    return {
        "machine": platform.machine(),
        "cpu": model,
        "isa": [f for f in ISA_FLAGS if f in flags],
        "blas": _blas(),
        "versions": {d: _version(d) for d in ("numpy", "numba", "llvmlite", "torch")},
        "numba_target": _numba_target(),
        "torch_capability": _torch_capability(),
        "env": {k: os.environ[k] for k in KERNEL_ENV if k in os.environ},
    }


def fingerprint_id(fp: dict[str, Any]) -> str:
    """A short stable name for a fingerprint."""
    text = json.dumps(fp, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def differences(stored: dict[str, Any], current: dict[str, Any]) -> list[str]:
    """The top-level fields in which two fingerprints differ, as 'field: stored -> current'."""
    keys = sorted(set(stored) | set(current))
    return [
        f"{k}: {stored.get(k)!r} -> {current.get(k)!r}"
        for k in keys
        if stored.get(k) != current.get(k)
    ]


def _cpu() -> tuple[str, set[str]]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return platform.processor() or "unknown", set()
    model, flags = "unknown", set()
    for line in text.splitlines():
        key, _, value = line.partition(":")
        key = key.strip()
        if key == "model name" and model == "unknown":
            model = value.strip()
        elif key in ("flags", "Features") and not flags:
            flags = set(value.split())
    return model, flags


def _blas() -> list[dict[str, Any]]:
    """numpy's own BLAS (scipy's, when loaded, is left out: what is loaded must not change the
    fingerprint), with the core type OpenBLAS picked for this CPU."""
    import numpy
    from threadpoolctl import threadpool_info

    home = str(Path(numpy.__file__).resolve().parent.parent)
    keep = ("internal_api", "version", "architecture", "threading_layer")
    return [
        {k: info.get(k) for k in keep} | {"library": Path(info["filepath"]).name}
        for info in threadpool_info()
        if info.get("user_api") == "blas"
        and str(Path(info["filepath"]).resolve()).startswith(home)
        and "numpy" in Path(info["filepath"]).parent.name
    ]


def _version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def _numba_target() -> str | None:
    if os.environ.get("NUMBA_CPU_NAME"):
        return os.environ["NUMBA_CPU_NAME"]
    try:
        import llvmlite.binding as llvm

        return llvm.get_host_cpu_name()
    except Exception:  # noqa: BLE001 - a fingerprint never fails a run
        return None


@functools.lru_cache(maxsize=1)
def _torch_capability() -> str | None:
    """ATen's kernel level (default / avx2 / avx512 ...). The evaluator keeps torch out of its
    own process, so where torch is not loaded yet it is asked in a child process (once)."""
    torch = sys.modules.get("torch")
    if torch is not None:
        return str(torch.backends.cpu.get_cpu_capability())
    if importlib.util.find_spec("torch") is None:
        return None
    code = "import torch; print(torch.backends.cpu.get_cpu_capability())"
    try:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             timeout=120, env=os.environ.copy())  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None
