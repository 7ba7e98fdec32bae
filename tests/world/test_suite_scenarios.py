"""The interaction suite's scenarios (docs/interaction_suite.md): each loads, its geometry is as
stated, its crowd does what its script says, and the schema fields it needs refuse bad values."""

import math

import numpy as np
import pytest
import yaml

from crowdnav_bench.envs.registration import SUITE_IDS
from crowdnav_bench.sim.config import SimConfig, replace_nested
from crowdnav_bench.sim.simulator import Simulator
from crowdnav_bench.world.geometry import signed_distance, static_geometry
from crowdnav_bench.world.loader import (
    BUILTIN_WORLDS,
    SUITE_SCENARIOS,
    builtin_world_path,
    load_world,
    parse_world,
    save_world,
)
from crowdnav_bench.world.schema import Interaction, Pose

ROBOT_RADIUS, PED_RADIUS = 0.2, 0.3


def crowd(name, peds=None, seconds=0.0, seed=0, robot_reaction="pedsim", robot=None):
    """A simulator of the scenario with the robot parked (at its start, or at ``robot``), run
    for ``seconds``; returns it and the positions at the start."""
    world = load_world(name)
    cfg = replace_nested(SimConfig(), crowd={"robot_reaction": robot_reaction})
    n = world.interaction.peds[-1] if peds is None else peds
    sim = Simulator(world, cfg, n)
    sim.reset(np.random.default_rng(seed), robot)
    start = sim.ped_pos.copy()
    for _ in range(round(seconds / cfg.control_period)):
        sim.step((0.0, 0.0))
    return sim, start


def clearance(name, *points):
    geometry = static_geometry(load_world(name))
    return signed_distance(geometry, np.array(points, dtype=float))


# ----------------------------------------------------------------------------- every scenario
@pytest.mark.parametrize("name", SUITE_SCENARIOS)
def test_each_scenario_loads_by_name_and_round_trips(name, tmp_path):
    world = load_world(name)
    assert world.name == name and name not in BUILTIN_WORLDS
    assert builtin_world_path(name).parent.name == "suite"
    assert isinstance(world.interaction, Interaction) and len(world.route) == 1
    peds = world.interaction.peds
    assert len(peds) == 3 and list(peds) == sorted(set(peds))
    assert load_world(save_world(world, tmp_path / f"{name}.yaml")) == world
    # Every density spawns (the spawner grows a small rectangle; nobody overlaps anyone).
    for n in peds:
        sim, start = crowd(name, n)
        assert len(start) == n
        if n > 1:
            gaps = np.hypot(*(start[:, None] - start[None]).transpose(2, 0, 1))
            assert gaps[~np.eye(n, dtype=bool)].min() > 2 * PED_RADIUS


def test_the_registered_default_crowd_is_each_scenarios_middle_density():
    assert [name for name, _ in SUITE_IDS.values()] == list(SUITE_SCENARIOS)
    for name, peds in SUITE_IDS.values():
        assert load_world(name).interaction.peds[1] == peds, name


# ----------------------------------------------------------------------------- geometry
def test_doorway_gap_is_the_stated_1_2_m():
    # the door's centre is 0.6 m from both jambs, its ends touch them, the wall is solid around
    centre, lower, upper, wall = clearance("doorway", (10, 4), (10, 3.4), (10, 4.6), (10, 2))
    assert centre == pytest.approx(0.6, abs=1e-9)
    assert lower == pytest.approx(0.0, abs=1e-9) and upper == pytest.approx(0.0, abs=1e-9)
    assert wall < 0


def test_narrow_corridor_is_2_m_and_blind_corner_corridors_2_5_m_wide():
    assert clearance("narrow_corridor", (8, 1.0))[0] == pytest.approx(1.0, abs=1e-9)
    east_west, north_south = clearance("blind_corner", (3, 1.25), (8.75, 6))
    assert east_west == north_south == pytest.approx(1.25, abs=1e-9)


def test_blind_corner_hides_the_oncoming_people_until_the_corner():
    sim, _ = crowd("blind_corner", 4)
    pose = sim.robot.pose
    alone = sim.lidar.scan(pose, np.zeros((0, 2)))
    assert np.array_equal(sim.lidar.scan(pose, sim.ped_pos), alone)  # nobody in sight at first
    seen = False
    for _ in range(100):  # within 10 s someone walks round into the corridor in view
        sim.step((0.0, 0.0))
        seen |= not np.array_equal(sim.lidar.scan(pose, sim.ped_pos), alone)
    assert seen


# ----------------------------------------------------------------------------- crowd scripts
def heading_ok(sim, direction, min_speed):
    """Everyone walks within 30 degrees of ``direction`` at ``min_speed`` or faster."""
    v = sim.ped_vel
    speed = np.hypot(*v.T)
    cos = (v @ np.asarray(direction, float)) / np.maximum(speed, 1e-9)
    return bool((speed > min_speed).all() and (cos > math.cos(math.radians(30))).all())


@pytest.mark.parametrize("name", ["frontal_approach", "narrow_corridor"])
def test_oncoming_people_walk_toward_the_robot_in_its_lane(name):
    sim, start = crowd(name, seconds=2.0, robot_reaction="invisible")
    robot = np.array(sim.robot.pose[:2])
    goal = np.array(load_world(name).route[0])
    assert (start[:, 0] > goal[0]).all()  # they start past the robot's goal
    assert (np.abs(start[:, 1] - robot[1]) < 1.6).all()  # in its lane
    assert heading_ok(sim, (-1.0, 0.0), 0.8)  # and walk at it, head on


def test_overtaking_group_walks_ahead_of_the_robot_at_its_scripted_slow_speed():
    sim, start = crowd("overtaking", seconds=3.0, robot_reaction="invisible")
    speeds = sim.crowd.state.desired_speed
    assert ((speeds >= 0.4) & (speeds <= 0.6)).all() and len(set(speeds)) == len(speeds)
    assert (start[:, 0] > sim.robot.x + 2.5).all()
    assert heading_ok(sim, (1.0, 0.0), 0.2)
    assert (np.hypot(*sim.ped_vel.T) < 0.7).all()  # slower than the robot's 1 m/s


def test_perpendicular_crossing_people_cross_the_path_from_the_right():
    sim, start = crowd("perpendicular_crossing", seconds=2.0, robot_reaction="invisible")
    assert (start[:, 1] < sim.robot.y - 6.5).all()
    assert heading_ok(sim, (0.0, 1.0), 0.8)
    for _ in range(100):
        sim.step((0.0, 0.0))
    assert (sim.ped_pos[:, 1] > sim.robot.y).all()  # within 12 s all have crossed it


def test_crossing_flow_keeps_flowing_both_ways():
    sim, start = crowd("crossing_flow", 16, robot_reaction="invisible", robot=Pose(1.5, 8.0))
    north = sim.crowd.state.group == 0
    assert (start[north, 1] < 6.0).all() and (start[~north, 1] > 10.0).all()
    crossed = {"north": 0, "south": 0}
    for _ in range(300):  # 30 s: longer than a trial
        before = sim.ped_pos[:, 1].copy()
        sim.step((0.0, 0.0))
        after = sim.ped_pos[:, 1]
        crossed["north"] += int(((before < 8) & (after >= 8) & north).sum())
        crossed["south"] += int(((before > 8) & (after <= 8) & ~north).sum())
    assert len(sim.ped_pos) == 16
    assert min(crossed.values()) > 8  # more than the 8 of each side: they came round again


def test_doorway_people_come_through_the_door():
    sim, start = crowd("doorway", 6, seconds=15.0, robot_reaction="invisible")
    assert (start[:, 0] > 16.5).all()
    assert (sim.ped_pos[:, 0] < 10.0).sum() >= 3


def test_standing_group_stays_put_in_the_robots_way():
    sim, start = crowd("standing_group", 10, seconds=15.0)
    assert (np.abs(start[:, 1] - sim.robot.y) < 2.5).all()
    assert np.hypot(*(sim.ped_pos - start).T).max() < 0.5
    assert np.hypot(*sim.ped_vel.T).max() < 0.3


def test_same_seed_same_crowd_and_scripted_ranges_drawn_per_seed():
    a, _ = crowd("overtaking", seed=4, seconds=1.0)
    b, _ = crowd("overtaking", seed=4, seconds=1.0)
    c, _ = crowd("overtaking", seed=5, seconds=1.0)
    assert np.array_equal(a.ped_pos, b.ped_pos)
    assert np.array_equal(a.crowd.state.desired_speed, b.crowd.state.desired_speed)
    assert not np.array_equal(a.crowd.state.desired_speed, c.crowd.state.desired_speed)


# ----------------------------------------------------------------------------- schema
def scenario_doc(**changes):
    doc = yaml.safe_load(builtin_world_path("overtaking").read_text())
    for key, value in changes.items():
        doc[key] = value
    return doc


@pytest.mark.parametrize(
    ("change", "where", "value"),
    [
        ({"interaction": {"peds": [3, 2], "time_limit": 30}}, "interaction.peds[1]", "2"),
        ({"interaction": {"peds": [1.5], "time_limit": 30}}, "interaction.peds[0]", "1.5"),
        ({"interaction": {"peds": [], "time_limit": 30}}, "interaction.peds", ""),
        ({"interaction": {"peds": [2], "time_limit": 0}}, "interaction.time_limit", "0"),
        ({"interaction": {"peds": [2], "time_limit": 900}}, "interaction.time_limit", "900"),
        ({"interaction": {"peds": [2]}}, "interaction.time_limit", ""),
        ({"interaction": {"peds": [2], "time_limit": 30, "trials": 5}}, "interaction.trials", ""),
        ({"route": [[18, 2], [10, 2]]}, "route", "[[18, 2], [10, 2]]"),
    ],
)
def test_bad_interaction_blocks_name_field_and_value(change, where, value):
    with pytest.raises(ValueError, match="overtaking") as err:
        parse_world(scenario_doc(**change), source="overtaking")
    assert f": {where}: " in str(err.value) and value in str(err.value)


@pytest.mark.parametrize("speed", [[0.6, 0.4], [0.0, 0.5], [0.5, 4.0], [0.5], "slow"])
def test_bad_group_speeds_name_field_and_value(speed):
    doc = scenario_doc()
    doc["groups"][0]["speed"] = speed
    with pytest.raises(ValueError, match=r"overtaking: groups\[0\]\.speed: ") as err:
        parse_world(doc, source="overtaking")
    assert repr(speed)[:4] in str(err.value)


def test_a_one_goal_route_is_refused_outside_an_interaction_scenario():
    doc = scenario_doc()
    del doc["interaction"]
    with pytest.raises(ValueError, match=r"route: needs at least 2 entries, has 1"):
        parse_world(doc, source="overtaking")
    doc["route"] = [[18.0, 2.0], [2.0, 2.0]]
    world = parse_world(doc, source="overtaking")  # a plain world with a slow group is fine
    assert world.interaction is None and world.groups[0].speed == (0.4, 0.6)
