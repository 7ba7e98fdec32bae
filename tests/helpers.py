"""Small constructed worlds shared by the simulator and env tests."""

from crowdnav_bench.world.schema import (
    Extent,
    PedestrianGroup,
    Pose,
    Region,
    Wall,
    Waypoint,
    World,
)


def room(
    size: float = 10.0,
    walls: tuple[Wall, ...] = (),
    obstacles=(),
    waypoints: tuple[Waypoint, ...] = (),
    groups: tuple[PedestrianGroup, ...] = (),
    start: Pose | None = None,
    thickness: float = 0.2,
) -> World:
    """A closed square room [0, size]^2 with optional inner walls, obstacles and a crowd."""
    s = size
    outer = Wall(((0, 0), (s, 0), (s, s), (0, s), (0, 0)), thickness)
    return World(
        name="room",
        extent=Extent(-0.5, s + 0.5, -0.5, s + 0.5),
        walls=(outer, *walls),
        obstacles=tuple(obstacles),
        unmapped_obstacles=(),
        waypoints=waypoints,
        groups=groups,
        robot_start=start or Pose(1.0, 1.0, 0.0),
        route=((s - 1.0, s - 1.0), (1.0, s - 1.0)),
        free_regions=(Region(0.5, s - 0.5, 0.5, s - 0.5),),
    )
