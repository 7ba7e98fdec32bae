"""Bad input to the world loader and the PEDSIM importer: always one WorldFileError, never a crash.

One focused test per bound or check of the loader (file size, number magnitude, extent side,
unhashable keys, python tags, deep nesting, description type, spawn placement, reachability),
bugs found by the property tests (test_loader_fuzz.py), and the PEDSIM importer's bounds.
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
from world_docs import BASE, FIXTURE, FIXTURE_TEXT, SCENARIO_TEXT, ring, write_doc

from crowdnav_bench.world.loader import (
    MAX_EXTENT_SIDE,
    MAX_FILE_BYTES,
    MAX_MAGNITUDE,
    WorldFileError,
    load_world,
    parse_world,
)
from crowdnav_bench.world.pedsim import import_pedsim


def _edited(old: str, new: str) -> str:
    assert old in FIXTURE_TEXT, old
    return FIXTURE_TEXT.replace(old, new, 1)


def _load_error(path: Path) -> str:
    """The message of the WorldFileError that loading `path` must raise; it names the file."""
    with pytest.raises(WorldFileError) as info:
        load_world(path)
    message = str(info.value)
    assert str(path) in message
    return message


# ----------------------------------------------------------------------------- one check each


def test_file_over_the_size_limit_is_refused_before_parsing(tmp_path):
    # Valid YAML throughout (the padding is a comment), so only the size check can refuse it.
    pad = "#" * 1023 + "\n"
    text = FIXTURE_TEXT + pad * (MAX_FILE_BYTES // len(pad) + 1)
    path = write_doc(tmp_path, text)
    message = _load_error(path)
    assert f"file is {len(text)} bytes" in message
    assert f"more than the {MAX_FILE_BYTES} allowed" in message


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("  - [9, 5]", "  - [9, 10000.5]", "route[0][1]"),
        ("  - [9, 5]", "  - [9, -2.0e+4]", "route[0][1]"),
        ("  - [9, 5]", "  - [9, " + "9" * 400 + "]", "route[0][1]"),  # int that float() overflows
        ("thickness: 0.3", "thickness: 1.0e+300", "walls[2].thickness"),
        ("yaw: 0.3", "yaw: -12345", "obstacles[0].box.yaw"),
        ("weight: 3", "weight: 1.0e+5", "groups[0].weight"),
    ],
)
def test_numbers_beyond_max_magnitude(tmp_path, old, new, field):
    message = _load_error(write_doc(tmp_path, _edited(old, new)))
    assert f"{field}: must be at most {MAX_MAGNITUDE:g} in magnitude" in message


def test_number_at_max_magnitude_is_allowed():
    doc = copy.deepcopy(BASE)
    doc["obstacles"][0]["box"]["yaw"] = MAX_MAGNITUDE  # yaw moves nothing out of place
    assert parse_world(doc).obstacles[0].yaw == MAX_MAGNITUDE


@pytest.mark.parametrize(
    ("axis", "span"),
    [("x", [0, MAX_EXTENT_SIDE + 0.5]), ("y", [-150, 60]), ("x", [-9000, 9000])],
)
def test_extent_side_limit(tmp_path, axis, span):
    doc = copy.deepcopy(BASE)
    doc["extent"][axis] = span
    message = _load_error(write_doc(tmp_path, doc))
    assert f"extent.{axis}: side is longer than {MAX_EXTENT_SIDE:g} m" in message
    assert str(span[0]) in message


def test_extent_side_at_the_limit_is_allowed():
    doc = copy.deepcopy(BASE)
    doc["extent"]["x"] = [0, MAX_EXTENT_SIDE]
    assert parse_world(doc).extent.width == MAX_EXTENT_SIDE


@pytest.mark.parametrize(("key", "kind"), [("[1, 2]", "sequence"), ("{a: 1}", "mapping")])
def test_unhashable_yaml_keys(tmp_path, key, kind):
    text = _edited("  west: {at", f"  ? {key}\n  : 3\n  west: {{at")
    message = _load_error(write_doc(tmp_path, text))
    assert "not valid YAML" in message
    assert f"unhashable key (a {kind})" in message
    assert "line 16" in message  # where the key is, counted from 1


@pytest.mark.parametrize(
    ("old", "new", "tag"),
    [
        ("name: small", "name: !!python/object/apply:os.system ['touch {marker}']", "apply"),
        ("name: small", "name: !!python/object/new:pathlib.Path ['{marker}']", "new"),
        ("name: small", "name: !!python/name:os.system", "python/name"),
        ("robot_start: [1, 1, 0]", "robot_start: !!python/tuple [1, 1, 0]", "python/tuple"),
    ],
)
def test_python_tags_build_nothing(tmp_path, old, new, tag):
    marker = tmp_path / "marker"
    path = write_doc(tmp_path, _edited(old, new.format(marker=marker)))
    message = _load_error(path)
    assert "not valid YAML: could not determine a constructor for the tag" in message
    assert tag in message
    assert not marker.exists()


@pytest.mark.parametrize(
    "junk",
    [
        "[" * 20_000 + "]" * 20_000,  # flow sequences
        "{a: " * 20_000 + "1" + "}" * 20_000,  # flow mappings
        "\n" + "- " * 20_000 + "1",  # compact block sequences, one line
    ],
    ids=["flow_seq", "flow_map", "block_seq"],
)
def test_nesting_too_deep_for_the_parser(tmp_path, junk):
    path = write_doc(tmp_path, FIXTURE_TEXT + f"junk: {junk}\n")
    assert path.stat().st_size < MAX_FILE_BYTES  # the depth, not the size, is what fails
    message = _load_error(path)
    assert message.endswith("not valid YAML: nested too deeply")


@pytest.mark.parametrize(
    ("value", "shown"),
    [("42", "42"), ("[a, b]", "['a', 'b']"), ("{a: 1}", "{'a': 1}"), ("true", "True")],
)
def test_description_must_be_a_string(tmp_path, value, shown):
    text = _edited("description: two rooms and a doorway", f"description: {value}")
    message = _load_error(write_doc(tmp_path, text))
    assert f"description: must be a string (got {shown})" in message


def test_description_may_be_empty_or_absent():
    assert parse_world({**BASE, "description": None}).description == ""
    assert parse_world({k: v for k, v in BASE.items() if k != "description"}).description == ""


@pytest.mark.parametrize(
    ("group", "spawn"),
    [
        (0, [2.5, 4.5]),  # inside the box obstacle
        (1, [7.5, 1.5]),  # inside the disc obstacle
        (1, [7.5, 4.5]),  # inside the unmapped disc: pedestrians spawn with it in place
        (0, [5.0, 1.0]),  # on the dividing wall
        (0, [0.0, 3.0]),  # on the outer wall (still inside the extent)
    ],
)
def test_group_spawn_inside_a_wall_or_obstacle(tmp_path, group, spawn):
    doc = copy.deepcopy(BASE)
    doc["groups"][group]["spawn"] = spawn
    message = _load_error(write_doc(tmp_path, doc))
    assert f"groups[{group}].spawn: inside a wall or obstacle" in message
    assert str(spawn[0]) in message


def test_goal_behind_a_closed_doorway_is_unreachable(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["walls"].append({"points": [[5, 2], [5, 4]]})  # the doorway is walled up
    message = _load_error(write_doc(tmp_path, doc))
    # route[0] = (9, 5) is in the east room; the robot starts at (1, 1) in the west room.
    assert "route[0]: cannot be reached from robot_start (walled off)" in message
    assert "[9.0, 5.0]" in message


def test_goal_inside_a_closed_ring_is_unreachable(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["walls"].append(ring(1.0, 5.0, 0.6))  # route[1] = (1, 5) keeps 0.5 m of clearance
    message = _load_error(write_doc(tmp_path, doc))
    assert "route[1]: cannot be reached from robot_start (walled off)" in message


def test_robot_start_walled_in_makes_the_first_goal_unreachable(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["walls"].append(ring(1.0, 1.0, 0.6))
    message = _load_error(write_doc(tmp_path, doc))
    assert "route[0]: cannot be reached from robot_start (walled off)" in message


@pytest.mark.parametrize(("gap", "ok"), [(0.3, False), (0.8, True)])
def test_doorway_narrower_than_the_robot(tmp_path, gap, ok):
    # Wall pieces reach half their thickness past their end points (0.1 m and 0.15 m here).
    doc = copy.deepcopy(BASE)
    doc["walls"][1]["points"] = [[5, 0], [5, 2.5]]
    doc["walls"][2]["points"] = [[5, 2.5 + 0.1 + gap + 0.15], [5, 6]]
    if ok:
        assert len(parse_world(doc).walls) == 3
    else:
        assert "route[0]: cannot be reached" in _load_error(write_doc(tmp_path, doc))


# ----------------------------------------------------------------------------- bugs found here


def test_text_passed_as_a_path_is_an_error_not_an_oserror():
    # A file name longer than the OS allows made Path.is_file() raise OSError (ENAMETOOLONG).
    with pytest.raises(WorldFileError, match="not a usable path: File name too long") as info:
        load_world(FIXTURE_TEXT)
    assert len(str(info.value)) < 300  # the source is quoted shortened, not the whole text


def test_yaml_merge_keys_work_and_duplicates_are_still_caught(tmp_path):
    # The duplicate-key check built the `<<` key itself, which no safe constructor can.
    merged = _edited("  east: {at: [8, 3], radius: 1}", "  east: {<<: {at: [8, 3]}, radius: 1}")
    assert load_world(write_doc(tmp_path, merged)) == load_world(FIXTURE)
    override = _edited(
        "  east: {at: [8, 3], radius: 1}", "  east: {<<: {at: [0, 0]}, at: [8, 3], radius: 1}"
    )
    assert load_world(write_doc(tmp_path, override)).waypoint("east").x == 8.0
    bad = _edited("  east: {at: [8, 3], radius: 1}", "  east: {<<: 5, radius: 1}")
    assert "expected a mapping or list of mappings for merging" in _load_error(
        write_doc(tmp_path, bad)
    )
    twice = _edited("  east: {at: [8, 3], radius: 1}", "  east: {<<: {}, at: [8, 3], at: [8, 3]}")
    assert "duplicate key 'at'" in _load_error(write_doc(tmp_path, twice))


# ----------------------------------------------------------------------------- PEDSIM scenarios


def test_pedsim_huge_coordinates_fail_before_the_route_search(tmp_path):
    # The default route rasterised the whole bounding box at 0.1 m before parse_world bounded
    # it: x = 1e300 raised numpy's "Maximum allowed dimension exceeded", y1 = -1e7 ran out of
    # memory, x = 1e5 took seconds. Now each number is bounded where it is read, and the box.
    path = tmp_path / "far.xml"
    path.write_text(SCENARIO_TEXT.replace('<waypoint id="b" x="10"', '<waypoint id="b" x="1e300"'))
    with pytest.raises(WorldFileError, match=r"waypoint\[1\]@x: must be at most 10000") as info:
        import_pedsim(path)
    assert str(path) in str(info.value)
    path.write_text(SCENARIO_TEXT.replace('<waypoint id="b" x="10"', '<waypoint id="b" x="900"'))
    with pytest.raises(WorldFileError, match=r"scenario: coordinates span more than the 200 m"):
        import_pedsim(path)


def test_pedsim_unknown_encoding(tmp_path):
    path = tmp_path / "enc.xml"
    path.write_text(SCENARIO_TEXT.replace('encoding="UTF-8"', 'encoding="no-such-codec"'))
    with pytest.raises(WorldFileError, match="cannot decode XML: unknown encoding: no-such-codec"):
        import_pedsim(path)
