"""The field's metric set (crowdnav_bench.eval.social_metrics) on constructed trajectories."""

import math

import numpy as np
import pytest

from crowdnav_bench.eval import RunSpec, iter_run
from crowdnav_bench.eval.metrics import run_summary
from crowdnav_bench.eval.social_metrics import (
    Crowd,
    SocialMeter,
    StaticClearance,
    social_summary,
    time_to_collision,
)
from crowdnav_bench.world.geometry import signed_distance, static_geometry

DT = 0.1
R_ROBOT, R_PED = 0.2, 0.3


def meter(start=(0.0, 0.0), goal=(10.0, 0.0), reference=10.0, clearance=None, crowd=None):
    return SocialMeter(start, goal, DT, reference, R_ROBOT, R_PED, 0.5, clearance, crowd)


def straight(m, speed, steps, start=(0.0, 0.0), crowd_at=None):
    for k in range(1, steps + 1):
        x = start[0] + speed * DT * k
        m.step((x, start[1]), None if crowd_at is None else crowd_at(k))
    return m


def one_person(pos, vel=(0.0, 0.0), target=(100.0, 0.0), speed=1.0, waypoint=0, walking=True):
    return Crowd(np.array([pos], float), np.array([vel], float), np.array([waypoint]),
                 np.array([target], float), np.array([speed]), np.array([walking]))  # fmt: skip


def test_a_straight_run_at_constant_speed_has_no_jerk_and_a_known_spl():
    m = straight(meter(reference=8.0), 0.5, 100)  # 5 m in 10 s, then it succeeds
    rec = m.record(True, 5.0)
    assert rec["spl"] == 1.0  # shorter than the reference (goal tolerance): capped at 1
    assert m.record(True, 10.0)["spl"] == 0.8  # 8 m reference over 10 m driven
    assert m.record(False, 5.0)["spl"] == 0.0
    assert rec["mean_acceleration"] == pytest.approx(0.0, abs=1e-9)
    assert rec["max_jerk"] == pytest.approx(0.0, abs=1e-9)
    assert rec["stalled_time"] == 0.0 and rec["progress_failures"] == 0
    assert rec["min_time_to_collision"] is None and rec["intimate_zone_time"] == 0.0


def test_acceleration_and_jerk_are_finite_differences_of_the_driven_velocity():
    m = meter()
    x, v = 0.0, 0.0
    for _ in range(20):  # constant 1 m/s^2 from rest: |a| = 1 throughout, no jerk after
        v += 1.0 * DT
        x += v * DT
        m.step((x, 0.0))
    rec = m.record(False, x)
    assert rec["mean_acceleration"] == pytest.approx(1.0) and rec["max_acceleration"] == (
        pytest.approx(1.0)
    )
    assert rec["max_jerk"] == pytest.approx(0.0, abs=1e-6)
    m = meter()  # 0.5 m/s, then a stop: one step of -5 m/s^2, jerk 50 then 50 m/s^3
    for xy in [(0.05, 0), (0.10, 0), (0.15, 0), (0.15, 0), (0.15, 0)]:
        m.step(xy)
    rec = m.record(False, 0.15)
    assert rec["max_acceleration"] == pytest.approx(5.0)
    assert rec["mean_acceleration"] == pytest.approx(5.0 / 4)  # four differences, one nonzero
    assert rec["max_jerk"] == pytest.approx(50.0) and rec["mean_jerk"] == pytest.approx(100 / 3)


def test_stalled_time_and_failure_to_progress():
    m = straight(meter(), 0.5, 30)  # 3 s driving, 1.5 m
    for _ in range(70):  # then 7 s parked: stalled
        m.step(m.prev)
    rec = m.record(False, 1.5)
    assert rec["stalled_time"] == pytest.approx(7.0)
    # Windows of 5 s: 0-5 s made 1.5 m (progress), 5-10 s none: one failure.
    assert rec["progress_failures"] == 1
    m = straight(meter(), 0.01, 100)  # 1 cm/s: 5 cm per window, below the 0.1 m of progress
    rec = m.record(False, 0.1)
    assert rec["progress_failures"] == 2 and rec["stalled_time"] == pytest.approx(10.0)
    m = meter(goal=(0.3, 0.0))  # parked inside the goal tolerance: not stalled
    m.step((0.0, 0.0))
    assert m.record(True, 0.0)["stalled_time"] == 0.0


def test_a_scripted_pass_at_a_known_distance_gives_the_zone_times():
    # The robot drives along y = 0 at 1 m/s from x = -10 to 10; a person stands at (0, 1.0):
    # the gap is sqrt(x^2 + 1) - 0.5, below 0.45 m never (it is 0.5 at best), below 1.2 m for
    # |x| < sqrt(1.7^2 - 1), below 3.6 m for |x| < sqrt(4.1^2 - 1).
    person = one_person((0.0, 1.0), walking=False)
    m = meter(start=(-10.0, 0.0))
    straight(m, 1.0, 200, start=(-10.0, 0.0), crowd_at=lambda k: person)
    rec = m.record(False, 20.0)
    xs = -10.0 + 0.1 * np.arange(1, 201)
    gap = np.sqrt(xs**2 + 1.0) - 0.5
    assert rec["intimate_zone_time"] == 0.0
    assert rec["personal_zone_time"] == pytest.approx(0.1 * np.sum(gap < 1.2))
    assert rec["social_zone_time"] == pytest.approx(0.1 * np.sum((gap >= 1.2) & (gap < 3.6)))
    assert rec["personal_zone_time"] == pytest.approx(2 * math.sqrt(1.7**2 - 1), abs=0.1)
    assert rec["social_zone_time"] == pytest.approx(
        2 * (math.sqrt(4.1**2 - 1) - math.sqrt(1.7**2 - 1)), abs=0.1
    )
    # Someone 0.3 m off the robot's disc for 1 s: intimate.
    m = meter()
    for _ in range(10):
        m.step((0.0, 0.0), one_person((0.8, 0.0), walking=False))
    assert m.record(False, 0.0)["intimate_zone_time"] == pytest.approx(1.0)


def test_time_to_collision_of_constant_velocity_discs():
    rel = np.array([[5.0, 0.0], [5.0, 0.0], [5.0, 3.0], [0.3, 0.0], [5.0, 0.0]])
    vel = np.array([[-1.0, 0.0], [1.0, 0.0], [-1.0, 0.0], [0.0, 0.0], [-2.0, 0.0]])
    t = time_to_collision(rel, vel, 0.5)
    assert t[0] == pytest.approx(4.5)  # closing at 1 m/s from 4.5 m apart edge to edge
    assert math.isinf(t[1])  # moving apart
    assert math.isinf(t[2])  # passes 3 m off
    assert t[3] == 0.0  # overlapping now
    assert t[4] == pytest.approx(2.25)
    # Head on: robot at 1 m/s, person at 1 m/s toward it, 6.5 m apart (6 m edge to edge).
    m = meter()
    m.step((0.1, 0.0), one_person((6.6, 0.0), vel=(-1.0, 0.0)))
    assert m.record(False, 0.1)["min_time_to_collision"] == pytest.approx(3.0)


def test_static_clearance_matches_the_worlds_signed_distance(empty_world):
    from crowdnav_bench.world.loader import load_world

    geometry = static_geometry(load_world(empty_world))
    clearance = StaticClearance(geometry.polygons, geometry.discs)
    rng = np.random.default_rng(0)
    points = rng.uniform(-1.0, 13.0, size=(200, 2))
    want = signed_distance(geometry, points)
    got = np.array([clearance(x, y) for x, y in points])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    # Down the room's middle (walls 0.2 m thick at 0 and 12): 5.9 m to each side wall.
    m = meter(start=(6.0, 1.0), clearance=clearance)
    for k in range(1, 11):
        m.step((6.0, 1.0 + 0.5 * k))  # y from 1.5 to 6.0: nearest wall the bottom, y - 0.1
    rec = m.record(False, 5.0)
    assert rec["min_static_clearance"] == pytest.approx(1.5 - 0.1 - R_ROBOT)
    assert rec["mean_static_clearance"] == pytest.approx(np.mean(1.0 + 0.5 * np.arange(1, 11))
                                                         - 0.1 - R_ROBOT)  # fmt: skip


def test_pedestrian_delay_counts_the_time_lost_near_the_robot():
    # A person 1 m from the robot walks toward its waypoint at half its desired speed for 1 s:
    # it loses 0.5 s. Far away (5 m gap) the same loses nothing that is counted.
    for y, lost in ((1.0, 0.5), (6.0, 0.0)):
        crowd = one_person((0.0, y), target=(100.0, y), speed=1.0)
        m = meter(crowd=crowd)
        for k in range(1, 11):
            m.step((0.0, 0.0), one_person((0.05 * k, y), target=(100.0, y), speed=1.0))
        rec = m.record(False, 0.0)
        assert rec["pedestrian_delay"] == pytest.approx(lost)
        assert rec["pedestrian_exposure"] == pytest.approx(1.0 if lost else 0.0)
    # A change of waypoint, or someone standing, does not count.
    m = meter(crowd=one_person((0.0, 1.0)))
    m.step((0.0, 0.0), one_person((0.0, 1.0), waypoint=1))
    m.step((0.0, 0.0), one_person((0.0, 1.0), waypoint=1, walking=False))
    assert m.record(False, 0.0)["pedestrian_exposure"] == 0.0


def test_run_figures_aggregate_the_trials():
    a = straight(meter(reference=5.0), 0.5, 100).record(True, 5.0)
    b = straight(meter(reference=5.0), 0.0, 60).record(False, 0.0)
    got = social_summary([a, b])
    assert got["spl"] == 0.5 and got["stalled_time"] == pytest.approx(6.0)
    assert got["progress_failures"] == 1 and got["pedestrian_delay_fraction"] is None
    assert all(v is None for v in social_summary([{"success": True}]).values())


def test_every_trial_and_run_of_the_protocol_carries_them(crowd_world):
    from crowdnav_bench.baselines.classical import DWAPlanner

    spec = RunSpec(planner="dwa", world=crowd_world, peds=4, seed=1, goals=2, time_limit=30)
    records = list(iter_run(spec, planner=DWAPlanner()))
    trials, run = records[:-1], records[-1]
    for t in trials:
        assert 0.0 <= t["spl"] <= 1.0 and t["reference_path_length"] > 0
        assert t["min_static_clearance"] > -R_ROBOT and t["mean_static_clearance"] > 0
        assert t["pedestrian_exposure"] >= 0 and t["mean_acceleration"] is not None
    assert run["metrics"]["spl"] == pytest.approx(np.mean([t["spl"] for t in trials]))
    assert run_summary(trials)["metrics"] == run["metrics"]
    again = list(iter_run(spec, planner=DWAPlanner()))
    keys = ("spl", "min_time_to_collision", "max_jerk", "pedestrian_delay", "mean_static_clearance")
    assert [{k: t[k] for k in keys} for t in again[:-1]] == [
        {k: t[k] for k in keys} for t in trials
    ]
