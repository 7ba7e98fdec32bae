"""The in-memory world model: what a world file describes, as frozen dataclasses.

Everything here is plain data in SI units, world frame x-right / y-up. The loader
(`crowdnav_bench.world.loader`, which parses with `world.parse`) validates files into these
classes; the simulator, the global planner and the renderer only ever read them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

Point = tuple[float, float]


@dataclass(frozen=True)
class Extent:
    """Axis-aligned bounding rectangle of the map (the simulator never leaves it)."""

    xmin: float
    xmax: float
    ymin: float
    ymax: float

    @property
    def width(self) -> float:
        return self.xmax - self.xmin

    @property
    def height(self) -> float:
        return self.ymax - self.ymin

    def contains(self, x: float, y: float) -> bool:
        return self.xmin <= x <= self.xmax and self.ymin <= y <= self.ymax


@dataclass(frozen=True)
class Wall:
    """A polyline of thick straight wall pieces.

    Each piece is a box of the given thickness centred on its segment and extended by half the
    thickness past both ends, so consecutive pieces close their corners.
    """

    points: tuple[Point, ...]
    thickness: float


@dataclass(frozen=True)
class BoxObstacle:
    """A rectangular static obstacle (furniture, pillars, unmapped boxes)."""

    center: Point
    size: Point  # (length along the box's own x, length along its y)
    yaw: float = 0.0


@dataclass(frozen=True)
class DiscObstacle:
    """A round static obstacle (bins, columns)."""

    center: Point
    radius: float


Obstacle = BoxObstacle | DiscObstacle


@dataclass(frozen=True)
class Waypoint:
    """A named pedestrian waypoint: walk toward (x, y), switch once within `radius`.

    Optional behaviours (all off by default; `crowdnav_bench.sim.behaviours` runs them):
    `wait` > 0 makes whoever arrives stand there that many seconds before walking on; with
    `queue` they are served one at a time in order of arrival (each `wait` seconds after the one
    before), and whoever comes within a step of someone waiting there has arrived too (a line
    forms); `sink` sends whoever arrives back to their group's spawn area (they leave, and a new
    person enters there).
    """

    name: str
    x: float
    y: float
    radius: float
    wait: float = 0.0
    queue: bool = False
    sink: bool = False


@dataclass(frozen=True)
class PedestrianGroup:
    """A PEDSIM-style agent cluster.

    Members spawn uniformly in the rectangle `spawn` ± `spread`/2 and walk `route` (waypoint
    names) in a loop. `weight` is the group's share of the crowd: the world splits a crowd of N
    pedestrians over its groups in proportion to the weights (largest remainder). An empty
    route makes a standing group (its members stand where they spawned, still pushed by the
    others and the robot). A `source` group's members walk their route once and then re-enter
    at the spawn area, so people keep arriving there (PEDSIM's ``<source>``, in a crowd of
    fixed size). `speed` (low, high), when given, replaces the crowd's desired-speed
    distribution for this group's members: each walks at a speed drawn uniformly in the range
    (a slower group, say); None keeps the crowd's.
    """

    spawn: Point
    spread: Point
    weight: float
    route: tuple[str, ...]
    source: bool = False
    speed: tuple[float, float] | None = None


@dataclass(frozen=True)
class Attraction:
    """An area that passers-by pause in (a shop window, a notice board).

    A walking pedestrian who enters the rectangle `center` ± `size`/2 stops there for `dwell`
    seconds with probability `share` (decided once per entry, deterministically per person:
    `crowdnav_bench.sim.behaviours`), then walks on toward the same waypoint.
    """

    name: str
    center: Point
    size: Point
    dwell: float
    share: float


@dataclass(frozen=True)
class Pose:
    x: float
    y: float
    yaw: float = 0.0


@dataclass(frozen=True)
class Region:
    """An axis-aligned rectangle of free space used for random start/goal sampling."""

    xmin: float
    xmax: float
    ymin: float
    ymax: float

    def contains(self, x: float, y: float) -> bool:
        return self.xmin <= x <= self.xmax and self.ymin <= y <= self.ymax


@dataclass(frozen=True)
class Interaction:
    """What makes a world an interaction scenario (docs/interaction_suite.md).

    Every trial starts afresh: the crowd respawns, the robot stands at the world's start and
    drives to the world's one route goal, within `time_limit` seconds. `peds` are the
    scenario's densities, the crowd sizes the suite runs it at (ascending).
    """

    peds: tuple[int, ...]
    time_limit: float


@dataclass(frozen=True)
class World:
    """One validated world: geometry, crowd, robot start, evaluation route, sampling regions."""

    name: str
    extent: Extent
    walls: tuple[Wall, ...]
    obstacles: tuple[Obstacle, ...]
    unmapped_obstacles: tuple[Obstacle, ...]
    waypoints: tuple[Waypoint, ...]
    groups: tuple[PedestrianGroup, ...]
    robot_start: Pose
    route: tuple[Point, ...]
    free_regions: tuple[Region, ...]
    description: str = ""
    attractions: tuple[Attraction, ...] = ()
    interaction: Interaction | None = None  # set: an interaction scenario (one goal, short trials)
    source: str = field(default="<memory>", compare=False)

    def waypoint(self, name: str) -> Waypoint:
        for wp in self.waypoints:
            if wp.name == name:
                return wp
        raise KeyError(f"world {self.name!r} has no waypoint named {name!r}")

    def group_sizes(self, num_pedestrians: int) -> list[int]:
        """Split `num_pedestrians` over the groups in proportion to their weights."""
        if num_pedestrians < 0:
            raise ValueError(f"num_pedestrians must be >= 0, got {num_pedestrians}")
        if not self.groups:
            if num_pedestrians:
                raise ValueError(f"world {self.name!r} has no pedestrian groups")
            return []
        total = sum(g.weight for g in self.groups)
        exact = [num_pedestrians * g.weight / total for g in self.groups]
        sizes = [int(e) for e in exact]
        # Largest remainder; ties go to the earlier group so the split is deterministic.
        order = sorted(range(len(exact)), key=lambda i: (-(exact[i] - sizes[i]), i))
        for i in order[: num_pedestrians - sum(sizes)]:
            sizes[i] += 1
        return sizes
