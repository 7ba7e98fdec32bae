"""Pedestrian behaviour on constructed scenes: walking, passing, detours, re-routing."""

import numpy as np
from helpers import room

from crowdnav_bench.sim.config import REACTIONS, CrowdConfig, SimConfig
from crowdnav_bench.sim.simulator import Simulator
from crowdnav_bench.world.schema import BoxObstacle, PedestrianGroup, Pose, Wall, Waypoint


def run(sim: Simulator, steps: int, cmd=(0.0, 0.0)):
    trace = []
    for _ in range(steps):
        sim.step(cmd)
        trace.append(sim.ped_pos.copy())
    return np.asarray(trace)


def test_lone_pedestrian_walks_its_loop_at_its_desired_speed():
    world = room(
        waypoints=(Waypoint("a", 2.0, 8.0, 0.5), Waypoint("b", 8.0, 8.0, 0.5)),
        groups=(PedestrianGroup((2.0, 8.0), (0.0, 0.0), 1, ("b", "a")),),
        start=Pose(5.0, 2.0, 0.0),
    )
    sim = Simulator(world, SimConfig(), 1)
    sim.reset(np.random.default_rng(1))
    v0 = sim.crowd.state.desired_speed[0]
    trace = run(sim, 30)
    speed = np.linalg.norm(sim.ped_vel[0])
    assert abs(speed - v0) < 0.05 * v0
    # Walks toward b: x grows, y stays on the line.
    assert trace[-1, 0, 0] > trace[0, 0, 0] + 2.0
    assert np.all(np.abs(trace[:, 0, 1] - 8.0) < 0.05)
    run(sim, 200)
    assert sim.crowd.state.route_pos[0] in (0, 1)  # it cycled, still on its two-point route


def test_head_on_pedestrians_pass_without_overlap():
    world = room(
        waypoints=(Waypoint("w", 0.8, 5.0, 0.3), Waypoint("e", 9.2, 5.0, 0.3)),
        groups=(
            PedestrianGroup((2.0, 5.0), (0.0, 0.0), 1, ("e",)),
            PedestrianGroup((8.0, 5.0), (0.0, 0.0), 1, ("w",)),
        ),
        start=Pose(5.0, 1.0, 0.0),
    )
    sim = Simulator(world, SimConfig(), 2)
    sim.reset(np.random.default_rng(0))
    trace = run(sim, 60)
    gap = np.linalg.norm(trace[:, 0] - trace[:, 1], axis=1)
    assert gap.min() > 0.6 - 0.01  # discs never overlap
    assert trace[-1, 0, 0] > 6.0 and trace[-1, 1, 0] < 4.0  # they swapped sides
    assert np.abs(trace[:, :, 1] - 5.0).max() > 0.1  # by stepping aside, not through


def test_detour_around_a_wall_to_an_occluded_waypoint():
    # A wall splits the room up to y = 7; the waypoint is on the far side.
    world = room(
        walls=(Wall(((5.0, 0.0), (5.0, 7.0)), 0.2),),
        waypoints=(Waypoint("far", 8.0, 2.0, 0.5), Waypoint("home", 2.0, 2.0, 0.5)),
        groups=(PedestrianGroup((2.0, 2.0), (0.0, 0.0), 1, ("far", "home")),),
        start=Pose(8.0, 8.5, 0.0),
    )
    sim = Simulator(world, SimConfig(), 1)
    sim.reset(np.random.default_rng(0))
    trace = run(sim, 250)
    assert np.linalg.norm(trace[:, 0] - [8.0, 2.0], axis=1).min() < 0.6
    assert trace[:, 0, 1].max() > 7.0  # went round the end of the wall


def test_stuck_pedestrian_reroutes():
    # Waypoint "boxed" sits inside a closed box: unreachable, so the pedestrian must give up on it.
    world = room(
        obstacles=(BoxObstacle((7.0, 7.0), (2.0, 2.0)),),
        waypoints=(Waypoint("boxed", 7.0, 7.0, 0.2), Waypoint("open", 2.0, 2.0, 0.5)),
        groups=(PedestrianGroup((2.0, 5.0), (0.0, 0.0), 1, ("boxed", "open")),),
        start=Pose(9.0, 1.0, 0.0),
    )
    cfg = SimConfig(crowd=CrowdConfig(stuck_time=3.0))
    sim = Simulator(world, cfg, 1)
    sim.reset(np.random.default_rng(0))
    trace = run(sim, 150)
    assert np.linalg.norm(trace[:, 0] - [2.0, 2.0], axis=1).min() < 0.6  # it went to "open"


def test_each_reaction_level_gives_a_parked_robot_its_room():
    """One pedestrian walks a line 0.3 m from a parked robot's centre (their discs overlap on
    it): invisible walks into it, PEDSIM's agent force mostly steers round, attentive and wall
    never touch it."""
    world = room(
        waypoints=(Waypoint("w", 0.8, 5.0, 0.3),),
        groups=(PedestrianGroup((9.0, 5.0), (0.0, 0.0), 1, ("w",)),),
        start=Pose(5.0, 5.3, 0.0),
    )
    gaps = {}
    for level in REACTIONS:
        sim = Simulator(world, SimConfig(crowd=CrowdConfig(robot_reaction=level)), 1)
        sim.reset(np.random.default_rng(0))
        closest = np.inf
        for _ in range(60):
            sim.step((0.0, 0.0))
            closest = min(closest, sim.min_pedestrian_distance())
        gaps[level] = closest
    assert gaps["invisible"] < 0.0
    assert gaps["pedsim"] > gaps["invisible"] + 0.1
    assert gaps["attentive"] > 0.0 and gaps["wall"] > 0.0
