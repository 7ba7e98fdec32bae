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
        ('type="2"', 'type="1"', "no robot agent"),
    ],
)
def test_errors_name_element_attribute_value(tmp_path, old, new, expected):
    path = _variant(tmp_path, old, new)
    with pytest.raises(WorldFileError, match=expected) as info:
        import_pedsim(path)
    assert str(path) in str(info.value)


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
