"""The world schema's crowd behaviours in YAML: waits, queues, sinks, sources, standing groups
and attractions load, write back exactly, are checked, and stay out of files without them."""

from __future__ import annotations

import copy
import re

import pytest
from world_docs import BASE, write_doc

from crowdnav_bench.world.loader import (
    BUILTIN_WORLDS,
    WorldFileError,
    load_world,
    save_world,
    world_to_yaml,
)
from crowdnav_bench.world.schema import Attraction


def _with_behaviours() -> dict:
    doc = copy.deepcopy(BASE)
    doc["waypoints"]["desk"] = {"at": [8, 5], "radius": 0.5, "wait": 3, "queue": True}
    doc["waypoints"]["door"] = {"at": [9, 1], "radius": 0.5, "sink": True}
    doc["waypoints"]["bench"] = {"at": [2, 1], "radius": 0.5, "wait": 10}
    doc["groups"][0]["route"] = ["west", "desk", "door"]
    doc["groups"][0]["source"] = True
    doc["groups"].append({"spawn": [3, 3], "spread": [1, 1], "weight": 1, "route": []})
    doc["attractions"] = [
        {"name": "poster", "center": [2, 5], "size": [1.5, 0.8], "dwell": 8, "share": 0.4}
    ]
    return doc


def test_behaviours_load_and_write_back(tmp_path):
    world = load_world(write_doc(tmp_path, _with_behaviours(), "b.yaml"))
    desk, door, bench = (world.waypoint(n) for n in ("desk", "door", "bench"))
    assert (desk.wait, desk.queue, desk.sink) == (3.0, True, False)
    assert (door.wait, door.queue, door.sink) == (0.0, False, True)
    assert (bench.wait, bench.queue) == (10.0, False)
    assert world.groups[0].source and not world.groups[1].source
    assert world.groups[2].route == ()
    assert world.attractions == (Attraction("poster", (2.0, 5.0), (1.5, 0.8), 8.0, 0.4),)
    assert load_world(save_world(world, tmp_path / "again.yaml")) == world


def test_files_without_behaviours_write_none_of_their_keys():
    for name in BUILTIN_WORLDS:
        text = world_to_yaml(load_world(name))
        for key in ("wait:", "queue:", "sink:", "source:", "attractions:"):
            assert key not in text, (name, key)


def _error(tmp_path, edit) -> str:
    doc = _with_behaviours()
    edit(doc)
    with pytest.raises(WorldFileError) as info:
        load_world(write_doc(tmp_path, doc, "bad.yaml"))
    return str(info.value)


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (lambda d: d["waypoints"]["desk"].update(wait=-1), r"waypoints\.desk\.wait: must be >= 0"),
        (lambda d: d["waypoints"]["desk"].update(queue="yes"), r"desk\.queue: must be true or"),
        (lambda d: d["waypoints"]["door"].update(queue=True), r"waypoints\.door: a sink cannot"),
        (lambda d: d["waypoints"]["desk"].update(lane=1), r"waypoints\.desk\.lane: unknown key"),
        (lambda d: d["groups"][0].update(source=1), r"groups\[0\]\.source: must be true or"),
        (lambda d: d["groups"][2].update(source=True), r"groups\[2\]\.route: a source group"),
        (lambda d: d["attractions"][0].update(share=1.5), r"attractions\[0\]\.share: must be at"),
        (lambda d: d["attractions"][0].update(dwell=0), r"attractions\[0\]\.dwell: must be > 0"),
        (lambda d: d["attractions"][0].update(center=[20, 5]), r"attractions\[0\]\.center: outsi"),
        (lambda d: d["attractions"][0].pop("name"), r"attractions\[0\]\.name: missing"),
        (lambda d: d.update(attractions={}), r"attractions: must be a list"),
    ],
)
def test_bad_behaviours_are_refused_by_field(tmp_path, edit, expected):
    message = _error(tmp_path, edit)
    assert re.search(expected, message), message
