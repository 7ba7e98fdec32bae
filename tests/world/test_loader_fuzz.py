"""Property tests of the world loader and the PEDSIM importer: random mutations of real world
documents, of world-file text and of a PEDSIM scenario either load into a usable `World` or
raise `WorldFileError` naming the file; any other exception escaping is a failure.
"""

from __future__ import annotations

import copy
import itertools
import math
import xml.etree.ElementTree as ET

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from world_docs import BASE, FIXTURE_TEXT, LOBBY, SCENARIO_TEXT, ring, write_doc

from crowdnav_bench.world.geometry import signed_distance, static_geometry
from crowdnav_bench.world.loader import (
    MAX_EXTENT_SIDE,
    MAX_MAGNITUDE,
    ROBOT_RADIUS,
    WorldFileError,
    load_world,
    parse_world,
    reachable,
)
from crowdnav_bench.world.pedsim import import_pedsim
from crowdnav_bench.world.schema import World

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
                walls.append(ring(cx, cy, draw(st.floats(0.3, 2.0))))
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
    path = write_doc(tmp_path, text, "mutant.yaml")
    _loads_usable_or_names_the_file(load_world, path)


# ----------------------------------------------------------------------------- PEDSIM scenarios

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
