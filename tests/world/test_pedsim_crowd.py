"""Imported PEDSIM behaviours in the simulator: queues, standing clusters, sinks, sources,
attractions (crowdnav_bench.sim.behaviours), and the built-in worlds untouched by them."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import numpy as np
import pytest

from crowdnav_bench.sim.behaviours import Behaviours
from crowdnav_bench.sim.simulator import Simulator
from crowdnav_bench.world.loader import BUILTIN_WORLDS, load_world
from crowdnav_bench.world.pedsim import import_pedsim

PEDSIM = Path(__file__).parents[1] / "fixtures" / "pedsim"
DT = 0.1  # s per env step


def _sim(world, n, seed=0):
    sim = Simulator(world, num_pedestrians=n)
    sim.reset(np.random.default_rng(seed))
    return sim


def _speeds(sim):
    return np.hypot(sim.ped_vel[:, 0], sim.ped_vel[:, 1])


def test_builtin_worlds_use_no_behaviours():
    """The six worlds run the plain crowd code (their rollouts are bit-identical to before)."""
    for name in BUILTIN_WORLDS:
        assert Behaviours.from_world(load_world(name)) is None, name


def test_queue_holds_a_walker_for_the_wait_then_lets_it_go():
    world = import_pedsim(PEDSIM / "queue.xml", queue_wait=4.0)
    sim = _sim(world, 1)
    b = sim.crowd.behaviours
    waiting, speeds = [], []
    for _ in range(300):
        sim.step((0.0, 0.0))
        waiting.append(b.wait_left[0] > 0)
        speeds.append(_speeds(sim)[0])
    waiting = np.array(waiting)
    first = int(np.argmax(waiting))
    last = first + int(np.argmin(waiting[first:]))
    assert 0 < first and last > first
    assert (last - first) * DT == pytest.approx(4.0, abs=0.11)  # the queue_wait setting
    # Braking and settling on the spot take ~2 s; then the walker stands at the desk.
    assert max(speeds[first + 20 : last]) < 0.05
    desk = np.array([17.0, 4.0])
    assert np.linalg.norm(sim.ped_pos[0] - desk) > 2.0  # and has walked on since
    assert max(speeds[last + 15 : last + 40]) > 0.8


def test_queue_serves_one_at_a_time_in_order_of_arrival():
    world = import_pedsim(PEDSIM / "queue.xml", queue_wait=2.0)
    sim = _sim(world, 4, seed=3)
    b = sim.crowd.behaviours
    arrived, left = {}, {}
    before = b.wait_left.copy()
    for step in range(500):
        sim.step((0.0, 0.0))
        for i in range(4):
            if before[i] == 0 and b.wait_left[i] > 0 and i not in arrived:
                # Two can arrive in one step (two crowd updates); the later one waits longer.
                arrived[i] = (step, b.wait_left[i])
            if before[i] > 0 and b.wait_left[i] == 0 and i in arrived and i not in left:
                left[i] = step
        before = b.wait_left.copy()
    assert len(left) == 4
    order = sorted(arrived, key=arrived.get)
    assert sorted(left, key=left.get) == order  # first come, first served
    releases = np.array([left[i] for i in order]) * DT
    assert (np.diff(releases) >= 2.0 - 0.11).all()  # one served per queue_wait


def _standing_only(tmp_path):
    text = (PEDSIM / "standing.xml").read_text()
    path = tmp_path / "standing_only.xml"
    path.write_text(re.sub(r'<agent x="1.5" y="5".*?</agent>', "", text, flags=re.S))
    return import_pedsim(path)


def test_standing_cluster_stays_on_its_spots(tmp_path):
    world = _standing_only(tmp_path)
    assert [g.route for g in world.groups] == [()]
    for seed in range(2):
        sim = _sim(world, 6, seed)
        start = sim.ped_pos.copy()
        drift = 0.0
        for _ in range(300):
            sim.step((0.0, 0.0))
            drift = max(drift, np.linalg.norm(sim.ped_pos - start, axis=1).max())
        assert drift < 0.3  # they sway on the spot; a walking cluster covers ~40 m in 30 s


def test_a_standing_person_steps_aside_for_a_walker_and_back(tmp_path):
    # One person stands at (7, 5), on the line the walker paces between x = 1.5 and 12.5.
    text = (PEDSIM / "standing.xml").read_text().replace('n="6" dx="3" dy="3"', 'n="1"')
    path = tmp_path / "in_the_way.xml"
    path.write_text(text)
    sim = _sim(import_pedsim(path), 2)
    stander = int(np.flatnonzero(sim.crowd.state.group == 0)[0])
    walker = 1 - stander
    spot = sim.ped_pos[stander].copy()
    moved, gaps = [], []
    for _ in range(160):  # the walker passes it twice
        sim.step((0.0, 0.0))
        moved.append(np.linalg.norm(sim.ped_pos[stander] - spot))
        gaps.append(np.linalg.norm(sim.ped_pos[stander] - sim.ped_pos[walker]))
    moved, gaps = np.array(moved), np.array(gaps)
    assert gaps.min() < 1.0  # they met ...
    assert moved.max() > 0.1  # ... the stander gave way (alone, it does not sway) ...
    apart = gaps > 3.0
    assert moved[apart][-10:].max() < 0.15  # ... and is back on the spot when the walker is away


def test_sink_sends_walkers_back_to_the_source():
    world = import_pedsim(PEDSIM / "examples" / "corridor.xml")
    sim = _sim(world, 6)
    r = sim.cfg.crowd.radius
    jumps = 0
    for _ in range(400):
        before = sim.ped_pos.copy()
        sim.step((0.0, 0.0))
        after = sim.ped_pos
        for i in np.flatnonzero(before[:, 0] - after[:, 0] > 5.0):
            jumps += 1
            # From inside the sink's radius (west, x = 25 +- 2) to the source rectangle,
            # grown by at most 0.75 m a side, away from everyone else.
            assert before[i, 0] > 22.5 and np.abs(after[i] - [2.0, 5.0]).max() <= 3.4
            others = np.delete(after, i, axis=0)
            assert np.linalg.norm(others - after[i], axis=1).min() >= 2 * r - 0.05
            assert sim.crowd.state.route_pos[i] in (0, 1)  # the route starts again
    assert len(sim.ped_pos) == 6 and jumps >= 6  # everyone, some twice


def test_source_members_reenter_after_their_route():
    world = import_pedsim(PEDSIM / "source_loop.xml")
    assert world.groups[0].source and not any(w.sink for w in world.waypoints)
    sim = _sim(world, 3)
    xs = []
    for _ in range(300):
        sim.step((0.0, 0.0))
        xs.append(sim.ped_pos[:, 0].copy())
    xs = np.array(xs)
    for i in range(3):
        back = np.flatnonzero(np.diff(xs[:, i]) < -5.0)  # from "far" (x = 14) to the source
        assert len(back) >= 1, i
        assert xs[back[0], i] > 12.5 and xs[back[0] + 1, i] < 4.0


def test_attraction_stops_passers_by_for_the_dwell():
    world = import_pedsim(PEDSIM / "attraction.xml", attraction_dwell=5.0)
    sim = _sim(world, 1)
    b = sim.crowd.behaviours
    paused = []
    for _ in range(200):
        sim.step((0.0, 0.0))
        paused.append(b.wait_left[0] > 0)
        if paused[-1] and len(paused) > 1 and not paused[-2]:
            x, y = sim.ped_pos[0]
            assert 9.0 <= x <= 11.0 and 1.0 <= y <= 7.0  # inside the window's rectangle
    paused = np.array(paused)
    assert paused.sum() * DT == pytest.approx(5.0, abs=0.11)  # once, for the dwell
    # strength 0 (the poster) and share_per_strength 0: nobody stops anywhere.
    calm = import_pedsim(PEDSIM / "attraction.xml", share_per_strength=0.0)
    sim = _sim(calm, 3)
    for _ in range(200):
        sim.step((0.0, 0.0))
        assert (sim.crowd.behaviours.wait_left == 0).all()


def test_attraction_share_is_the_fraction_of_entries_that_stop():
    world = import_pedsim(PEDSIM / "attraction.xml", share_per_strength=0.03)  # share 0.3
    sim = _sim(world, 1)
    crowd, b = sim.crowd, sim.crowd.behaviours
    inside, outside = np.array([[10.0, 4.0]]), np.array([[6.0, 4.0]])
    stops = 0
    for _ in range(100):
        crowd.update_waypoints(outside, 0.05, sim.navfield)
        crowd.update_waypoints(inside, 0.05, sim.navfield)
        stops += b.wait_left[0] > 0
        b.wait_left[0] = 0.0
    assert stops == pytest.approx(30, abs=3)


def test_behaviour_runs_are_reproducible():
    def digest(seed):
        sim = _sim(import_pedsim(PEDSIM / "examples" / "corridor.xml"), 8, seed)
        h = hashlib.sha256()
        for _ in range(250):
            sim.step((0.3, 0.1))
            h.update(sim.ped_pos.tobytes())
        return h.hexdigest()

    assert digest(4) == digest(4) != digest(5)
