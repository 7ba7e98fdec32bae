"""PEDSIM scenario import: the project's fixture always, the reference scenarios when present."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from crowdnav_bench.world.geometry import signed_distance, static_geometry
from crowdnav_bench.world.loader import WorldFileError, load_world, save_world
from crowdnav_bench.world.pedsim import import_pedsim

FIXTURE = Path(__file__).parents[1] / "fixtures" / "small_scenario.xml"
REFERENCE = Path("/work/shared/reference/pedsim_scenarios")
SCENARIOS = sorted(REFERENCE.glob("*.xml")) if REFERENCE.is_dir() else []


def test_fixture_import():
    world = import_pedsim(FIXTURE)
    assert world.name == "small_scenario"
    # The four room sides chain into one closed polyline; the pillar stays separate.
    assert [len(w.points) for w in world.walls] == [5, 2]
    assert {wp.name for wp in world.waypoints} == {"a", "b", "c", "desk"}
    assert world.waypoint("desk").radius == 1.0  # queues get default_radius (and a wait)
    assert (world.robot_start.x, world.robot_start.y) == (1.0, 1.0)
    assert [g.weight for g in world.groups] == [4.0, 6.0]
    assert world.groups[1].route == ("desk", "a") and world.groups[1].spread == (2.0, 1.0)
    # Default route: the robot's waypoints first; "c" sits on the pillar and is left out.
    assert world.route == ((2.0, 2.0), (10.0, 6.0), (10.0, 2.0))
    assert world.free_regions[0].xmax == 12.0


def test_fixture_options_and_round_trip(tmp_path):
    world = import_pedsim(
        FIXTURE,
        name="mine",
        route=[(3.0, 3.0), (9.0, 5.0)],
        free_regions=[(1.0, 11.0, 1.0, 7.0)],
        join_walls=False,
        wall_thickness=0.1,
    )
    assert len(world.walls) == 5 and world.walls[0].thickness == 0.1
    assert world.route == ((3.0, 3.0), (9.0, 5.0))
    assert load_world(save_world(world, tmp_path / "mine.yaml")) == world


def _variant(tmp_path: Path, old: str, new: str) -> Path:
    path = tmp_path / "variant.xml"
    text = FIXTURE.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ('x1="6" y1="3"', 'x1="6" y1="abc"', r"obstacle\[4\]@y1.*'abc'"),
        ('x2="6" y2="5"', 'x2="6" y2="3"', r"obstacle\[4\].*zero-length"),
        ('<waypoint id="b" x="10"', '<waypoint id="b" x="nan"', r"waypoint\[1\]@x.*'nan'"),
        ('<waypoint id="c"', '<waypoint id="a"', r"waypoint\[2\]@id.*duplicate.*'a'"),
        ('<addqueue id="desk"/>', '<addqueue id="nowhere"/>', r"agent\[2\].*'nowhere'"),
        ('n="6"', 'n="0"', r"agent\[2\]@n"),
        ('dx="2"', 'dx="-2"', r"agent\[2\]@dx"),
        ("<scenario>", "<scenario><spaceship/>", r"spaceship\[0\].*unknown element"),
    ],
)
def test_errors_name_element_attribute_value(tmp_path, old, new, expected):
    path = _variant(tmp_path, old, new)
    with pytest.raises(WorldFileError, match=expected) as info:
        import_pedsim(path)
    assert str(path) in str(info.value)


# A room with a pillar and no robot agent (pedsim_ros scenarios whose robot comes from Gazebo).
# In file order: a queue (never a start), a waypoint 0.3 m from the wall (not clear enough), one
# on the pillar, then the first clear one, "hall", and two more goals.
NO_ROBOT = """<?xml version="1.0"?>
<scenario>
  <obstacle x1="0" y1="0" x2="12" y2="0"/>
  <obstacle x1="12" y1="0" x2="12" y2="8"/>
  <obstacle x1="12" y1="8" x2="0" y2="8"/>
  <obstacle x1="0" y1="8" x2="0" y2="0"/>
  <rectangle x="6" y="4" width="1" height="2"/>
  <queue id="desk" x="10" y="1.5" direction="0"/>
  <waypoint id="wall" x="0.4" y="4" r="0.5"/>
  <waypoint id="pillar" x="6" y="4" r="0.5"/>
  <waypoint id="hall" x="3" y="2" r="1"/>
  <waypoint id="far" x="10" y="6" r="1"/>
  <waypoint id="back" x="2" y="6" r="1"/>
  <agent x="8" y="4" n="5" dx="1" dy="1" type="0">
    <addwaypoint id="far"/>
    <addqueue id="desk"/>
    <addwaypoint id="back"/>
  </agent>
</scenario>
"""


def test_a_scenario_without_a_robot_starts_at_its_first_clear_waypoint(tmp_path):
    import gymnasium as gym

    import crowdnav_bench  # noqa: F401 - registers the env ids
    from crowdnav_bench.world.pedsim import START_CLEARANCE

    path = tmp_path / "no_robot.xml"
    path.write_text(NO_ROBOT)
    world = import_pedsim(path)
    start = world.robot_start
    assert (start.x, start.y, start.yaw) == (3.0, 2.0, 0.0)  # "hall"
    clearance = signed_distance(static_geometry(world), np.array([[start.x, start.y]]))[0]
    assert clearance >= START_CLEARANCE
    # The route is the usual default one: every waypoint in file order that is the robot radius
    # clear ("wall" is, 0.3 m from the wall) and 1 m from the goal before; "hall" comes round.
    assert world.route == ((10.0, 1.5), (0.4, 4.0), (3.0, 2.0), (10.0, 6.0), (2.0, 6.0))
    assert load_world(path) == world  # the loader's .xml path imports the same world
    env = gym.make("CrowdNav-Lobby-v0", world=str(path), num_pedestrians=5)
    obs, info = env.reset(
        seed=0, options={"start": (start.x, start.y, 0.0), "goal": world.route[0]}
    )
    assert np.allclose(info["pose"], (3.0, 2.0, 0.0))
    for _ in range(5):
        obs, _, terminated, _, info = env.step((0.5, 0.0))
        assert not info["static_collision"]
    env.close()
    # An explicit start still wins, and a given route is kept as it is.
    mine = import_pedsim(path, robot_start=(2.0, 6.0, 1.0), route=[(10.0, 6.0), (3.0, 2.0)])
    assert (mine.robot_start.x, mine.robot_start.y, mine.robot_start.yaw) == (2.0, 6.0, 1.0)
    given = import_pedsim(path, route=[(10.0, 6.0), (2.0, 6.0)])
    assert (given.robot_start.x, given.robot_start.y) == (3.0, 2.0)
    assert given.route == ((10.0, 6.0), (2.0, 6.0))


def test_the_default_start_skips_a_waypoint_the_route_cannot_leave(tmp_path):
    # The first clear waypoint is in a closed closet: the start moves on to the next one.
    closet = NO_ROBOT.replace(
        '<waypoint id="wall"',
        '<obstacle x1="9" y1="5" x2="11.5" y2="5"/><obstacle x1="11.5" y1="5" x2="11.5" y2="7.5"/>'
        '<obstacle x1="11.5" y1="7.5" x2="9" y2="7.5"/><obstacle x1="9" y1="7.5" x2="9" y2="5"/>'
        '<waypoint id="closet" x="10.25" y="6.25" r="0.5"/><waypoint id="wall"',
    ).replace('x="10" y="6"', 'x="9" y="3"')
    path = tmp_path / "closet.xml"
    path.write_text(closet)
    world = import_pedsim(path)
    assert (world.robot_start.x, world.robot_start.y) == (3.0, 2.0)
    assert (10.25, 6.25) not in world.route


def test_a_scenario_without_robot_or_usable_waypoint_is_refused(tmp_path):
    only_queue = "\n".join(
        line
        for line in NO_ROBOT.splitlines()
        if "<waypoint" not in line and "addwaypoint" not in line
    )
    path = tmp_path / "only_queue.xml"
    path.write_text(only_queue)
    with pytest.raises(WorldFileError, match="no robot agent.*no robot_start.*<waypoint>") as info:
        import_pedsim(path)
    assert str(path) in str(info.value)
    # Waypoints, but none clear of the walls: "wall" stays, the others move against walls.
    tight = NO_ROBOT
    for old, new in (('x="3" y="2"', 'x="3" y="0.3"'), ('x="10" y="6"', 'x="11.7" y="6"'),
                     ('x="2" y="6"', 'x="2" y="7.7"')):  # fmt: skip
        tight = tight.replace(old, new)
    path.write_text(tight)
    with pytest.raises(WorldFileError, match=r"no <waypoint> is 0.5 m clear.*robot_start="):
        import_pedsim(path)


def test_doctype_and_entities_are_refused(tmp_path):
    path = tmp_path / "bomb.xml"
    path.write_text(
        '<?xml version="1.0"?>\n<!DOCTYPE s [<!ENTITY a "aaaaaaaa">]>\n<scenario>&a;</scenario>\n'
    )
    with pytest.raises(WorldFileError, match="DOCTYPE/ENTITY"):
        import_pedsim(path)


def test_malformed_xml(tmp_path):
    path = tmp_path / "cut.xml"
    path.write_text("<scenario><obstacle x1='0'")
    with pytest.raises(WorldFileError, match="not well-formed"):
        import_pedsim(path)


@pytest.mark.skipif(not SCENARIOS, reason="reference PEDSIM scenarios not available")
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_reference_scenarios_import(path):
    world = import_pedsim(path)
    assert world.walls and world.groups and len(world.route) >= 2
    segments = sum(len(w.points) - 1 for w in world.walls)
    assert segments == len(ET.parse(path).getroot().findall("obstacle"))
    # Every default route goal is clear of the walls by the robot radius.
    goals = np.array(world.route)
    assert (signed_distance(static_geometry(world), goals) >= 0.2).all()
