"""Robot contacts on constructed cases: pedestrians and static geometry counted apart."""

import numpy as np
from helpers import room

from crowdnav_bench.sim.config import CrowdConfig, RobotConfig, SimConfig
from crowdnav_bench.sim.simulator import Simulator
from crowdnav_bench.world.schema import BoxObstacle, PedestrianGroup, Pose, Wall, Waypoint


def drive(sim: Simulator, cmd, steps: int):
    events = [sim.step(cmd) for _ in range(steps)]
    return any(e.pedestrian_collision for e in events), any(e.static_collision for e in events)


def test_head_on_pedestrian_is_the_robots_collision():
    # One pedestrian who ignores the robot walks from (8, 5) toward a waypoint behind it, and
    # the robot drives at them.
    world = room(
        waypoints=(Waypoint("west", 0.8, 5.0, 0.3),),
        groups=(PedestrianGroup((8.0, 5.0), (0.0, 0.0), 1, ("west",)),),
        start=Pose(2.0, 5.0, 0.0),
    )
    cfg = SimConfig(crowd=CrowdConfig(robot_reaction="invisible"))
    sim = Simulator(world, cfg, num_pedestrians=1)
    sim.reset(np.random.default_rng(0))
    ped, static = drive(sim, (1.0, 0.0), 40)
    assert ped and not static


def test_grazing_a_wall_corner():
    # An inner wall ends at (5, 5) (its box reaches 5.1 in x, 5.1 in y); the robot passes the
    # corner moving along y = 5.1 + 0.2 + gap.
    wall = Wall(((5.0, 2.0), (5.0, 5.0)), 0.2)
    for gap, expected in ((0.03, False), (-0.03, True)):
        world = room(walls=(wall,), start=Pose(3.0, 5.3 + gap, 0.0))
        sim = Simulator(world, SimConfig(), num_pedestrians=0)
        sim.reset(np.random.default_rng(0))
        ped, static = drive(sim, (1.0, 0.0), 60)
        assert not ped
        assert static is expected, f"gap {gap}"


def test_fast_robot_into_thin_wall_is_caught_between_substeps():
    # At 60 m/s the robot moves 1.5 m per substep: substep positions x = 3.5, 5.0, 6.5 never
    # overlap the 0.02 m wall at x = 6, so only the swept test can see the crossing.
    thin = Wall(((6.0, 1.0), (6.0, 9.0)), 0.02)
    fast = SimConfig(robot=RobotConfig(v_max=60.0, accel_max=1e6))
    sim = Simulator(room(walls=(thin,), start=Pose(2.0, 5.0, 0.0)), fast, num_pedestrians=0)
    sim.reset(np.random.default_rng(0))
    ev = sim.step((60.0, 0.0))
    assert sim.robot.x > 6.0  # it did pass through
    assert ev.static_collision and not ev.pedestrian_collision


def test_obstacle_contact_and_free_driving():
    box = BoxObstacle((5.0, 5.0), (1.0, 1.0))
    sim = Simulator(room(obstacles=(box,), start=Pose(2.0, 5.0, 0.0)), SimConfig(), 0)
    sim.reset(np.random.default_rng(0))
    assert drive(sim, (1.0, 0.0), 50) == (False, True)
    sim2 = Simulator(room(obstacles=(box,), start=Pose(2.0, 2.0, 0.0)), SimConfig(), 0)
    sim2.reset(np.random.default_rng(0))
    assert drive(sim2, (1.0, 0.0), 50) == (False, False)
    assert sim2.robot.x > 6.0
