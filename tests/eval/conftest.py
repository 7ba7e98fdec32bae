"""Small constructed worlds for the evaluator tests, written as world files."""

import dataclasses

import pytest
from helpers import room

from crowdnav_bench.world.loader import save_world
from crowdnav_bench.world.schema import PedestrianGroup, Pose, Waypoint

ROUTE = ((10.5, 10.5), (1.5, 10.5), (10.5, 1.5), (1.5, 1.5))


def crowd_room():
    """A 12 m room, two pedestrian streams crossing its middle, a four-goal route."""
    world = room(
        size=12.0,
        waypoints=(
            Waypoint("a", 2.0, 6.0, 0.5), Waypoint("b", 10.0, 6.0, 0.5),
            Waypoint("c", 6.0, 2.0, 0.5), Waypoint("d", 6.0, 10.0, 0.5),
        ),
        groups=(
            PedestrianGroup((2.0, 6.0), (1.0, 1.0), 1, ("b", "a")),
            PedestrianGroup((6.0, 2.0), (1.0, 1.0), 1, ("d", "c")),
        ),
        start=Pose(1.5, 1.5, 0.0),
    )  # fmt: skip
    return dataclasses.replace(world, route=ROUTE)


@pytest.fixture(scope="session")
def crowd_world(tmp_path_factory):
    return str(save_world(crowd_room(), tmp_path_factory.mktemp("worlds") / "crowd_room.yaml"))


@pytest.fixture(scope="session")
def empty_world(tmp_path_factory):
    world = dataclasses.replace(crowd_room(), groups=())
    return str(save_world(world, tmp_path_factory.mktemp("worlds") / "empty_room.yaml"))
