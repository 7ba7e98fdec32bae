"""Read the elements of a PEDSIM scenario XML file into plain records (in metres).

`pedsim.import_pedsim` turns the records into a `World`; this module only parses and checks.
The format is pedsim_ros' (its scenario reader, as of 2024): ``<obstacle x1 y1 x2 y2>`` wall
segments, ``<waypoint id x y r b>`` (``b``: 0 simple, 1 source, 2 sink), ``<queue id x y
direction>``, ``<attraction id x y width height strength>``, and agent clusters ``<agent x y n dx dy
type>`` / ``<source ...>`` with ``<addwaypoint id>`` / ``<addqueue id>`` children. Two obstacle
forms that no pedsim_ros reader defines are accepted as well, written in the format's own
conventions: ``<rectangle x y width height angle>`` (centre and size like ``<attraction>``,
angle in degrees like ``<queue direction>``; or corners ``x1 y1 x2 y2``) and
``<circle x y r>``. Every length is multiplied by the scale: the `scale` argument, else the root
element's ``scale`` attribute (an extension pedsim_ros ignores), else 1.

The file is parsed with xml.etree after refusing any DOCTYPE or ENTITY declaration, which closes
the entity-expansion and external-entity attacks that plain expat would otherwise allow.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from crowdnav_bench.world.errors import MAX_MAGNITUDE, WorldFileError

ROOTS = ("scenario", "welcome")  # pedsim_ros accepts either as the document element
BEHAVIOURS = {0: "simple", 1: "source", 2: "sink"}  # a waypoint's `b`
_ELEMENTS = (
    "obstacle", "rectangle", "circle", "waypoint", "queue", "attraction", "agent", "source",
    "addwaypoint", "addqueue",
)  # fmt: skip
_DANGEROUS = re.compile(rb"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)


@dataclass
class Scenario:
    """What a scenario file holds, lengths already scaled to metres."""

    scale: float
    segments: list[tuple[float, float, float, float]] = field(default_factory=list)
    # boxes: cx, cy, width, height, yaw
    boxes: list[tuple[float, float, float, float, float]] = field(default_factory=list)
    discs: list[tuple[float, float, float]] = field(default_factory=list)
    waypoints: dict[str, dict[str, Any]] = field(default_factory=dict)  # id -> x y r b queue
    agents: list[dict[str, Any]] = field(default_factory=list)
    attractions: list[dict[str, Any]] = field(default_factory=list)


def read_scenario(path: Path, scale: float | None, default_radius: float) -> Scenario:
    """Parse `path`; waypoints without ``r`` get `default_radius` (metres, not scaled)."""
    source = str(path)
    root = _parse_xml(path)
    if scale is None:
        scale = _number(root, root.tag, "scale", source, 1.0)
    if not (math.isfinite(scale) and scale > 0):
        raise WorldFileError(source, "scale", "must be a finite number > 0", scale)
    reader = _Reader(source, scale, default_radius)
    counts: dict[str, int] = {}
    for el in root:
        if not isinstance(el.tag, str):
            continue  # comments and processing instructions
        counts[el.tag] = counts.get(el.tag, 0) + 1
        reader.element(el, f"{el.tag}[{counts[el.tag] - 1}]")
    reader.check_routes()
    return reader.scenario


def _parse_xml(path: Path) -> ET.Element:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise WorldFileError(str(path), "", f"cannot read file: {exc}") from None
    if _DANGEROUS.search(raw):
        raise WorldFileError(str(path), "", "DOCTYPE/ENTITY declarations are not allowed")
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as exc:
        raise WorldFileError(str(path), "", f"not well-formed XML: {exc}") from None
    except LookupError as exc:  # the XML declaration names an encoding Python does not know
        raise WorldFileError(str(path), "", f"cannot decode XML: {exc}") from None
    if root.tag not in ROOTS:
        raise WorldFileError(str(path), root.tag, "root element must be <scenario>")
    return root


def _number(el: ET.Element, where: str, key: str, source: str, default: float | None = None):
    raw = el.get(key)
    if raw is None:
        if default is not None:
            return default
        raise WorldFileError(source, f"{where}@{key}", "missing attribute")
    try:
        value = float(raw)
    except ValueError:
        raise WorldFileError(source, f"{where}@{key}", "not a number", raw) from None
    if not math.isfinite(value):
        raise WorldFileError(source, f"{where}@{key}", "must be finite", raw)
    if abs(value) > MAX_MAGNITUDE:
        raise WorldFileError(
            source, f"{where}@{key}", f"must be at most {MAX_MAGNITUDE:g} in magnitude", raw
        )
    return value


class _Reader:
    def __init__(self, source: str, scale: float, default_radius: float) -> None:
        self.source, self.scale, self.default_radius = source, scale, default_radius
        self.scenario = Scenario(scale=scale)

    def fail(self, where: str, problem: str, value: Any = None) -> WorldFileError:
        return WorldFileError(self.source, where, problem, value)

    def num(self, el: ET.Element, where: str, key: str, default: float | None = None) -> float:
        return _number(el, where, key, self.source, default)

    def length(self, el: ET.Element, where: str, key: str, default: float | None = None):
        """A length attribute times the scale; a missing one is `default` (already metres)."""
        if default is not None and key not in el.attrib:
            return default
        return self.num(el, where, key) * self.scale

    def positive(self, el: ET.Element, where: str, key: str, default: float | None = None):
        value = self.length(el, where, key, default)
        if value <= 0:
            raise self.fail(f"{where}@{key}", "must be > 0", el.get(key))
        return value

    def element(self, el: ET.Element, where: str) -> None:
        if el.tag == "welcome":
            return  # pedsim_ros reads it and does nothing
        if el.tag not in _ELEMENTS:
            raise self.fail(where, "unknown element", el.tag)
        getattr(self, f"_{el.tag}")(el, where)

    # ------------------------------------------------------------------ static shapes
    def _obstacle(self, el: ET.Element, where: str) -> None:
        seg = tuple(self.length(el, where, k) for k in ("x1", "y1", "x2", "y2"))
        if math.dist(seg[:2], seg[2:]) < 1e-6:
            raise self.fail(where, "zero-length obstacle segment", el.attrib)
        self.scenario.segments.append(seg)  # type: ignore[arg-type]

    def _rectangle(self, el: ET.Element, where: str) -> None:
        corners = [k for k in ("x1", "y1", "x2", "y2") if k in el.attrib]
        if corners:
            if len(corners) < 4 or any(k in el.attrib for k in ("x", "y", "width", "height")):
                raise self.fail(where, "give x1 y1 x2 y2, or x y width height (angle)", el.attrib)
            x1, y1, x2, y2 = (self.length(el, where, k) for k in ("x1", "y1", "x2", "y2"))
            if abs(x2 - x1) < 1e-6 or abs(y2 - y1) < 1e-6:
                raise self.fail(where, "zero-area rectangle", el.attrib)
            box = ((x1 + x2) / 2, (y1 + y2) / 2, abs(x2 - x1), abs(y2 - y1), 0.0)
        else:
            box = (
                self.length(el, where, "x"),
                self.length(el, where, "y"),
                self.positive(el, where, "width"),
                self.positive(el, where, "height"),
                math.radians(self.num(el, where, "angle", 0.0)),
            )
        self.scenario.boxes.append(box)

    def _circle(self, el: ET.Element, where: str) -> None:
        key = "radius" if "radius" in el.attrib and "r" not in el.attrib else "r"
        disc = (self.length(el, where, "x"), self.length(el, where, "y"))
        self.scenario.discs.append((*disc, self.positive(el, where, key)))

    # ------------------------------------------------------------------ pedestrians
    def _waypoint(self, el: ET.Element, where: str, queue: bool = False) -> None:
        wid = el.get("id")
        if not wid:
            raise self.fail(f"{where}@id", "missing or empty id")
        if wid in self.scenario.waypoints:
            raise self.fail(f"{where}@id", "duplicate waypoint id", wid)
        b = self.num(el, where, "b", 0.0)
        if b not in BEHAVIOURS:
            raise self.fail(f"{where}@b", "must be 0 (simple), 1 (source) or 2 (sink)", el.get("b"))
        self.scenario.waypoints[wid] = {
            "x": self.length(el, where, "x"),
            "y": self.length(el, where, "y"),
            "r": self.positive(el, where, "r", self.default_radius),
            "b": BEHAVIOURS[int(b)],
            "queue": queue,
        }

    def _queue(self, el: ET.Element, where: str) -> None:
        if "b" in el.attrib:
            raise self.fail(f"{where}@b", "a queue has no waypoint behaviour", el.get("b"))
        self._waypoint(el, where, queue=True)  # `direction` (how the line is laid out) unused

    def _attraction(self, el: ET.Element, where: str) -> None:
        strength = self.num(el, where, "strength", 0.0)  # pedsim_ros reads a missing one as 0
        if strength < 0:
            raise self.fail(f"{where}@strength", "must be >= 0", el.get("strength"))
        self.scenario.attractions.append({
            "id": el.get("id") or where,
            "x": self.length(el, where, "x"),
            "y": self.length(el, where, "y"),
            "width": self.positive(el, where, "width"),
            "height": self.positive(el, where, "height"),
            "strength": strength,
        })  # fmt: skip

    def _agent(self, el: ET.Element, where: str, source: bool = False) -> None:
        agent: dict[str, Any] = {
            "x": self.length(el, where, "x"),
            "y": self.length(el, where, "y"),
            "n": self.num(el, where, "n"),
            "dx": self.length(el, where, "dx", 0.0),
            "dy": self.length(el, where, "dy", 0.0),
            "type": int(self.num(el, where, "type", 0.0)),
            "source": source,
            "where": where,
            "route": [],
        }
        if agent["type"] != 2 and agent["n"] <= 0:
            raise self.fail(f"{where}@n", "a pedestrian cluster needs n > 0", el.get("n"))
        for key in ("dx", "dy"):
            if agent[key] < 0:
                raise self.fail(f"{where}@{key}", "must be >= 0", el.get(key))
        counts: dict[str, int] = {}
        for child in el:
            if not isinstance(child.tag, str):
                continue
            counts[child.tag] = counts.get(child.tag, 0) + 1
            at = f"{where}/{child.tag}[{counts[child.tag] - 1}]"
            if child.tag not in ("addwaypoint", "addqueue"):
                raise self.fail(at, "unknown element", child.tag)
            if not child.get("id"):
                raise self.fail(f"{at}@id", "missing or empty id")
            agent["route"].append((child.get("id"), child.tag == "addqueue", at))
        self.scenario.agents.append(agent)

    def _source(self, el: ET.Element, where: str) -> None:
        self._agent(el, where, source=True)

    def _addwaypoint(self, el: ET.Element, where: str) -> None:
        raise self.fail(where, "outside an <agent> or <source> element")

    _addqueue = _addwaypoint

    def check_routes(self) -> None:
        """Every route entry names a waypoint or queue (``addqueue`` a queue); ids only after."""
        waypoints = self.scenario.waypoints
        for agent in self.scenario.agents:
            route = []
            for wid, wants_queue, at in agent["route"]:
                if wid not in waypoints:
                    raise self.fail(f"{at}@id", "unknown waypoint or queue id", wid)
                if wants_queue and not waypoints[wid]["queue"]:
                    raise self.fail(f"{at}@id", "names a waypoint, not a queue", wid)
                route.append(wid)
            agent["route"] = route
