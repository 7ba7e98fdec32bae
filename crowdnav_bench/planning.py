"""The planner interface, the planner registry and planner discovery (docs/architecture.md,
"Layers": planners plug in, the library never imports them).

Every planner the evaluator runs satisfies `Planner`: it declares its name and control period,
is reset at the start of every trial with the env's static metadata (`CrowdNavEnv.env_info()`
plus a per-trial ``seed``), turns one observation into one (v, omega) command, and may expose
debug data (sampled trajectories and the like) for the recorder in ``debug``.

Planners are made by name through a registry of factories. A factory is any callable taking
keyword settings and returning a planner. Planner modules register themselves on import::

    from crowdnav_bench.planning import register_planner

    @register_planner("my_planner")
    def make_planner(**settings) -> MyPlanner: ...

`discover()` imports every subpackage of ``crowdnav_bench.planners`` and
``crowdnav_bench.baselines`` (so self-registration runs) and loads the entry points of the group
``crowdnav_bench.planners``, which is how third-party packages plug in the same way::

    [project.entry-points."crowdnav_bench.planners"]
    my_planner = "my_package.module:make_planner"

A planner that needs packages beyond the core ones names their top-level modules with
``requires=`` (``@register_planner("drl_vo", requires=("torch", "stable_baselines3"))``). They
are looked for, not imported: `unavailable` says why a planner cannot run (``needs
stable-baselines3: pip install stable-baselines3``) and `make_planner` refuses it with
`PlannerUnavailableError` before calling its factory; an ImportError the factory raises anyway
is turned into the same one-line refusal.

This module imports no planner code at import time, so ``import crowdnav_bench`` stays light.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import pkgutil
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from crowdnav_bench.deps import describe_import_error, missing, needs

ENTRY_POINT_GROUP = "crowdnav_bench.planners"
PLANNER_PACKAGES = ("crowdnav_bench.planners", "crowdnav_bench.baselines")

Action = tuple[float, float] | np.ndarray


@runtime_checkable
class Planner(Protocol):
    """What the evaluator needs of a planner."""

    name: str
    control_period: float  # seconds per command; the env runs at this period
    debug: dict[str, Any]  # optional debug layers of the last `act` (may stay empty)

    def reset(self, env_info: Mapping[str, Any]) -> None:
        """New trial. ``env_info`` is `CrowdNavEnv.env_info()` plus ``seed`` (int) for the
        planner's own randomness, so runs repeat bit for bit."""

    def act(self, obs: Mapping[str, np.ndarray]) -> Action:
        """The command (v m/s, omega rad/s) for one observation of the env."""


PlannerFactory = Callable[..., Planner]


class PlannerRegistryError(ValueError):
    """A planner name is taken by a different factory, or a name is unknown."""


class PlannerUnavailableError(PlannerRegistryError):
    """A registered planner cannot run here: a package it needs is missing (one-line message)."""


@dataclass(frozen=True)
class PlannerEntry:
    name: str
    factory: PlannerFactory
    origin: str  # "module:qualname" of the factory, shown in listings and errors
    requires: tuple[str, ...] = ()  # top-level modules the factory imports (torch, ...)


_REGISTRY: dict[str, PlannerEntry] = {}
_DISCOVERY_ERRORS: dict[str, str] = {}
_discovered = False


def _origin(factory: Callable) -> str:
    module = getattr(factory, "__module__", "?")
    return f"{module}:{getattr(factory, '__qualname__', repr(factory))}"


def register_planner(
    name: str, factory: PlannerFactory | None = None, *, requires: tuple[str, ...] = ()
):
    """Register ``factory`` under ``name``; usable as a decorator (``@register_planner(name)``).

    ``requires`` names the top-level modules beyond the core dependencies that the factory
    imports (``("torch",)``); a planner whose module is missing is listed as unavailable.

    A name may not hold ``@``: ``NAME@TAG`` names a variant of NAME in a sweep.
    Registering a second, different factory under a taken name raises `PlannerRegistryError`.
    Registering the same factory again (a module imported once by discovery and once by an
    entry point) is a no-op, judged by its ``module:qualname`` so a re-imported module counts
    as the same planner.
    """
    if not isinstance(name, str) or not name or name != name.strip():
        raise PlannerRegistryError(f"planner name must be a non-empty string, got {name!r}")
    if "@" in name:  # NAME@TAG names a variant of NAME in a sweep (crowdnav-eval --planner)
        raise PlannerRegistryError(f"planner name {name!r} may not hold '@' (it marks a variant)")

    def add(f: PlannerFactory) -> PlannerFactory:
        if not callable(f):
            raise PlannerRegistryError(f"planner {name!r}: factory {f!r} is not callable")
        origin = _origin(f)
        known = _REGISTRY.get(name)
        if known is not None and known.origin != origin:
            raise PlannerRegistryError(
                f"planner name {name!r} is already registered by {known.origin}; refusing {origin}"
            )
        _REGISTRY[name] = PlannerEntry(name, f, origin, tuple(requires))
        return f

    return add if factory is None else add(factory)


def unregister_planner(name: str) -> None:
    """Remove a registration (tests and interactive use)."""
    _REGISTRY.pop(name, None)


def discover(force: bool = False) -> dict[str, str]:
    """Import the project's planner packages and load entry points, once per process.

    Returns {package or entry point: error} for those that failed to load (a planner whose
    optional dependency is missing must not hide the others); `make_planner` quotes them when
    a name is not found.
    """
    global _discovered
    if _discovered and not force:
        return dict(_DISCOVERY_ERRORS)
    for package_name in PLANNER_PACKAGES:
        try:
            package = importlib.import_module(package_name)
        except Exception as exc:  # noqa: BLE001 - reported, never fatal
            _DISCOVERY_ERRORS[package_name] = _describe(exc)
            continue
        for info in pkgutil.iter_modules(package.__path__, package_name + "."):
            if info.name.rsplit(".", 1)[-1].startswith("_"):
                continue
            try:
                importlib.import_module(info.name)
            except Exception as exc:  # noqa: BLE001
                _DISCOVERY_ERRORS[info.name] = _describe(exc)
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        try:
            register_planner(ep.name, ep.load())
        except Exception as exc:  # noqa: BLE001
            _DISCOVERY_ERRORS[f"entry point {ep.name} = {ep.value}"] = _describe(exc)
    _discovered = True
    return dict(_DISCOVERY_ERRORS)


def _describe(exc: BaseException) -> str:
    if isinstance(exc, ImportError):
        return describe_import_error(exc)
    return f"{type(exc).__name__}: {exc}".splitlines()[0]


def available_planners() -> list[str]:
    """Names of all registered planners (after discovery), sorted."""
    discover()
    return sorted(_REGISTRY)


def planner_entry(name: str) -> PlannerEntry:
    discover()
    if name not in _REGISTRY:
        known = ", ".join(sorted(_REGISTRY)) or "none"
        broken = "; ".join(f"{k} ({v})" for k, v in sorted(_DISCOVERY_ERRORS.items()))
        hint = f"; failed to load: {broken}" if broken else ""
        raise PlannerRegistryError(f"unknown planner {name!r}; available: {known}{hint}")
    return _REGISTRY[name]


def unavailable(name: str) -> str | None:
    """Why the registered planner ``name`` cannot run here (``needs torch: pip install torch``),
    or None; judged by its ``requires`` without importing anything."""
    module = missing(planner_entry(name).requires)
    return None if module is None else needs(module)


def check_available(name: str) -> None:
    """`PlannerUnavailableError` (or `PlannerRegistryError` for an unknown name) unless the
    planner can be made here."""
    why = unavailable(name)
    if why is not None:
        raise PlannerUnavailableError(f"planner {name!r} is unavailable: {why}")


def make_planner(name: str, **settings: Any) -> Planner:
    """A fresh planner by registered name, with keyword settings passed to its factory."""
    check_available(name)
    try:
        planner = planner_entry(name).factory(**settings)
    except ImportError as exc:  # a dependency missing or broken although not declared
        raise PlannerUnavailableError(
            f"planner {name!r} is unavailable: {describe_import_error(exc)}"
        ) from exc
    lacking = [a for a in ("name", "control_period", "reset", "act") if not hasattr(planner, a)]
    if lacking:
        raise PlannerRegistryError(f"planner {name!r} lacks {', '.join(lacking)}")
    if not hasattr(planner, "debug"):
        planner.debug = {}
    return planner
