"""`crowdnav-eval`'s checks: every option value against what exists (worlds, planners and
their settings, simulator settings, latencies), before anything runs or is written."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from crowdnav_bench.envs.versions import env_version
from crowdnav_bench.eval.spec import planner_label_problem, split_planner

MAX_PEDS = 400  # far above the paper's 55; more cannot be spawned apart in any built-in world
MAX_SEEDS = 10_000


class UsageError(Exception):
    """Bad input; the CLI prints the message on one line and exits with status 2."""


def sim_overrides(options: dict[str, Any]) -> dict[str, Any]:
    """``{"crowd.radius": 0.25}`` -> ``{"crowd": {"radius": 0.25}}``, checked against SimConfig;
    a key that names no setting is a UsageError naming it."""
    from crowdnav_bench.sim.config import SimConfig, replace_nested

    nested: dict[str, Any] = {}
    for key, value in options.items():
        *parents, leaf = key.split(".")
        node = nested
        for part in parents:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise UsageError(f"--sim-option {key}: {part!r} is a value, not a group")
        node[leaf] = value
        try:  # one key at a time, so that the message names the key at fault
            replace_nested(SimConfig(), **_nest(parents, leaf, value))
        except (TypeError, ValueError) as exc:
            raise UsageError(f"--sim-option {key}={value!r}: {str(exc).splitlines()[0]}") from exc
    try:
        replace_nested(SimConfig(), **nested).substeps  # noqa: B018 - checks the combination
    except (TypeError, ValueError) as exc:
        raise UsageError(f"--sim-option: {str(exc).splitlines()[0]}") from exc
    return nested


def _nest(parents: list[str], leaf: str, value: Any) -> dict[str, Any]:
    node: dict[str, Any] = {leaf: value}
    for part in reversed(parents):
        node = {part: node}
    return node


def planner_settings(options: dict[str, Any], planner: str) -> dict[str, Any]:
    """One planner's settings from ``--planner-option``: ``KEY=VALUE`` for every planner,
    ``PLANNER.KEY=VALUE`` for that one (it wins over a bare KEY). A variant ``NAME@TAG`` is a
    PLANNER of its own: ``NAME@TAG.KEY`` sets it, ``NAME.KEY`` does not."""
    bare = {k: v for k, v in options["planner_option"].items() if "." not in k}
    prefix = f"{planner}."
    own = {
        k[len(prefix) :]: v for k, v in options["planner_option"].items() if k.startswith(prefix)
    }
    return {**bare, **own}


def validate(options: dict[str, Any], workers: int) -> dict[str, Any]:
    """Resolve 'all' and check every value against what exists; UsageError on the first problem."""
    from crowdnav_bench.world.loader import BUILTIN_WORLDS, SUITE_SCENARIOS

    options = dict(options)
    for name in ("planner", "world", "peds"):
        if not options[name]:
            raise UsageError(f"--{name} is empty")
    if "all" in options["world"]:
        options["world"] = list(BUILTIN_WORLDS)
    if "suite" in options["world"]:
        options["world"] = list(SUITE_SCENARIOS)
    for name in ("planner", "world", "peds"):
        seen = set()
        for value in options[name]:
            if value in seen:  # the same runs twice: one record each would be stored twice
                raise UsageError(f"--{name} gives {value!r} twice")
            seen.add(value)
    for label in options["planner"]:
        problem = planner_label_problem(label)
        if problem is not None:
            raise UsageError(f"--planner {problem}")
    for n in options["peds"]:
        if not 0 <= n <= MAX_PEDS:
            raise UsageError(f"--peds {n} is out of range 0..{MAX_PEDS}")
    if not 1 <= options["seeds"] <= MAX_SEEDS:
        raise UsageError(f"--seeds {options['seeds']} is out of range 1..{MAX_SEEDS}")
    if options["first_seed"] < 0:
        raise UsageError(f"--first-seed must be >= 0, got {options['first_seed']}")
    if options["time_limit"] is not None and not 0 < options["time_limit"] < 1e6:
        raise UsageError(f"--time-limit must be positive seconds, got {options['time_limit']}")
    if not 0 <= options["step_deadline"] < 1e6:
        raise UsageError(
            f"--step-deadline must be seconds >= 0 (0: no limit), got {options['step_deadline']}"
        )
    if not 1 <= workers <= 1024:
        raise UsageError(f"--workers {workers} is out of range 1..1024")
    sim_overrides(options["sim_option"])
    options["latency"] = _latency_text(options["latency"])
    try:
        env_version(options["env_version"])
    except ValueError as exc:
        raise UsageError(f"--env-version: {exc}") from exc
    for key in options["planner_option"]:
        name, dot, _ = key.partition(".")
        if dot and name not in options["planner"]:
            raise UsageError(f"--planner-option {key}: {name!r} is not one of the --planner "
                             f"planners ({', '.join(options['planner'])})")  # fmt: skip
    for planner in options["planner"]:
        _check_planner(planner, planner_settings(options, planner))
    for world in options["world"]:
        check_world(world, options)
    return options


def check_world(name: str, options: dict[str, Any]) -> None:
    from crowdnav_bench.envs.crowd_nav_env import resolve_world
    from crowdnav_bench.eval.protocol import MAX_TRIALS
    from crowdnav_bench.world.loader import BUILTIN_WORLDS, SUITE_SCENARIOS

    is_path = os.sep in name or name.lower().endswith((".yaml", ".yml", ".xml"))
    if not is_path and name.lower() not in BUILTIN_WORLDS + SUITE_SCENARIOS:
        raise UsageError(f"unknown world {name!r}; built-in: {', '.join(BUILTIN_WORLDS)}, or all; "
                         f"interaction suite: {', '.join(SUITE_SCENARIOS)}, or suite")  # fmt: skip
    if is_path and not Path(name).is_file():
        raise UsageError(f"world file {name!r} does not exist")
    try:
        world = resolve_world(name)
    except (OSError, ValueError) as exc:
        raise UsageError(f"cannot load world {name!r}: {str(exc).splitlines()[0]}") from exc
    scenario = world.interaction
    if scenario is not None:  # its own protocol: --goals counts trials, each its one goal
        if not 1 <= options["goals"] <= MAX_TRIALS:
            raise UsageError(f"--goals {options['goals']}: scenario {name!r} runs 1..{MAX_TRIALS} "
                             "trials")  # fmt: skip
        densities = ", ".join(map(str, scenario.peds))
        for n in options["peds"]:
            if n > scenario.peds[-1]:
                raise UsageError(f"--peds {n}: scenario {name!r} is made for at most "
                                 f"{scenario.peds[-1]} pedestrians (its densities: "
                                 f"{densities})")  # fmt: skip
    elif not 1 <= options["goals"] <= len(world.route):
        raise UsageError(f"--goals {options['goals']}: world {name!r} has {len(world.route)} goals")
    for n in options["peds"]:
        try:
            world.group_sizes(n)
        except ValueError as exc:
            raise UsageError(f"--peds {n}: {exc}") from exc


def _check_planner(name: str, settings: dict[str, Any]) -> None:
    from crowdnav_bench.planning import PlannerRegistryError, make_planner

    try:
        make_planner(split_planner(name)[0], **settings)
    except PlannerRegistryError as exc:
        raise UsageError(str(exc)) from exc
    except (TypeError, ValueError) as exc:
        raise UsageError(
            f"planner {name!r} rejects its settings: {str(exc).splitlines()[0]}"
        ) from exc


def check_available_planners(names: list[str]) -> None:
    from crowdnav_bench.planning import PlannerRegistryError, check_available

    for name in names:
        try:
            check_available(split_planner(name)[0])
        except PlannerRegistryError as exc:
            raise UsageError(str(exc)) from exc


def _latency_text(value: Any) -> str:
    """The canonical text of a ``--latency`` setting; a UsageError naming a bad one."""
    from crowdnav_bench.envs.latency import parse_latency

    try:
        return parse_latency(value).text
    except ValueError as exc:
        raise UsageError(f"--latency: {exc}") from exc
