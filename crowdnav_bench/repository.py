"""Where the package runs from: a source checkout of the repository, or an installed copy.

The repository keeps ``planners/``, ``baselines/`` and ``worlds/`` beside ``crowdnav_bench/``;
setup.py maps them to ``crowdnav_bench.planners``, ``.baselines`` and ``.worlds``. The README's
set-up installs the checkout editable (``pip install -e .``), so the package imported is the
checkout's own folders wherever Python runs, the repository root included. A non-editable
install has its own copy in site-packages; Python started in the repository root then imports
the checkout's ``crowdnav_bench/`` folder instead, without the mapped folders, and
`missing_module` says so rather than blaming an uninstalled package.

`repo_path` gives the default locations of repository data (expert shards, training output)
that scripts and training modules read and write, so they do not depend on the directory a
command is started from.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

PACKAGE = "crowdnav_bench"
PACKAGE_DIR = Path(__file__).resolve().parent
# subpackage -> the repository folder setup.py maps it from
MAPPED: dict[str, str] = {
    f"{PACKAGE}.planners": "planners",
    f"{PACKAGE}.baselines": "baselines",
    f"{PACKAGE}.worlds": "worlds",
}


def checkout_root() -> Path | None:
    """The repository checkout this package is imported from, or None for an installed copy."""
    root = PACKAGE_DIR.parent
    markers = [root / "setup.py", root / "pyproject.toml", *(root / f for f in MAPPED.values())]
    return root if all(p.exists() for p in markers) else None


def repo_path(*parts: str) -> Path:
    """``parts`` inside the repository: absolute under the checkout the package runs from; for
    an installed copy (which has no repository) relative, so under the current directory."""
    root = checkout_root()
    return root.joinpath(*parts) if root is not None else Path(*parts)


def _findable(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def missing_module(module: str) -> str:
    """Why ``module`` (``crowdnav_bench.something``) cannot be found, in one line."""
    parent = next((m for m in MAPPED if module == m or module.startswith(m + ".")), None)
    root = checkout_root()
    if parent is not None and root is not None and not _findable(parent):
        return (
            f"{PACKAGE} came from the source folder {PACKAGE_DIR}, which has no "
            f"{parent.rsplit('.', 1)[1]}/ (setup.py maps the checkout's {MAPPED[parent]}/ into "
            f"the package only when installed, and from the repository root Python finds this "
            f"folder before a non-editable install): pip install -e {root}"
        )
    return f"no module {module!r} in {PACKAGE} at {PACKAGE_DIR}"
