"""PEDSIM importer: each pedsim_ros feature maps onto the world schema; the rest is refused.

The scenarios are the project's own (tests/fixtures/pedsim/); examples/ and worlds/pedsim/
reproduce the geometry of pedsim_ros' example scenarios.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import crowdnav_bench.envs  # noqa: F401  (registers the env ids)
from crowdnav_bench.envs.crowd_nav_env import resolve_world
from crowdnav_bench.eval.cli_checks import UsageError, check_world
from crowdnav_bench.sim.simulator import Simulator
from crowdnav_bench.world.geometry import signed_distance, static_geometry
from crowdnav_bench.world.loader import WorldFileError, load_world, save_world
from crowdnav_bench.world.pedsim import ATTRACTION_DWELL, QUEUE_WAIT, import_pedsim
from crowdnav_bench.world.schema import BoxObstacle, DiscObstacle

ROOT = Path(__file__).parents[2]
PEDSIM = ROOT / "tests" / "fixtures" / "pedsim"
EXAMPLES = sorted((PEDSIM / "examples").glob("*.xml")) + sorted(
    (ROOT / "worlds" / "pedsim").glob("*.xml")
)


def _variant(tmp_path: Path, source: Path, old: str, new: str) -> Path:
    text = source.read_text()
    assert old in text
    path = tmp_path / source.name
    path.write_text(text.replace(old, new, 1))
    return path


def test_queue_becomes_a_queueing_waypoint_with_the_wait_setting():
    world = import_pedsim(PEDSIM / "queue.xml")
    desk = world.waypoint("desk")
    assert desk.queue and desk.wait == QUEUE_WAIT == 1.0 and desk.radius == 1.0
    assert not world.waypoint("exit").queue and world.waypoint("exit").wait == 0.0
    assert world.groups[0].route == ("desk", "exit", "entrance")
    assert import_pedsim(PEDSIM / "queue.xml", queue_wait=7.5).waypoint("desk").wait == 7.5


def test_waypoint_behaviours_and_source():
    world = import_pedsim(PEDSIM / "examples" / "corridor.xml")
    assert world.waypoint("west").sink  # b="2"
    east = world.waypoint("east")  # b="1": pedsim_ros only draws it
    assert not (east.sink or east.queue or east.wait)
    (group,) = world.groups
    assert group.source and group.route == ("east", "west") and group.weight == 8


def test_cluster_without_waypoints_stands():
    world = import_pedsim(PEDSIM / "standing.xml")
    assert [g.route for g in world.groups] == [(), ("east", "west")]
    assert not world.groups[0].source


def test_standing_types_make_type_3_clusters_stand():
    path = PEDSIM / "examples" / "standing.xml"
    assert all(g.route == ("a", "b") for g in import_pedsim(path).groups)
    assert all(g.route == () for g in import_pedsim(path, standing_types=(3,)).groups)


def test_attractions_share_and_dwell():
    world = import_pedsim(PEDSIM / "attraction.xml")
    window, poster = world.attractions
    assert window.name == "window" and window.center == (10.0, 4.0) and window.size == (2.0, 6.0)
    assert window.share == 1.0 and poster.share == 0.0  # strength 10 and 0, 0.1 per unit
    assert window.dwell == ATTRACTION_DWELL == 30.0
    tuned = import_pedsim(PEDSIM / "attraction.xml", share_per_strength=0.05, attraction_dwell=4)
    assert tuned.attractions[0].share == 0.5 and tuned.attractions[0].dwell == 4.0


def test_rectangle_and_circle_obstacles():
    world = import_pedsim(PEDSIM / "shapes.xml")
    turned, corners, disc = world.obstacles
    assert isinstance(turned, BoxObstacle) and turned.center == (4.0, 4.0)
    assert turned.size == (2.0, 1.0) and turned.yaw == pytest.approx(math.pi / 2)
    assert isinstance(corners, BoxObstacle)
    assert corners.center == (8.5, 2.0) and corners.size == (1.0, 2.0) and corners.yaw == 0.0
    assert isinstance(disc, DiscObstacle) and disc.center == (6.0, 6.5) and disc.radius == 0.5
    # The waypoint on the disc is left out of the default route; the turned box blocks x = 4.
    assert world.route == ((1.5, 6.5), (10.5, 6.5))
    geometry = static_geometry(world)
    assert signed_distance(geometry, np.array([[4.0, 4.9]]))[0] < 0  # inside the turned box
    assert signed_distance(geometry, np.array([[4.9, 4.0]]))[0] > 0  # outside it


def _same_geometry(a, b):
    assert all(np.allclose(wa.points, wb.points) for wa, wb in zip(a.walls, b.walls, strict=True))
    for wa, wb in zip(a.waypoints, b.waypoints, strict=True):
        assert wa.name == wb.name and (wa.queue, wa.wait) == (wb.queue, wb.wait)
        assert np.allclose((wa.x, wa.y, wa.radius), (wb.x, wb.y, wb.radius))
    for ga, gb in zip(a.groups, b.groups, strict=True):
        assert np.allclose(ga.spawn + ga.spread, gb.spawn + gb.spread)
    assert np.allclose(a.route, b.route) and np.allclose(
        (a.extent.xmin, a.extent.xmax), (b.extent.xmin, b.extent.xmax)
    )


def test_scale_argument_and_file_attribute(tmp_path):
    metres = import_pedsim(PEDSIM / "queue.xml")
    _same_geometry(import_pedsim(PEDSIM / "queue_dm.xml", scale=0.1), metres)
    marked = _variant(tmp_path, PEDSIM / "queue_dm.xml", "<scenario>", '<scenario scale="0.1">')
    world = import_pedsim(marked)
    _same_geometry(world, metres)
    assert "scale 0.1" in world.description
    # Without a scale the decimetre file spans 201 m: refused, pointing at the argument.
    with pytest.raises(WorldFileError, match="more than the 200 m.*scale="):
        import_pedsim(PEDSIM / "queue_dm.xml")
    # The argument wins over the attribute.
    _same_geometry(import_pedsim(marked, scale=0.1), metres)


@pytest.mark.parametrize("value", ["0", "-1", "abc", "inf"])
def test_bad_scale_is_refused(tmp_path, value):
    path = _variant(tmp_path, PEDSIM / "queue.xml", "<scenario>", f'<scenario scale="{value}">')
    with pytest.raises(WorldFileError, match="scale"):
        import_pedsim(path)


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ("<scenario>", "<scenario><spaceship/>", r"spaceship\[0\]: unknown element"),
        ("<scenario>", '<scenario><obstacle3d x="1"/>', r"obstacle3d\[0\]: unknown element"),
        ('<addwaypoint id="exit"/>', '<addgoal id="exit"/>', r"agent\[0\]/addgoal\[0\]: unknown"),
        ('<addqueue id="desk"/>', '<addqueue id="exit"/>', r"addqueue\[0\]@id: names a waypoint"),
        ('<addqueue id="desk"/>', '<addwaypoint id="gone"/>', r"agent\[1\]/addwaypoint.*'gone'"),
        ('r="1"/>', 'r="1" b="3"/>', r"waypoint\[0\]@b: must be 0 \(simple\), 1 \(source\)"),
        ('direction="180"', 'direction="180" b="2"', r"queue\[0\]@b"),
        ("<scenario>", '<scenario><addwaypoint id="exit"/>', r"addwaypoint\[0\]: outside an"),
        ("<scenario>", '<scenario><circle x="1" y="1" r="0"/>', r"circle\[0\]@r: must be > 0"),
        ("<scenario>", '<scenario><rectangle x="1" y="1" width="2"/>', r"rectangle\[0\]@height"),
        ("<scenario>", '<scenario><rectangle x1="1" y1="1" x2="2" y="3"/>', r"rectangle\[0\]"),
        ("<scenario>", '<scenario><attraction x="1" y="1" width="0" height="1"/>',
         r"attraction\[0\]@width"),
        ("<scenario>", '<scenario><attraction x="1" y="1" width="1" height="1" strength="-2"/>',
         r"attraction\[0\]@strength"),
    ],
)  # fmt: skip
def test_unsupported_or_malformed_elements_are_refused_by_name(tmp_path, old, new, expected):
    path = _variant(tmp_path, PEDSIM / "queue.xml", old, new)
    with pytest.raises(WorldFileError, match=expected) as info:
        import_pedsim(path)
    assert str(path) in str(info.value)


def test_welcome_root_and_element_are_accepted(tmp_path):
    text = (PEDSIM / "queue.xml").read_text().replace("<scenario>", "<welcome><welcome/>")
    path = tmp_path / "welcome.xml"
    path.write_text(text.replace("</scenario>", "</welcome>"))
    assert import_pedsim(path).waypoint("desk").queue


def test_a_world_of_standing_people_only_runs(tmp_path):
    """No waypoint at all (the route is given): the crowd stands, nothing indexes a target."""
    path = tmp_path / "hall.xml"
    path.write_text(
        '<scenario><obstacle x1="0" y1="0" x2="10" y2="0"/><obstacle x1="10" y1="0" x2="10"'
        ' y2="8"/><obstacle x1="10" y1="8" x2="0" y2="8"/><obstacle x1="0" y1="8" x2="0"'
        ' y2="0"/><agent x="1" y="1" n="1" type="2"/><agent x="6" y="4" n="3" dx="2" dy="2"/>'
        "</scenario>"
    )
    world = import_pedsim(path, route=[(2.0, 2.0), (8.0, 6.0)])
    assert world.waypoints == () and world.groups[0].route == ()
    sim = Simulator(world, num_pedestrians=3)
    sim.reset(np.random.default_rng(0))
    start = sim.ped_pos.copy()
    for _ in range(50):
        sim.step((0.0, 0.0))
    assert np.linalg.norm(sim.ped_pos - start, axis=1).max() < 0.3


def test_xml_worlds_load_through_every_entry_point(tmp_path, monkeypatch):
    path = PEDSIM / "queue.xml"
    world = import_pedsim(path)
    assert load_world(path) == world == resolve_world(str(path))
    env = gym.make("CrowdNav-Lobby-v1", world=str(path), num_pedestrians=4)
    assert env.unwrapped.world == world
    env.reset(seed=0)
    env.close()
    # crowdnav-eval --world: a bare file name in the working directory is a path too.
    monkeypatch.chdir(PEDSIM)
    check_world("queue.xml", {"goals": 2, "peds": [4]})
    with pytest.raises(UsageError, match="goals 9"):
        check_world("queue.xml", {"goals": 9, "peds": [4]})
    with pytest.raises(UsageError, match="does not exist"):
        check_world("missing.xml", {"goals": 1, "peds": [4]})


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_pedsim_example_scenarios_import_and_run(tmp_path, path):
    world = import_pedsim(path)
    root = ET.parse(path).getroot()
    assert sum(len(w.points) - 1 for w in world.walls) == len(root.findall("obstacle"))
    clusters = [a for a in root.findall("agent") + root.findall("source") if a.get("type") != "2"]
    assert len(world.groups) == len(clusters)
    assert len(world.waypoints) == len(root.findall("waypoint")) + len(root.findall("queue"))
    assert len(world.attractions) == len(root.findall("attraction"))
    assert (signed_distance(static_geometry(world), np.array(world.route)) >= 0.2).all()
    assert load_world(save_world(world, tmp_path / "copy.yaml")) == world
    sim = Simulator(world, num_pedestrians=20)
    sim.reset(np.random.default_rng(1))
    e = world.extent
    for _ in range(60):
        sim.step((0.5, 0.0))
    pos = sim.ped_pos
    assert np.isfinite(pos).all() and len(pos) == 20
    assert ((pos[:, 0] > e.xmin) & (pos[:, 0] < e.xmax)).all()
    assert ((pos[:, 1] > e.ymin) & (pos[:, 1] < e.ymax)).all()
