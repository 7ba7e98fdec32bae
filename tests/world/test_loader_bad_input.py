"""Bad input to the world loader and the PEDSIM importer: always one WorldFileError, never a crash.

One focused test per bound or check of the loader (file size, number magnitude, extent side,
unhashable keys, python tags, deep nesting, description type, spawn placement, reachability),
then property tests: random mutations of real world documents, of world-file text and of a
PEDSIM scenario either load into a usable `World` or raise `WorldFileError`; any other exception
escaping is a failure.
"""

from __future__ import annotations

import copy
import itertools
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from crowdnav_bench.world.geometry import signed_distance, static_geometry
from crowdnav_bench.world.loader import (
    MAX_EXTENT_SIDE,
    MAX_FILE_BYTES,
    MAX_MAGNITUDE,
    ROBOT_RADIUS,
    WorldFileError,
    builtin_world_path,
    load_world,
    parse_world,
    reachable,
)
from crowdnav_bench.world.pedsim import import_pedsim
from crowdnav_bench.world.schema import World

FIXTURES = Path(__file__).parents[1] / "fixtures"
FIXTURE = FIXTURES / "small_world.yaml"
FIXTURE_TEXT = FIXTURE.read_text()
BASE = yaml.safe_load(FIXTURE_TEXT)
LOBBY = yaml.safe_load(builtin_world_path("lobby").read_text())
SCENARIO = FIXTURES / "small_scenario.xml"
SCENARIO_TEXT = SCENARIO.read_text()


def _write(tmp_path: Path, content: dict | str, name: str = "bad.yaml") -> Path:
    path = tmp_path / name
    text = content if isinstance(content, str) else yaml.safe_dump(content, sort_keys=False)
    path.write_text(text)
    return path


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
    path = _write(tmp_path, text)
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
    message = _load_error(_write(tmp_path, _edited(old, new)))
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
    message = _load_error(_write(tmp_path, doc))
    assert f"extent.{axis}: side is longer than {MAX_EXTENT_SIDE:g} m" in message
    assert str(span[0]) in message


def test_extent_side_at_the_limit_is_allowed():
    doc = copy.deepcopy(BASE)
    doc["extent"]["x"] = [0, MAX_EXTENT_SIDE]
    assert parse_world(doc).extent.width == MAX_EXTENT_SIDE


@pytest.mark.parametrize(("key", "kind"), [("[1, 2]", "sequence"), ("{a: 1}", "mapping")])
def test_unhashable_yaml_keys(tmp_path, key, kind):
    text = _edited("  west: {at", f"  ? {key}\n  : 3\n  west: {{at")
    message = _load_error(_write(tmp_path, text))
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
    path = _write(tmp_path, _edited(old, new.format(marker=marker)))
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
    path = _write(tmp_path, FIXTURE_TEXT + f"junk: {junk}\n")
    assert path.stat().st_size < MAX_FILE_BYTES  # the depth, not the size, is what fails
    message = _load_error(path)
    assert message.endswith("not valid YAML: nested too deeply")


@pytest.mark.parametrize(
    ("value", "shown"),
    [("42", "42"), ("[a, b]", "['a', 'b']"), ("{a: 1}", "{'a': 1}"), ("true", "True")],
)
def test_description_must_be_a_string(tmp_path, value, shown):
    text = _edited("description: two rooms and a doorway", f"description: {value}")
    message = _load_error(_write(tmp_path, text))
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
    message = _load_error(_write(tmp_path, doc))
    assert f"groups[{group}].spawn: inside a wall or obstacle" in message
    assert str(spawn[0]) in message


def _ring(cx: float, cy: float, half: float) -> dict:
    corners = [
        [cx - half, cy - half],
        [cx + half, cy - half],
        [cx + half, cy + half],
        [cx - half, cy + half],
        [cx - half, cy - half],
    ]
    return {"points": corners}


def test_goal_behind_a_closed_doorway_is_unreachable(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["walls"].append({"points": [[5, 2], [5, 4]]})  # the doorway is walled up
    message = _load_error(_write(tmp_path, doc))
    # route[0] = (9, 5) is in the east room; the robot starts at (1, 1) in the west room.
    assert "route[0]: cannot be reached from robot_start (walled off)" in message
    assert "[9.0, 5.0]" in message


def test_goal_inside_a_closed_ring_is_unreachable(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["walls"].append(_ring(1.0, 5.0, 0.6))  # route[1] = (1, 5) keeps 0.5 m of clearance
    message = _load_error(_write(tmp_path, doc))
    assert "route[1]: cannot be reached from robot_start (walled off)" in message


def test_robot_start_walled_in_makes_the_first_goal_unreachable(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["walls"].append(_ring(1.0, 1.0, 0.6))
    message = _load_error(_write(tmp_path, doc))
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
        assert "route[0]: cannot be reached" in _load_error(_write(tmp_path, doc))


# ----------------------------------------------------------------------------- bugs found here


def test_text_passed_as_a_path_is_an_error_not_an_oserror():
    # A file name longer than the OS allows made Path.is_file() raise OSError (ENAMETOOLONG).
    with pytest.raises(WorldFileError, match="not a usable path: File name too long") as info:
        load_world(FIXTURE_TEXT)
    assert len(str(info.value)) < 300  # the source is quoted shortened, not the whole text


def test_yaml_merge_keys_work_and_duplicates_are_still_caught(tmp_path):
    # The duplicate-key check built the `<<` key itself, which no safe constructor can.
    merged = _edited("  east: {at: [8, 3], radius: 1}", "  east: {<<: {at: [8, 3]}, radius: 1}")
    assert load_world(_write(tmp_path, merged)) == load_world(FIXTURE)
    override = _edited(
        "  east: {at: [8, 3], radius: 1}", "  east: {<<: {at: [0, 0]}, at: [8, 3], radius: 1}"
    )
    assert load_world(_write(tmp_path, override)).waypoint("east").x == 8.0
    bad = _edited("  east: {at: [8, 3], radius: 1}", "  east: {<<: 5, radius: 1}")
    assert "expected a mapping or list of mappings for merging" in _load_error(
        _write(tmp_path, bad)
    )
    twice = _edited("  east: {at: [8, 3], radius: 1}", "  east: {<<: {}, at: [8, 3], at: [8, 3]}")
    assert "duplicate key 'at'" in _load_error(_write(tmp_path, twice))


# ----------------------------------------------------------------------------- what "usable" means


def _numbers(node):
    if isinstance(node, int | float) and not isinstance(node, bool):
        yield node
    elif isinstance(node, tuple | list):
        for item in node:
            yield from _numbers(item)
    elif hasattr(node, "__dataclass_fields__"):
        for name in node.__dataclass_fields__:
            yield from _numbers(getattr(node, name))


def _assert_usable(world: World) -> None:
    """What the rest of the benchmark relies on once a world has loaded."""
    assert isinstance(world, World)
    assert all(math.isfinite(v) and abs(v) <= MAX_MAGNITUDE + 1 for v in _numbers(world))
    e = world.extent
    assert 0 < e.width <= MAX_EXTENT_SIDE and 0 < e.height <= MAX_EXTENT_SIDE
    assert len(world.route) >= 2
    for wall in world.walls:
        assert len(wall.points) >= 2 and wall.thickness > 0
        assert all(math.dist(a, b) > 0 for a, b in itertools.pairwise(wall.points))
    geometry = static_geometry(world, include_unmapped=True)
    assert np.isfinite(geometry.polygons).all() and np.isfinite(geometry.discs).all()
    start = (world.robot_start.x, world.robot_start.y)
    goals = np.array(world.route)
    assert e.contains(*start) and all(e.contains(*g) for g in goals)
    assert (signed_distance(geometry, np.vstack([start, goals])) >= ROBOT_RADIUS).all()
    assert reachable(geometry, e, start, goals).all()
    names = {wp.name for wp in world.waypoints}
    for group in world.groups:
        assert group.weight > 0 and set(group.route) <= names
        assert signed_distance(geometry, np.array([group.spawn]))[0] > 0


# ----------------------------------------------------------------------------- mutated documents

_SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-5, 5), st.floats(), st.text(max_size=3))
_JUNK = st.one_of(
    st.sampled_from(
        [math.nan, math.inf, -math.inf, 1e308, -1e308, 10**400, MAX_MAGNITUDE + 1, 1e-300, 0, -1]
    ),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(),
    st.booleans(),
    st.none(),
    st.text(max_size=4),
    st.just([]),
    st.just({}),
    st.recursive(
        _SCALARS,
        lambda inner: (
            st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=3), inner, max_size=3)
        ),
        max_leaves=8,
    ),
)


def _paths(node, prefix: tuple = ()):
    """Every place in a decoded document, as key/index tuples (the root is ())."""
    yield prefix
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _paths(value, (*prefix, i))


def _get(doc, path: tuple):
    for key in path:
        doc = doc[key]
    return doc


def _wall_points(doc) -> list[tuple]:
    """Paths of the points of walls that are still shaped like walls."""
    walls = doc.get("walls") if isinstance(doc, dict) else None
    if not isinstance(walls, list):
        return []
    out = []
    for i, wall in enumerate(walls):
        points = wall.get("points") if isinstance(wall, dict) else None
        if isinstance(points, list):
            out += [("walls", i, "points", j) for j in range(len(points))]
    return out


def _route_points(doc) -> list[int]:
    route = doc.get("route") if isinstance(doc, dict) else None
    return list(range(len(route))) if isinstance(route, list) else []


@st.composite
def _mutated(draw, base: dict) -> dict:
    doc = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 2))):
        kind = draw(
            st.sampled_from(
                ["delete", "replace", "shift", "shift", "zero_piece", "goal_in_wall", "wall_off"]
            )
        )
        if kind in ("delete", "replace", "shift"):
            places = list(_paths(doc))
            path = draw(st.sampled_from(places))
            if kind == "shift":  # a plausible typo: a number nudged, not replaced
                numbers = [
                    p
                    for p in places
                    if type(_get(doc, p)) in (int, float) and abs(_get(doc, p)) < 1e6
                ]
                if not numbers:
                    continue
                path = draw(st.sampled_from(numbers))
                value = _get(doc, path) + draw(st.floats(-2, 2) | st.floats(-50, 50))
            else:
                value = draw(_JUNK)
            if not path:
                doc = value if kind == "replace" else {}
                continue
            parent = _get(doc, path[:-1])
            if kind == "delete":
                del parent[path[-1]]
            else:
                parent[path[-1]] = value
        elif kind == "zero_piece":  # a wall point typed twice
            points = _wall_points(doc)
            if points:
                path = draw(st.sampled_from(points))
                _get(doc, path[:-1]).insert(path[-1], copy.deepcopy(_get(doc, path)))
        elif kind == "goal_in_wall":
            points, goals = _wall_points(doc), _route_points(doc)
            if points and goals:
                doc["route"][draw(st.sampled_from(goals))] = copy.deepcopy(
                    _get(doc, draw(st.sampled_from(points)))
                )
        else:  # wall off a route goal with a closed square of wall
            goals = _route_points(doc)
            target = doc["route"][draw(st.sampled_from(goals))] if goals else None
            walls = doc.get("walls") if isinstance(doc, dict) else None
            if isinstance(target, list) and len(target) == 2 and isinstance(walls, list):
                try:
                    cx, cy = (float(v) for v in target)
                except (TypeError, ValueError):
                    continue
                walls.append(_ring(cx, cy, draw(st.floats(0.3, 2.0))))
    return doc


def _loads_usable_or_names_the_file(load, path) -> None:
    """``load(path)`` gives a usable world or a WorldFileError naming the file; nothing else."""
    try:
        world = load(path)
    except WorldFileError as exc:
        assert str(path) in str(exc)
        event("rejected")
        return
    event("loaded")
    _assert_usable(world)


_PROPERTY = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_PROPERTY
@given(st.one_of(_mutated(BASE), _mutated(LOBBY)))
def test_mutated_documents_load_or_raise_world_file_error(doc):
    try:
        world = parse_world(doc, source="mutant.yaml")
    except WorldFileError as exc:
        assert str(exc).startswith("mutant.yaml: ")
        assert exc.problem
        event("rejected")
        return
    event("loaded")
    _assert_usable(world)


@settings(
    max_examples=80,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(
    st.integers(0, len(FIXTURE_TEXT)),
    st.sampled_from(["truncate", "insert", "delete"]),
    st.text(alphabet=st.sampled_from(list("[]{}:,-&*!?|>#'\"\t\n ab1.")), min_size=1, max_size=4),
)
def test_mutated_file_text_loads_or_raises_world_file_error(tmp_path, at, how, chars):
    if how == "truncate":
        text = FIXTURE_TEXT[:at]
    elif how == "insert":
        text = FIXTURE_TEXT[:at] + chars + FIXTURE_TEXT[at:]
    else:
        text = FIXTURE_TEXT[:at] + FIXTURE_TEXT[at + len(chars) :]
    path = _write(tmp_path, text, "mutant.yaml")
    _loads_usable_or_names_the_file(load_world, path)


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


_ROOT = ET.fromstring(SCENARIO_TEXT.encode())
_ELEMENTS = [el for el in _ROOT.iter() if el is not _ROOT]
_ATTRIBUTES = [(i, key) for i, el in enumerate(_ELEMENTS) for key in el.attrib]
_BAD_ATTRIBUTE = st.one_of(
    # empty, blank, words, a decimal comma, non-finite, huge, tiny, hex, an Arabic-Indic digit
    st.sampled_from("| |abc|1,5|nan|-inf|1e400|1e9|-1e5|0|-1|0x10|1e-320|2|۳".split("|")),
    st.text(max_size=4),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)


def _serialise(root: ET.Element) -> str:
    return ET.tostring(root, encoding="unicode")


@settings(
    max_examples=120,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(st.data())
def test_mutated_pedsim_scenarios_import_or_raise_world_file_error(tmp_path, data):
    root = copy.deepcopy(_ROOT)
    elements = [el for el in root.iter() if el is not root]
    for _ in range(data.draw(st.integers(1, 3), label="mutations")):
        kind = data.draw(
            st.sampled_from(["drop_attr", "bad_attr", "bad_attr", "drop_element", "copy_element"]),
            label="kind",
        )
        i, key = data.draw(st.sampled_from(_ATTRIBUTES), label="attribute")
        el = elements[i]
        if kind == "drop_attr":
            el.attrib.pop(key, None)
        elif kind == "bad_attr":
            el.set(key, data.draw(_BAD_ATTRIBUTE, label="value"))
        else:
            parent = next((p for p in root.iter() if el in list(p)), None)
            if parent is not None:
                if kind == "drop_element":
                    parent.remove(el)
                else:
                    parent.insert(list(parent).index(el), copy.deepcopy(el))
    text = _serialise(root)
    if data.draw(st.booleans(), label="truncate"):
        text = text[: data.draw(st.integers(0, len(text)), label="at")]
    path = tmp_path / "mutant.xml"
    path.write_text(text)
    _loads_usable_or_names_the_file(import_pedsim, path)
