"""The env versions: the settings an env id fixes, so a stored result says which env made it.

A version pins what decides results but is not the user's to choose per run: how the crowd
reacts to the robot and how the global plan is searched. Every other setting stays an argument
of the env (and is recorded in run files). The gym ids ``CrowdNav-<World>-v<N>``, the env's
``version`` argument and the evaluator's ``RunSpec.env_version`` all read this table.

Version history (the env docstring repeats it for users):

* **v0**, standard since 2026-12-21: PEDSIM's own reaction (``pedsim``: the robot is one more
  agent of the social force, seen at half its distance, as in the pedsim_ros fork the paper
  used), PEDSIM's 0.35 m agent radius in the wall force, the A* global search. The id was
  first that of the env before contact attribution (every contact ended the episode), which
  no stored result uses any more.
* **v1**, 2026-12-18 to 2026-12-21: contacts attributed, the ``attentive`` crowd (nobody walks
  into the robot), the 0.3 m body radius in the wall force, Dijkstra's global search. Every
  experiment result stored before 2026-12-21 ran it; run records without an ``env_version``
  are v1 runs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class EnvVersion:
    number: int
    crowd: Mapping[str, Any]  # CrowdConfig fields the version sets
    global_search: str  # GlobalPlanner search: "astar" or "dijkstra" (same path costs)
    summary: str


ENV_VERSIONS: dict[int, EnvVersion] = {
    0: EnvVersion(
        0, {"robot_reaction": "pedsim", "obstacle_radius": 0.35}, "astar",
        "PEDSIM's crowd reaction, A* global search (standard)",
    ),
    1: EnvVersion(
        1, {"robot_reaction": "attentive", "obstacle_radius": 0.3}, "dijkstra",
        "attentive crowd, Dijkstra global search",
    ),
}  # fmt: skip
STANDARD_VERSION = 0
# Run records written before specs carried a version all ran this one.
UNRECORDED_VERSION = 1


def env_version(number: int) -> EnvVersion:
    """The version ``number``; a ValueError naming the known ones otherwise."""
    if isinstance(number, bool) or number not in ENV_VERSIONS:
        known = ", ".join(f"{n} ({v.summary})" for n, v in ENV_VERSIONS.items())
        raise ValueError(f"unknown env version {number!r}; known: {known}")
    return ENV_VERSIONS[number]
