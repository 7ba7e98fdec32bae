"""Load a world: a built-in name, a YAML world file (docs/worlds.md) or a PEDSIM scenario.

`load_world` turns a built-in world name or a file path into a validated `World`; YAML files
are parsed by `parse`, PEDSIM ``.xml`` scenarios imported by `pedsim`. Every problem raises one
`WorldFileError` naming the file, the field path (``walls[3].points[1]``) and the bad value.
Writing is in `writer`.

This is the front door of the world readers: it imports them, none of them imports it. The
error and the limits they share live in the leaf module `errors`; the names below stay
importable from here, as they were before the readers were split.
"""

from __future__ import annotations

import importlib.resources
import os
from pathlib import Path

from crowdnav_bench.world.errors import (  # noqa: F401 - re-exported
    MAX_EXTENT_SIDE,
    MAX_FILE_BYTES,
    MAX_MAGNITUDE,
    SHORT,
    WorldFileError,
)
from crowdnav_bench.world.parse import DEFAULT_WALL_THICKNESS, parse_world, read_yaml  # noqa: F401
from crowdnav_bench.world.reach import ROBOT_RADIUS, reachable  # noqa: F401 - re-exported
from crowdnav_bench.world.schema import World
from crowdnav_bench.world.writer import save_world, world_to_dict, world_to_yaml  # noqa: F401

BUILTIN_WORLDS: tuple[str, ...] = (
    "lobby",
    "cumberland",
    "freiburg",
    "autolab",
    "square",
    "hospital",
)
# The interaction suite (docs/interaction_suite.md): small worlds of one interaction each, in
# worlds/suite/, loaded by name like the six.
SUITE_SCENARIOS: tuple[str, ...] = (
    "frontal_approach",
    "overtaking",
    "perpendicular_crossing",
    "crossing_flow",
    "blind_corner",
    "doorway",
    "narrow_corridor",
    "standing_group",
)


def builtin_world_path(name: str) -> Path:
    """Path of a built-in world file (or suite scenario), looked up in the installed package
    data."""
    key = name.lower()
    if key not in BUILTIN_WORLDS + SUITE_SCENARIOS:
        raise WorldFileError(
            name, "", f"no built-in world of that name; built-in: {BUILTIN_WORLDS}, "
            f"interaction suite: {SUITE_SCENARIOS}",
        )  # fmt: skip
    folder = importlib.resources.files("crowdnav_bench.worlds")
    if key in SUITE_SCENARIOS:
        folder = folder / "suite"
    return Path(str(folder / f"{key}.yaml"))


def load_world(path_or_name: str | os.PathLike[str]) -> World:
    """Load a built-in world by name (case-insensitive) or a world file by path.

    A path ending in ``.xml`` is a PEDSIM scenario, imported with `pedsim.import_pedsim`'s
    defaults.
    """
    if isinstance(path_or_name, str) and path_or_name.lower() in BUILTIN_WORLDS + SUITE_SCENARIOS:
        path = builtin_world_path(path_or_name)
    else:
        path = Path(path_or_name)
        try:
            is_file = path.is_file()
        except OSError as exc:  # a name too long for the OS (YAML text passed as a path, say)
            raise WorldFileError(
                SHORT.repr(str(path_or_name)), "", f"not a usable path: {exc.strerror or exc}"
            ) from None
        if not is_file:
            raise WorldFileError(
                str(path_or_name),
                "",
                f"neither a world file nor a built-in world name; built-in: {BUILTIN_WORLDS}",
            )
        if path.suffix.lower() == ".xml":
            from crowdnav_bench.world.pedsim import import_pedsim  # only for scenarios

            return import_pedsim(path)
    return parse_world(read_yaml(path), source=str(path))
