"""Write or check the MANIFEST.json of a committed data set (every file's size and SHA-256).

    python scripts/data_manifest.py check data/crowdsurfer_oracle   # exit 1 on any mismatch
    python scripts/data_manifest.py write data/crowdsurfer_oracle   # refresh its "files" list

A data set that takes too long to regenerate for a script to rebuild it on demand stays in the
repository (docs/architecture.md, "Layout") with a ``MANIFEST.json`` beside its files: what it
is, the command and commit that made it, how long that took, and under ``"files"`` each file
(``path`` relative to the folder, ``size`` in bytes, ``sha256``). ``write`` keeps every other
field of an existing manifest (write those by hand) and lists every file of the folder but the
manifest itself; ``check`` reports files missing, unlisted, or of another size or hash.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

NAME = "MANIFEST.json"
_CHUNK = 1 << 20


def sha256_of(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        while chunk := f.read(_CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


def data_files(folder: Path) -> list[Path]:
    """Every file under ``folder`` but the manifest, sorted by relative path."""
    files = (p for p in folder.rglob("*") if p.is_file())
    return sorted(p for p in files if p.relative_to(folder) != Path(NAME))


def file_entries(folder: Path) -> list[dict]:
    return [
        {"path": p.relative_to(folder).as_posix(), "size": p.stat().st_size, "sha256": sha256_of(p)}
        for p in data_files(folder)
    ]


def write(folder: Path) -> Path:
    path = folder / NAME
    manifest = json.loads(path.read_text()) if path.exists() else {}
    manifest["files"] = file_entries(folder)
    path.write_text(json.dumps(manifest, indent=2) + "\n")
    return path


def problems(folder: Path) -> list[str]:
    """What disagrees between ``folder`` and its manifest (empty: it matches)."""
    path = folder / NAME
    if not path.is_file():
        return [f"{path}: no manifest"]
    listed = {e["path"]: e for e in json.loads(path.read_text()).get("files", [])}
    found = {p.relative_to(folder).as_posix(): p for p in data_files(folder)}
    out = [f"{folder / name}: listed in {NAME}, missing" for name in sorted(listed.keys() - found)]
    out += [f"{folder / name}: not listed in {NAME}" for name in sorted(found.keys() - listed)]
    for name in sorted(listed.keys() & found.keys()):
        entry, file = listed[name], found[name]
        if file.stat().st_size != entry["size"]:
            out.append(f"{file}: {file.stat().st_size} bytes, {NAME} says {entry['size']}")
        elif sha256_of(file) != entry["sha256"]:
            out.append(f"{file}: SHA-256 differs from {NAME}'s")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", choices=("check", "write"))
    parser.add_argument("folders", nargs="+", type=Path)
    args = parser.parse_args(argv)
    failed = False
    for folder in args.folders:
        if args.action == "write":
            print(f"wrote {write(folder)}")
            continue
        found = problems(folder)
        failed |= bool(found)
        print("\n".join(found) if found else f"{folder}: matches its {NAME}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
