"""Who caused a robot-pedestrian contact: the rule on constructed cases, measured by pymunk's
own contact callbacks, and the env carrying on after a pedestrian-caused contact."""

import math

import numpy as np
import pytest

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.eval.protocol import run_trial
from crowdnav_bench.sim.contacts import FRONT_SECTOR, STOPPED_SPEED, robot_at_fault
from crowdnav_bench.sim.physics import PhysicsWorld
from crowdnav_bench.world.geometry import StaticGeometry

DT = 0.025


def empty_geometry() -> StaticGeometry:
    return StaticGeometry(polygons=np.zeros((0, 4, 2)), discs=np.zeros((0, 3)))


def first_contacts(ped_xy, ped_vel, robot_speed, yaw=0.0, steps=200, robot_after=None):
    """Drive one pedestrian and the robot at constant velocities until they touch; the
    contacts recorded (``robot_after``: the robot's speed once touching, for pushing)."""
    world = PhysicsWorld(empty_geometry(), 0.2, 0.3, 80.0)
    world.set_pedestrians(np.array([ped_xy], dtype=float))
    world.place_robot(0.0, 0.0, yaw)
    heading = np.array([math.cos(yaw), math.sin(yaw)])
    seen = []
    speed = robot_speed
    for k in range(steps):
        world.time = (k + 1) * DT
        world.set_velocities(np.array([ped_vel], dtype=float), speed * heading)
        world.robot_body.angle = yaw
        world.space.step(DT)
        seen += world.contacts.pedestrian
        world.contacts.clear()
        if seen and robot_after is not None:
            speed = robot_after
    return seen


def test_parked_robot_run_into_from_behind_is_pedestrian_caused():
    contacts = first_contacts((-2.0, 0.0), (1.3, 0.0), robot_speed=0.0)
    assert len(contacts) == 1
    c = contacts[0]
    assert c.cause == "pedestrian"
    assert abs(abs(c.bearing) - math.pi) < 0.05
    assert c.robot_speed == 0.0 and c.pedestrian_closing == pytest.approx(1.3, abs=1e-6)


def test_parked_robot_run_into_from_the_side_is_pedestrian_caused():
    c = first_contacts((0.0, 2.0), (0.0, -1.3), robot_speed=0.0)[0]
    assert c.cause == "pedestrian"
    assert c.bearing == pytest.approx(math.pi / 2, abs=0.05)


def test_robot_driving_into_a_standing_pedestrian_is_robot_caused():
    c = first_contacts((2.0, 0.0), (0.0, 0.0), robot_speed=0.8)[0]
    assert c.cause == "robot"
    assert abs(c.bearing) < 0.05
    assert c.robot_closing == pytest.approx(0.8, abs=1e-6) and c.pedestrian_closing == 0.0


def test_head_on_with_both_moving_is_robot_caused():
    """The documented rule: ahead of the robot, a robot closing faster than STOPPED_SPEED is
    at fault whatever the pedestrian does, even one who closes faster."""
    c = first_contacts((3.0, 0.0), (-1.3, 0.0), robot_speed=0.4)[0]
    assert c.cause == "robot"
    assert c.pedestrian_closing > c.robot_closing > STOPPED_SPEED


def test_creeping_robot_run_into_head_on_is_pedestrian_caused():
    c = first_contacts((3.0, 0.0), (-1.3, 0.0), robot_speed=0.05)[0]
    assert c.cause == "pedestrian"


def test_moving_robot_run_into_from_behind_by_a_faster_pedestrian_is_pedestrian_caused():
    c = first_contacts((-2.0, 0.0), (1.5, 0.0), robot_speed=0.5)[0]
    assert c.cause == "pedestrian"
    assert c.robot_closing == pytest.approx(-0.5, abs=1e-6)


def test_moving_robot_cut_across_from_the_side_is_pedestrian_caused():
    c = first_contacts((0.6, 2.0), (0.0, -1.3), robot_speed=0.3)[0]
    assert abs(c.bearing) > FRONT_SECTOR
    assert c.pedestrian_closing > c.robot_closing > STOPPED_SPEED  # the robot was moving too
    assert c.cause == "pedestrian"


def test_a_robot_that_pushes_someone_leaning_on_it_turns_the_contact_robot_caused():
    contacts = first_contacts((2.0, 0.0), (-1.0, 0.0), robot_speed=0.0, robot_after=0.6)
    assert [c.cause for c in contacts] == ["pedestrian", "robot"]
    assert contacts[0].pedestrian == contacts[1].pedestrian == 0


@pytest.mark.parametrize(
    ("robot", "ped", "bearing", "fault"),
    [
        (0.0, 1.0, 0.0, False),  # parked, head-on
        (0.1, 0.0, 0.0, False),  # at the stopped threshold
        (0.11, 0.0, 0.0, True),  # just above it, ahead
        (0.5, 0.6, math.radians(60), False),  # beside, the pedestrian closes faster
        (0.5, 0.4, math.radians(60), True),  # beside, the robot closes faster
        (-0.3, 1.0, math.pi, False),  # retreating
    ],
)
def test_rule_table(robot, ped, bearing, fault):
    assert robot_at_fault(robot, ped, bearing) is fault


class Parked:
    name = "parked"
    control_period = 0.1
    debug: dict = {}

    def reset(self, env_info):
        pass

    def act(self, obs):
        return (0.0, 0.0)


def test_the_trial_goes_on_after_a_pedestrian_caused_contact():
    """People who ignore the robot walk into it where it stands: every contact is theirs, none
    ends the trial; the record counts them and the paper's success would have failed it."""
    env = CrowdNavEnv(
        "lobby", num_pedestrians=55, time_limit=60.0,
        sim_config={"crowd": {"robot_reaction": "invisible"}},
    )  # fmt: skip
    route = env.world.route
    obs, info = env.reset(seed=0, options={"start": (*route[0], 0.0), "goal": route[1]})
    record = run_trial(env, Parked(), obs, info, seed=0)
    assert record["outcome"] == "timeout"
    assert record["pedestrian_contacts"] >= 1
    assert all(c["cause"] == "pedestrian" for c in record["contacts"])
    assert record["pedestrian_contacts"] == len(record["contacts"])
    assert record["paper_success"] is False and record["success"] is False
    assert record["time"] == pytest.approx(60.0)
