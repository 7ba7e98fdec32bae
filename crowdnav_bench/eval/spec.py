"""What one evaluation run is: a planner on a world, crowd size, mode and seed."""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

from crowdnav_bench.envs.versions import STANDARD_VERSION, UNRECORDED_VERSION, env_version

DEFAULT_GOALS = 20
DEFAULT_GOAL_TOLERANCE = 0.5  # m, the paper's success radius
# s of wall time one planner call (reset or act) may take before it fails its trial: far above
# any planner's real cost (milliseconds), so only a hung planner meets it, and long enough for
# a first call that loads weights or compiles code.
DEFAULT_STEP_DEADLINE = 10.0
# A run's planner is a registered name, or a variant of one: ``NAME@TAG`` (``priest@2it``) makes
# the planner NAME with the variant's own settings and is a run, a results row, of its own.
VARIANT_SEP = "@"
VARIANT_TAG = re.compile(r"[A-Za-z0-9_-]{1,40}")


def split_planner(label: str) -> tuple[str, str | None]:
    """``"priest@2it"`` -> ``("priest", "2it")``; a plain name -> ``(name, None)``."""
    base, sep, tag = label.partition(VARIANT_SEP)
    return (base, tag) if sep else (label, None)


def planner_label_problem(label: str) -> str | None:
    """Why ``label`` is no planner name or ``NAME@TAG`` variant of one (None if it is)."""
    base, tag = split_planner(label)
    if not base:
        return f"{label!r} has no planner name before {VARIANT_SEP!r}"
    if tag is not None and not VARIANT_TAG.fullmatch(tag):
        if not tag:
            return f"{label!r}: the variant tag after {VARIANT_SEP!r} is empty"
        return (
            f"{label!r}: the variant tag after {VARIANT_SEP!r} may hold only letters, digits, "
            f"'_' and '-' (1 to 40 of them), got {tag!r}"
        )
    return None


@dataclass(frozen=True)
class RunSpec:
    """One run of the 20-goal protocol. Everything that decides its results is in here.

    ``planner_settings`` is a JSON object (sorted keys) so specs stay hashable and comparable
    after a round trip through a results file.
    """

    planner: str
    world: str  # built-in name or world-file path
    peds: int
    seed: int
    global_plan: bool = True
    changed_map: bool = False
    goals: int = DEFAULT_GOALS
    goal_tolerance: float = DEFAULT_GOAL_TOLERANCE
    time_limit: float | None = None  # s per trial; None: the env's path-length rule
    step_deadline: float | None = DEFAULT_STEP_DEADLINE  # s per planner call; None: no limit
    planner_settings: str = "{}"
    sim_overrides: str = "{}"  # JSON of SimConfig overrides (tests use small ones)
    env_version: int = STANDARD_VERSION  # crowdnav_bench.envs.versions
    # compute latency (crowdnav_bench.envs.latency): none (lock-step), fixed:S, measured[:SCALE]
    latency: str = "none"
    # JSON {trial: [latency_us, ...]}: latencies replayed from stored records (eval/latency.py)
    replay_latency: str = ""
    extra: tuple[tuple[str, Any], ...] = field(default=())

    @property
    def base_planner(self) -> str:
        """The registered planner the run makes: `planner` without its variant tag."""
        return split_planner(self.planner)[0]

    @property
    def variant(self) -> str | None:
        """The variant tag of `planner` (``2it`` of ``priest@2it``), None for a plain name."""
        return split_planner(self.planner)[1]

    @property
    def mode(self) -> str:
        plan = "global" if self.global_plan else "noglobal"
        return f"{plan}-changed" if self.changed_map else plan

    @property
    def group(self) -> tuple[str, str, int, str]:
        """Runs that differ only in the seed: averaged together with a confidence interval."""
        return (self.planner, self.world, self.peds, self.mode)

    @property
    def run_id(self) -> str:
        return f"{self.planner}/{self.world}/p{self.peds}/{self.mode}/s{self.seed}"

    def settings(self) -> dict[str, Any]:
        return json.loads(self.planner_settings)

    def sim(self) -> dict[str, Any]:
        return json.loads(self.sim_overrides)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d.pop("extra")
        # At their defaults the latency fields stay out, so lock-step specs read as before.
        if d["latency"] == "none":
            d.pop("latency")
        if not d["replay_latency"]:
            d.pop("replay_latency")
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> RunSpec:
        known = set(cls.__dataclass_fields__) - {"extra"}
        unknown = set(d) - known
        if unknown:
            raise ValueError(f"run spec has unknown field(s) {sorted(unknown)}")
        values = {k: d[k] for k in known if k in d}
        # Specs stored before they carried a version all ran the same env.
        values.setdefault("env_version", UNRECORDED_VERSION)
        env_version(values["env_version"])  # a clear error for an unknown one
        return cls(**values)


def canonical_json(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def expand_sweep(
    planners: Iterable[str],
    worlds: Iterable[str],
    peds: Iterable[int],
    seeds: Iterable[int],
    global_plan: bool = True,
    changed_map: bool = False,
    goals: int = DEFAULT_GOALS,
    time_limit: float | None = None,
    planner_settings: Mapping[str, Any] | None = None,
    sim_overrides: Mapping[str, Any] | None = None,
    goal_tolerance: float = DEFAULT_GOAL_TOLERANCE,
    step_deadline: float | None = DEFAULT_STEP_DEADLINE,
    env_version: int = STANDARD_VERSION,
    latency: str = "none",
) -> list[RunSpec]:
    """Every run of a sweep in a fixed order (planner, world, crowd size, seed)."""
    settings = canonical_json(dict(planner_settings or {}))
    sim = canonical_json(dict(sim_overrides or {}))
    return [
        RunSpec(
            planner=p,
            world=w,
            peds=int(n),
            seed=int(s),
            global_plan=global_plan,
            changed_map=changed_map,
            goals=goals,
            goal_tolerance=goal_tolerance,
            time_limit=time_limit,
            step_deadline=step_deadline,
            planner_settings=settings,
            sim_overrides=sim,
            env_version=env_version,
            latency=latency,
        )  # fmt: skip
        for p, w, n, s in itertools.product(planners, worlds, peds, seeds)
    ]
