"""Recorded checksums of loaded artefacts (trained weight files, training checkpoints).

Every weight file and training checkpoint has a sidecar ``<name>.sha256`` holding its SHA-256
(``sha256sum`` format), written by the code that saves it. Loaders call `verify_artifact` (or
`load_weight_file`, which also does the ``torch.load``) first: a file that was truncated,
corrupted or swapped since it was written is refused with a message naming the file, instead
of loading silently or failing deep in torch.

Record the checksum of a weight file copied in by hand with
``python -m crowdnav_bench.artifacts PATH [PATH ...]``.
"""

from __future__ import annotations

import argparse
import hashlib
import os
from pathlib import Path
from typing import Any

_CHUNK = 1 << 20


def sha256_of(path: str | os.PathLike) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(_CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


def weight_record(path: str | os.PathLike) -> dict[str, str]:
    """{file: SHA-256} of a weight file a planner loaded, for run records; the file is named
    relative to the checkout when it lies inside it, so records compare across machines."""
    from crowdnav_bench.repository import checkout_root

    path = Path(path).resolve()
    root = checkout_root()
    shown = path.relative_to(root) if root is not None and path.is_relative_to(root) else path
    return {str(shown): sha256_of(path)}


def checksum_path(path: str | os.PathLike) -> Path:
    path = Path(path)
    return path.with_name(path.name + ".sha256")


def record_checksum(path: str | os.PathLike) -> Path:
    """Write the sidecar of ``path`` (atomically) and return its path."""
    side = checksum_path(path)
    tmp = side.with_name(side.name + ".tmp")
    tmp.write_text(f"{sha256_of(path)}  {Path(path).name}\n")
    os.replace(tmp, side)
    return side


def checksum_problem(path: str | os.PathLike) -> str | None:
    """Why ``path`` fails its recorded checksum, or None if it matches."""
    side = checksum_path(path)
    if not side.is_file():
        return (
            f"it has no recorded checksum ({side.name} is missing; record one with "
            f"`python -m crowdnav_bench.artifacts {path}` if you trust the file)"
        )
    fields = side.read_text(errors="replace").split()
    expected = fields[0].lower() if fields else ""
    actual = sha256_of(path)
    if expected != actual:
        return (
            f"it does not match its recorded checksum ({side.name} says {expected[:16] or '?'}..., "
            f"the file hashes to {actual[:16]}...): truncated, corrupted or replaced (if you "
            f"trust it as it is, record it again with `python -m crowdnav_bench.artifacts {path}`)"
        )
    return None


def verify_artifact(
    path: Path, what: str, error: type[Exception], advice: str, kind: str = "weight file"
) -> None:
    """Raise ``error`` unless ``path`` exists and matches its recorded checksum.

    The message names ``what`` ("DRL-VO", ...), ``kind``, the file and the problem, followed by
    ``advice`` (how to regenerate the file).
    """
    if not path.is_file():
        raise error(f"{what} {kind} {path} not found; {advice}")
    problem = checksum_problem(path)
    if problem:
        raise error(f"{what} {kind} {path}: {problem}; {advice}")


def load_weight_file(
    path: Path, what: str, error: type[Exception], advice: str, kind: str = "weight file"
) -> Any:
    """The payload of a weight file, loaded the safe way: it must exist and match its recorded
    checksum (`verify_artifact`), then ``torch.load(..., weights_only=True)`` (tensors and
    basic types only). Every failure raises ``error`` as `verify_artifact` describes.
    """
    import torch

    verify_artifact(path, what, error, advice, kind)
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any unreadable file gets the same advice
        first = str(exc).splitlines()[0] if str(exc) else ""
        raise error(
            f"{what} {kind} {path} is corrupt or holds more than tensors and basic types "
            f"({type(exc).__name__}: {first}); {advice}"
        ) from exc


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description="record the SHA-256 sidecar of weight files and training checkpoints"
    )
    parser.add_argument("paths", nargs="+")
    for path in parser.parse_args(argv).paths:
        if not Path(path).is_file():
            raise SystemExit(f"{path}: no such file")
        print(f"wrote {record_checksum(path)}")


if __name__ == "__main__":
    main()
