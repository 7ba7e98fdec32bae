"""The pymunk world: static walls/obstacles, dynamic pedestrian discs, a kinematic robot disc.

pymunk integrates the pedestrians (their velocities come from the social-force model) and
resolves every contact, so people never overlap walls or each other. Robot contacts are
recorded by collision handlers, pedestrians and static geometry apart; each pedestrian contact is
measured and attributed (robot- or pedestrian-caused, `contacts`) at its first substep. Because a
kinematic body can pass a thin wall between two substeps when driven fast, the robot's motion over
each substep is also swept against the static edges.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np
import pymunk
import pymunk.batch as pb

from crowdnav_bench.sim.contacts import PEDESTRIAN as PEDESTRIAN_CAUSED
from crowdnav_bench.sim.contacts import Contact, measure_contact
from crowdnav_bench.sim.social_force import EdgeGrid
from crowdnav_bench.world.geometry import StaticGeometry

ROBOT, PEDESTRIAN, STATIC = 1, 2, 3
# s apart after which touching the same pedestrian again is a new contact; shorter gaps are one
# contact (someone squeezed past the robot's disc parts from it and touches again many times).
REJOIN_TIME = 1.0
_STATE = pb.BodyFields.POSITION | pb.BodyFields.VELOCITY


@dataclass
class Contacts:
    """Robot contacts seen since the last `clear()`: pedestrian contacts that began (or turned
    robot-caused) in that time, in the order pymunk reported them, and any static touch."""

    pedestrian: list[Contact] = field(default_factory=list)
    static: bool = False

    def clear(self) -> None:
        self.pedestrian = []
        self.static = False


class PhysicsWorld:
    def __init__(self, geometry: StaticGeometry, robot_radius: float, ped_radius: float, mass):
        self.space = pymunk.Space()
        self.space.iterations = 10
        self.space.collision_slop = 0.005  # pymunk allows 0.1 m of overlap by default
        static = self.space.static_body
        for quad in geometry.polygons:
            shape = pymunk.Poly(static, [tuple(p) for p in quad])
            shape.collision_type = STATIC
            shape.friction = 0.0
            self.space.add(shape)
        for cx, cy, r in geometry.discs:
            shape = pymunk.Circle(static, float(r), (float(cx), float(cy)))
            shape.collision_type = STATIC
            self.space.add(shape)
        self.robot_body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.robot_shape = pymunk.Circle(self.robot_body, robot_radius)
        self.robot_shape.collision_type = ROBOT
        self.space.add(self.robot_body, self.robot_shape)
        self.ped_radius = ped_radius
        self.ped_mass = mass
        self.ped_bodies: list[pymunk.Body] = []
        self._ped_shapes: list[pymunk.Circle] = []
        self._scratch = pymunk.Space()  # no shapes, no gravity: clears reused bodies' bias
        self.contacts = Contacts()
        self.time = 0.0  # simulated time at the end of the substep being stepped (the caller's)
        self._ped_index: dict[pymunk.Shape, int] = {}
        self._touching: dict[int, str] = {}  # pedestrian -> cause of its ongoing contact
        self._parted: dict[int, tuple[float, str]] = {}  # pedestrian -> (time apart, cause)
        self.space.on_collision(
            ROBOT, PEDESTRIAN, begin=self._begin_pedestrian, pre_solve=self._press_pedestrian,
            separate=self._leave_pedestrian,
        )  # fmt: skip
        self.space.on_collision(ROBOT, STATIC, pre_solve=self._touch_static)
        # Reused, never made per call: pymunk (7.4) never frees a Buffer's C arrays, so a new
        # Buffer per crowd update leaked ~160 bytes each (~11 MB per simulated hour).
        self._buffer = pb.Buffer()
        self._update = pb.Buffer()
        self._rows: np.ndarray | None = None  # batch row of [robot, ped 0, ped 1, ...]

    # Callbacks run inside space.step after the positions moved and before any contact impulse,
    # so the velocities read here are the ones that brought the bodies together.
    def _measure(self, arbiter) -> Contact:
        ped_shape = arbiter.shapes[1]
        robot, ped = self.robot_body, ped_shape.body
        return measure_contact(
            self._ped_index[ped_shape], self.time, tuple(robot.position), robot.angle,
            tuple(robot.velocity), tuple(ped.position), tuple(ped.velocity),
            self.robot_shape.radius,
        )  # fmt: skip

    def _begin_pedestrian(self, arbiter, space, data) -> None:
        index = self._ped_index[arbiter.shapes[1]]
        parted = self._parted.pop(index, None)
        if parted is not None and self.time - parted[0] <= REJOIN_TIME:
            self._touching[index] = parted[1]  # the same contact, after a flicker apart
            return
        contact = self._measure(arbiter)
        self._touching[index] = contact.cause
        self.contacts.pedestrian.append(contact)

    def _press_pedestrian(self, arbiter, space, data) -> None:
        index = self._ped_index[arbiter.shapes[1]]
        if self._touching.get(index) != PEDESTRIAN_CAUSED:
            return  # robot-caused already, or begun in this same substep
        contact = self._measure(arbiter)
        if contact.cause != PEDESTRIAN_CAUSED:  # the robot now drives into them
            self._touching[index] = contact.cause
            self.contacts.pedestrian.append(contact)

    def _leave_pedestrian(self, arbiter, space, data) -> None:
        index = self._ped_index.get(arbiter.shapes[1], -1)
        cause = self._touching.pop(index, None)
        if cause is not None:
            self._parted[index] = (self.time, cause)

    def _touch_static(self, arbiter, space, data) -> None:
        self.contacts.static = True
        arbiter.process_collision = False  # a kinematic body cannot be pushed back anyway

    def set_pedestrians(self, positions: np.ndarray) -> None:
        """Replace the crowd by discs at `positions` (N, 2), at rest.

        The previous crowd's bodies are removed and, as many as are needed, added again with
        a new body's state (at rest, angle 0, no force) rather than rebuilt: the space then
        holds exactly what fresh bodies would give it (Chipmunk numbers a shape when it is
        added, and the bodies go back in the same order), for a fifth of the cost.
        """
        old = list(zip(self.ped_bodies, self._ped_shapes, strict=True))
        for body, shape in old:
            self.space.remove(body, shape)
        if old:
            # The solver leaves a bias velocity on bodies in contact, used and zeroed by the next
            # position update; a fresh body has none. A step of an empty space zeroes it (the
            # position and velocity it moves are set again below).
            bodies = [body for body, _ in old]
            self._scratch.add(*bodies)
            self._scratch.step(1e-3)
            self._scratch.remove(*bodies)
        self.ped_bodies = []
        self._ped_shapes = []
        self._ped_index = {}
        self._touching = {}
        self._parted = {}
        moment = pymunk.moment_for_circle(self.ped_mass, 0.0, self.ped_radius)
        for k, (x, y) in enumerate(positions):
            if k < len(old):
                body, shape = old[k]
                body.angle = 0.0
                body.velocity = (0.0, 0.0)
                body.angular_velocity = 0.0
                body.force = (0.0, 0.0)
                body.torque = 0.0
            else:
                body = pymunk.Body(self.ped_mass, moment)
                shape = pymunk.Circle(body, self.ped_radius)
                shape.collision_type = PEDESTRIAN
                shape.friction = 0.0
            body.position = (float(x), float(y))
            self.space.add(body, shape)
            self._ped_index[shape] = len(self.ped_bodies)
            self.ped_bodies.append(body)
            self._ped_shapes.append(shape)
        self._map_rows()

    def _map_rows(self) -> None:
        self._buffer.clear()
        pb.get_space_bodies(self.space, pb.BodyFields.BODY_ID, self._buffer)
        ids = np.frombuffer(self._buffer.int_buf(), dtype=np.uintp).copy()
        row_of = {int(body_id): row for row, body_id in enumerate(ids)}
        wanted = [self.robot_body.id] + [b.id for b in self.ped_bodies]
        self._rows = np.array([row_of[i] for i in wanted], dtype=np.int64)
        self._num_rows = len(ids)
        self._table = np.zeros((self._num_rows, 2))
        # Rows in order (pymunk lists bodies as they were added): slices instead of fancy indexing.
        self._robot_row = first = int(self._rows[0])
        in_order = np.array_equal(self._rows, np.arange(first, first + len(self._rows)))
        self._ped_rows = slice(first + 1, first + len(self._rows)) if in_order else self._rows[1:]

    def move_pedestrians(self, indices: np.ndarray, positions: np.ndarray) -> None:
        """Teleport some pedestrians (people re-entering at a spawn area), at rest."""
        for i, (x, y) in zip(indices, positions, strict=True):
            body = self.ped_bodies[int(i)]
            body.position = (float(x), float(y))
            body.velocity = (0.0, 0.0)
            self.space.reindex_shapes_for_body(body)

    def place_robot(self, x: float, y: float, yaw: float) -> None:
        self.robot_body.position = (x, y)
        self.robot_body.angle = yaw
        self.robot_body.velocity = (0.0, 0.0)
        self.robot_body.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(self.robot_body)

    def pedestrian_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities (N, 2) of the pedestrians, straight from pymunk."""
        self._buffer.clear()
        pb.get_space_bodies(self.space, _STATE, self._buffer)
        rows = np.frombuffer(self._buffer.float_buf(), dtype=np.float64).reshape(-1, 4)
        state = rows[self._ped_rows]
        return state[:, :2].copy(), state[:, 2:].copy()

    def set_velocities(self, ped_velocity: np.ndarray, robot_velocity) -> None:
        """Write the robot's and every pedestrian's velocity in one batch call."""
        table = self._table  # every row is rewritten: _rows covers the robot and all people
        table[self._robot_row] = robot_velocity
        table[self._ped_rows] = ped_velocity
        self._update.set_float_buf(table.tobytes())
        pb.set_space_bodies(self.space, pb.BodyFields.VELOCITY, self._update)


@numba.njit(cache=True)
def swept_hits_static(
    x0, y0, x1, y1, radius, grid_origin, cell_size, nx, ny, starts, indices, edges, discs
):
    """Whether a disc of `radius` moving from (x0, y0) to (x1, y1) touches any static surface."""
    mx, my = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    cx = min(max(int((mx - grid_origin[0]) / cell_size), 0), nx - 1)
    cy = min(max(int((my - grid_origin[1]) / cell_size), 0), ny - 1)
    cell = cx * ny + cy
    for k in range(starts[cell], starts[cell + 1]):
        e = indices[k]
        if _segment_distance(x0, y0, x1, y1, edges[e, 0], edges[e, 1], edges[e, 2],
                             edges[e, 3]) < radius:  # fmt: skip
            return True
    for k in range(discs.shape[0]):
        d = _point_segment(discs[k, 0], discs[k, 1], x0, y0, x1, y1)
        if d < radius + discs[k, 2]:
            return True
    return False


@numba.njit(cache=True)
def _point_segment(px, py, ax, ay, bx, by):
    abx, aby = bx - ax, by - ay
    denom = abx * abx + aby * aby
    t = 0.0 if denom < 1e-18 else ((px - ax) * abx + (py - ay) * aby) / denom
    t = min(max(t, 0.0), 1.0)
    return math.hypot(px - ax - t * abx, py - ay - t * aby)


@numba.njit(cache=True)
def _segment_distance(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between segments AB and CD (zero when they cross)."""
    d1x, d1y, d2x, d2y = bx - ax, by - ay, dx - cx, dy - cy
    den = d1x * d2y - d1y * d2x
    if abs(den) > 1e-18:
        t = ((cx - ax) * d2y - (cy - ay) * d2x) / den
        u = ((cx - ax) * d1y - (cy - ay) * d1x) / den
        if 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0:
            return 0.0
    return min(
        _point_segment(ax, ay, cx, cy, dx, dy),
        _point_segment(bx, by, cx, cy, dx, dy),
        _point_segment(cx, cy, ax, ay, bx, by),
        _point_segment(dx, dy, ax, ay, bx, by),
    )


def robot_sweep_hits(grid: EdgeGrid, p0, p1, radius: float) -> bool:
    return bool(
        swept_hits_static(
            float(p0[0]), float(p0[1]), float(p1[0]), float(p1[1]), radius,
            grid.origin, grid.cell_size, grid.shape[0], grid.shape[1], grid.starts,
            grid.indices, grid.edges, grid.discs,
        )
    )  # fmt: skip
