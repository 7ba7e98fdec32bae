"""The pedestrians' steering field around walls: directions run along passages, not across them."""

import numpy as np
import pytest
from helpers import room

from crowdnav_bench.sim.config import SimConfig
from crowdnav_bench.sim.navfield import _upwind_descent, desired_directions
from crowdnav_bench.sim.simulator import _static_parts
from crowdnav_bench.world.schema import Wall, Waypoint

TARGET = (0.8, 5.0)  # at the closed end of the corridor


def corridor_world():
    """A 10 m room; two walls make a corridor along x (y 4.3 to 5.7, closed at x = 0, open at
    x = 7): its free band, a pedestrian's radius off both walls, is 3 field cells wide."""
    walls = (Wall(((0.0, 4.3), (7.0, 4.3)), 0.2), Wall(((0.0, 5.7), (7.0, 5.7)), 0.2))
    return room(size=10.0, walls=walls, waypoints=(Waypoint("end", *TARGET, 0.5),))


@pytest.fixture(scope="module")
def field():
    crowd = SimConfig().crowd
    return _static_parts(corridor_world(), False, crowd.radius, crowd.navfield_resolution)[2]


def cell_centres(nav, xs, ys):
    out = []
    for x in xs:
        for y in ys:
            i, j = ((np.array([x, y]) - nav.origin) / nav.resolution).astype(int)
            out.append((x, y, i, j))
    return out


def test_every_free_corridor_cell_points_along_the_corridor_toward_its_end(field):
    inside = [
        (x, y, i, j)
        for x, y, i, j in cell_centres(field, np.arange(2.0, 6.9, 0.2), np.arange(4.5, 5.6, 0.1))
        if np.any(field.direction[0, i, j])
    ]
    assert len(inside) > 60  # the free band really is covered
    for x, y, i, j in inside:
        dx, dy = field.direction[0, i, j]
        # Toward the end, less than 45 degrees off the axis (it may lean to the centre line,
        # where the cost is lowest). Central differences gave (-0.02, +-1.00) here: across.
        assert dx < -abs(dy), f"at ({x:.1f}, {y:.1f}) the field points {dx:.2f}, {dy:.2f}"


def test_a_walker_following_the_field_reaches_the_corridor_end(field):
    """From outside, behind the corridor wall, by the field alone (no forces), at 1 m/s."""
    pos = np.array([[8.5, 2.0]])
    for _ in range(int(30 / 0.05)):
        d = desired_directions(
            pos, np.zeros(1, np.int64), field.targets, field.origin, field.resolution,
            field.visible, field.direction,
        )  # fmt: skip
        pos = pos + 0.05 * d
        if np.hypot(*(pos[0] - TARGET)) < 0.3:
            break
    assert np.hypot(*(pos[0] - TARGET)) < 0.3, f"stuck at {pos[0]}"


def test_walls_neither_attract_nor_repel_and_ties_give_no_preference():
    inf = np.inf
    cumulative = np.array(
        [
            [inf, inf, inf],
            [3.0, 2.0, 1.0],  # a passage along the second axis, walls on both sides
            [inf, inf, inf],
        ]
    )
    vec = _upwind_descent(cumulative)
    np.testing.assert_allclose(vec[1], [[0.0, 1.0], [0.0, 1.0], [0.0, 0.0]])
    assert not vec[0].any() and not vec[2].any()  # wall cells get no direction
    ridge = _upwind_descent(np.array([[1.0, 2.0, 1.0]]))
    np.testing.assert_allclose(ridge[0, 1], [0.0, 0.0])  # equal ways down: no preference
