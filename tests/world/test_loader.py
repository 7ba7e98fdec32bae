"""World-file loading: every malformed field gives one WorldFileError naming file, field, value."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from crowdnav_bench.world.loader import (
    BUILTIN_WORLDS,
    WorldFileError,
    load_world,
    parse_world,
    save_world,
    world_to_yaml,
)

FIXTURE = Path(__file__).parents[1] / "fixtures" / "small_world.yaml"
BASE = yaml.safe_load(FIXTURE.read_text())


def _write(tmp_path: Path, doc: dict) -> Path:
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _set(doc: dict, keys: list, value) -> dict:
    doc = copy.deepcopy(doc)
    target = doc
    for k in keys[:-1]:
        target = target[k]
    if value is _DELETE:
        del target[keys[-1]]
    else:
        target[keys[-1]] = value
    return doc


_DELETE = object()

# (keys to change, new value, field the message must name, text of the value it must show)
CASES = [
    (["walls", 1, "points", 1, 0], float("nan"), "walls[1].points[1][0]", "nan"),
    (["walls", 1, "points", 1, 1], float("inf"), "walls[1].points[1][1]", "inf"),
    (["walls", 1, "points", 1], [5, 0], "walls[1].points[1]", "5"),
    (["walls", 0, "points", 2], "x", "walls[0].points[2]", "'x'"),
    (["walls", 2, "thickness"], -0.1, "walls[2].thickness", "-0.1"),
    (["walls", 2, "colour"], "red", "walls[2].colour", None),
    (["extent", "x"], [10, 0], "extent.x", "[10, 0]"),
    (["extent", "y"], _DELETE, "extent.y", None),
    (["robot_start"], [5, 1, 0], "robot_start", "[5.0, 1.0]"),
    (["robot_start"], [20, 1, 0], "robot_start", "[20.0, 1.0]"),
    (["robot_start"], [1, True, 0], "robot_start[1]", "True"),
    (["route", 1], [7.5, 4.5], "route[1]", "[7.5, 4.5]"),  # inside the unmapped disc
    (["route", 2], [2.5, 4.5], "route[2]", "[2.5, 4.5]"),  # inside the box
    (["route"], [[9, 5]], "route", None),
    (["groups", 1, "route", 0], "nowhere", "groups[1].route[0]", "'nowhere'"),
    (["groups", 0, "weight"], 0, "groups[0].weight", "0"),
    (["waypoints", "east", "radius"], "big", "waypoints.east.radius", "'big'"),
    (["obstacles", 0, "box", "size"], [1, 0], "obstacles[0].box.size[1]", "0"),
    (["obstacles", 1], {"cone": {}}, "obstacles[1].cone", None),
    (["unmapped_obstacles", 0, "disc", "radius"], float("nan"), "disc.radius", "nan"),
    (["free_regions", 0, "x"], [3, 3], "free_regions[0].x", "[3, 3]"),
    (["name"], _DELETE, "name", None),
    (["speed_limit"], 3, "speed_limit", None),
]


@pytest.mark.parametrize(("keys", "value", "field", "shown"), CASES)
def test_each_problem_names_file_field_and_value(tmp_path, keys, value, field, shown):
    path = _write(tmp_path, _set(BASE, keys, value))
    with pytest.raises(WorldFileError) as info:
        load_world(path)
    message = str(info.value)
    assert str(path) in message
    assert field in message
    if shown is not None:
        assert shown in message


def test_fixture_loads_with_defaults():
    world = load_world(FIXTURE)
    assert world.name == "small"
    assert [w.thickness for w in world.walls] == [0.2, 0.2, 0.3]
    assert world.robot_start.yaw == 0.0
    assert len(world.route) == 3 and world.group_sizes(10) == [6, 4]


def test_round_trip_save_load(tmp_path):
    world = load_world(FIXTURE)
    again = load_world(save_world(world, tmp_path / "copy.yaml", header="a copy\nof the fixture"))
    assert again == world
    assert world_to_yaml(again).startswith("name: small")
    assert (tmp_path / "copy.yaml").read_text().startswith("# a copy\n# of the fixture\n")


@pytest.mark.parametrize("name", BUILTIN_WORLDS)
def test_builtin_worlds_round_trip(name, tmp_path):
    world = load_world(name.upper())
    assert load_world(save_world(world, tmp_path / f"{name}.yaml")) == world


def test_unknown_name_lists_builtin_worlds():
    with pytest.raises(WorldFileError, match="lobby.*hospital"):
        load_world("atlantis")


def test_duplicate_keys_and_bad_yaml_are_errors(tmp_path):
    text = FIXTURE.read_text().replace("  east: {at: [8, 3]", "  west: {at: [8, 3]")
    (tmp_path / "dup.yaml").write_text(text)
    with pytest.raises(WorldFileError, match="duplicate key 'west'"):
        load_world(tmp_path / "dup.yaml")
    (tmp_path / "bad.yaml").write_text("name: [unclosed\n")
    with pytest.raises(WorldFileError, match="not valid YAML"):
        load_world(tmp_path / "bad.yaml")


def test_yaml_tags_cannot_build_objects(tmp_path):
    (tmp_path / "evil.yaml").write_text("name: !!python/object/apply:os.system ['true']\n")
    with pytest.raises(WorldFileError):
        load_world(tmp_path / "evil.yaml")


# Mutating one number of a valid world either still validates or fails with a WorldFileError:
# nothing else (no TypeError, no crash in geometry) may escape the loader.
_NUMBER_PATHS = [
    ["walls", 1, "points", 0, 1],
    ["walls", 2, "thickness"],
    ["obstacles", 0, "box", "yaw"],
    ["obstacles", 1, "disc", "radius"],
    ["groups", 0, "spread", 0],
    ["robot_start", 0],
    ["route", 0, 1],
    ["extent", "x", 1],
]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from(_NUMBER_PATHS),
    st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-100, 100),
        st.text(max_size=3),
        st.none(),
        st.booleans(),
        st.lists(st.integers(), max_size=2),
    ),
)
def test_mutations_never_escape_as_other_errors(keys, value):
    doc = _set(BASE, keys, value)
    try:
        world = parse_world(doc, source="mutant.yaml")
    except WorldFileError as exc:
        assert "mutant.yaml" in str(exc)
        return
    assert isinstance(value, int | float) and not isinstance(value, bool)
    assert math.isfinite(value)
    assert world.name == "small"
