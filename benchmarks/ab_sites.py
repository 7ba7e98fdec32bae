"""Old-against-new runs: a code version installed into a folder of its own, benchmark children
run against either, old and new alternating.

Shared by bench_planner_ab.py, bench_env.py, check_identity.py and bench_throughput.py. An older
revision is exported with ``git archive`` (the repository's worktree list is left alone) and
installed, no dependencies, under the system temp dir once; this working tree is installed
afresh each call (the venv's copy may be older). A child gets the folder as its PYTHONPATH and
runs from the temp dir, so the checkout's own ``crowdnav_bench/`` cannot shadow it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def install_old(rev: str) -> Path:
    """``rev`` installed (no dependencies) into a folder of its own; reused when present."""
    base = Path(tempfile.gettempdir()) / f"crowdnav_ab_{rev}"
    site = base / "site"
    if (site / "crowdnav_bench").exists():
        return site
    src = base / "src"
    if not (src / "pyproject.toml").exists():
        src.mkdir(parents=True, exist_ok=True)
        archive = subprocess.run(["git", "-C", str(REPO), "archive", "--format=tar", rev],
                                 check=True, capture_output=True).stdout  # fmt: skip
        subprocess.run(["tar", "-x", "-C", str(src)], input=archive, check=True)
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target",
                    str(site), str(src)], check=True)  # fmt: skip
    return site


def install_tree(name: str = "crowdnav_ab_worktree") -> Path:
    """This working tree (uncommitted changes included) installed, no dependencies, into a
    folder of its own under the temp dir, afresh each call: the venv's copy may be older."""
    site = Path(tempfile.gettempdir()) / name
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--upgrade",
                    "--target", str(site), str(REPO)], check=True, capture_output=True)  # fmt: skip
    return site


def run_child(script: str | Path, argv: list[str], site: Path | None) -> dict:
    """``python script *argv`` with ``site`` first on its path; its last stdout line as JSON.

    A failing child's stderr tail is printed before the error is raised."""
    env = dict(os.environ)
    if site is not None:
        env["PYTHONPATH"] = str(site)
    command = [sys.executable, str(script), *argv]
    out = subprocess.run(command, env=env, capture_output=True, text=True,
                         cwd=tempfile.gettempdir())  # fmt: skip
    if out.returncode:
        sys.stderr.write(out.stderr[-4000:])
        raise subprocess.CalledProcessError(out.returncode, command, out.stdout, out.stderr)
    return json.loads(out.stdout.strip().splitlines()[-1])


def alternate(rounds: int) -> Iterator[tuple[int, str]]:
    """(round, "old" | "new"): old first in even rounds, new first in odd ones."""
    for r in range(rounds):
        for which in ("old", "new") if r % 2 == 0 else ("new", "old"):
            yield r, which
