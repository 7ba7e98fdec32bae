"""Which packages the heavy parts need, and one-line refusals when one is missing.

A plain ``pip install crowdnav-bench`` brings all of them (pyproject.toml's dependencies), but a
venv can still lack one (``--no-deps``, an uninstall, a broken wheel). The CLIs check with
`missing` before they start, which finds a module without importing it, so ``import
crowdnav_bench``, discovery and ``--list-planners`` stay free of torch.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Iterable

# top-level module -> (distribution on PyPI, what to pip install)
PACKAGES: dict[str, tuple[str, str]] = {
    "torch": ("torch", "torch"),
    "stable_baselines3": ("stable-baselines3", "stable-baselines3"),
    "rerun": ("rerun-sdk", "'rerun-sdk==0.41.*'"),
    "rerun_cli": ("rerun-sdk", "'rerun-sdk==0.41.*'"),
}


def importable(module: str) -> bool:
    """Whether ``module`` can be found, without importing it (its parents are imported)."""
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # a parent missing, or a finder refusing the name
        return False


def missing(modules: Iterable[str]) -> str | None:
    """The first of ``modules`` that cannot be found, or None."""
    return next((m for m in modules if not importable(m)), None)


def needs(module: str) -> str:
    """``needs stable-baselines3: pip install stable-baselines3`` for a missing module.

    A missing part of this package itself (``crowdnav_bench.baselines`` when Python imported
    the checkout's source folder instead of the install) is not a package to pip install:
    `repository.missing_module` says what happened. A missing submodule of a third-party
    package that is installed names the submodule, not the package."""
    top = module.split(".", 1)[0]
    if top == "crowdnav_bench":
        from crowdnav_bench.repository import missing_module

        return missing_module(module)
    if top not in PACKAGES:
        if module != top and importable(top):
            return f"needs the Python module {module!r}, which the installed {top} lacks"
        return f"needs the Python module {top!r}, which is not installed"
    dist, install = PACKAGES[top]
    return f"needs {dist}: pip install {install}"


def describe_import_error(exc: ImportError) -> str:
    """One line for an ImportError raised while loading something: the package it needs when
    a module was not found, else the error's first line."""
    if isinstance(exc, ModuleNotFoundError) and exc.name:
        return needs(exc.name)
    return f"{type(exc).__name__}: {exc}".splitlines()[0]
