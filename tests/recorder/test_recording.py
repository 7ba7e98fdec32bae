"""A recorded run read back with rerun's own reader: entities, counts, timelines, blueprint."""

from __future__ import annotations

import subprocess
from collections import defaultdict

import numpy as np
import pyarrow as pa
import pytest

rr = pytest.importorskip("rerun")
from rerun.chunk import RrdReader  # noqa: E402

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv  # noqa: E402
from crowdnav_bench.recorder import Recorder  # noqa: E402
from crowdnav_bench.recorder import entities as E  # noqa: E402
from crowdnav_bench.recorder.play import viewer_command  # noqa: E402

EXPECTED = {
    E.WORLD, E.WALLS, E.ROUTE, E.PATH, f"{E.GOAL}/point", f"{E.GOAL}/ring", E.PEDESTRIANS,
    E.PED_VELOCITY, E.ROBOT, E.HEADING, E.LIDAR, f"{E.PLANNER}/samples", f"{E.PLANNER}/refined",
    f"{E.PLANNER}/chosen", f"{E.PLANNER}/subgoal", E.EVENTS, E.SPEED, E.MIN_PED_DISTANCE,
    E.COMPUTE_TIME, E.SUCCESS_RATE,
}  # fmt: skip


def temporal_rows(path, entity: str, component: str) -> list[tuple[int, float, list]]:
    """(step, sim_time s, value list) of every temporal row of ``entity``'s ``component``."""
    rows = []
    for chunk in RrdReader(path).stream().filter(content=f"/{entity}", is_static=False):
        batch = chunk.to_record_batch()
        if component not in batch.schema.names:
            continue
        steps = batch.column(E.STEP).to_pylist()
        times = batch.column(E.SIM_TIME).cast(pa.int64()).to_pylist()  # ns
        values = batch.column(component).to_pylist()
        rows += [(s, t / 1e9, v) for s, t, v in zip(steps, times, values, strict=True)]
    return sorted(rows, key=lambda r: r[0])


def by_step(rows) -> dict[int, list]:
    """Last row of each step: what the viewer shows there (rows keep their logging order)."""
    out = {}
    for step, _, value in rows:
        out[step] = value
    return out


def test_expected_entity_paths_exist(recorded):
    path, _ = recorded
    paths = {chunk.entity_path.lstrip("/") for chunk in RrdReader(path).stream()}
    assert EXPECTED <= paths, sorted(EXPECTED - paths)


def test_one_recording_and_its_blueprint(recorded):
    path, _ = recorded
    reader = RrdReader(path)
    (recording,) = reader.recordings()
    blueprints = reader.blueprints()
    assert blueprints and recording.application_id == E.APPLICATION_ID
    assert all(b.application_id == E.APPLICATION_ID for b in blueprints)
    kinds = set()
    for chunk in reader.stream(store=blueprints[0]):
        batch = chunk.to_record_batch()
        if "ViewBlueprint:class_identifier" in batch.schema.names:
            for row in batch.column("ViewBlueprint:class_identifier").to_pylist():
                kinds.update(row)
    assert {"2D", "TimeSeries", "TextLog"} <= kinds


def test_pedestrian_count_and_positions_match_the_simulator(recorded):
    path, truth = recorded
    rows = temporal_rows(path, E.PEDESTRIANS, "Points2D:positions")
    counts = defaultdict(set)
    for step, _, value in rows:
        counts[step].add(len(value))
    assert {s: c for s, c in counts.items()} == {s: {n} for s, n in truth.peds.items()}
    assert set(truth.peds.values()) == {truth.num_pedestrians}
    shown = by_step(rows)
    for step in (0, truth.last_step // 2, truth.last_step):
        np.testing.assert_allclose(np.array(shown[step]), truth.ped_pos[step], atol=1e-5)


def test_pedestrian_ids_are_stable_classes(recorded):
    path, truth = recorded
    static = RrdReader(path).stream().filter(content=f"/{E.PEDESTRIANS}", is_static=True)
    (chunk,) = list(static)
    ids = chunk.to_record_batch().column("Points2D:class_ids").to_pylist()[0]
    assert ids == list(range(truth.num_pedestrians))


def test_step_timeline_covers_the_run(recorded):
    path, truth = recorded
    rows = temporal_rows(path, E.ROBOT, "Points2D:positions")
    steps = {s for s, _, _ in rows}
    assert steps == set(range(truth.last_step + 1))
    assert truth.last_step >= 2 * 40 - 1  # two 4 s trials at 0.1 s per step
    for step, t, _ in rows:
        assert t == pytest.approx(0.1 * step, abs=1e-6)


def test_robot_pose_and_speed_are_the_simulators(recorded):
    path, truth = recorded
    body = by_step(temporal_rows(path, E.ROBOT, "Points2D:positions"))
    speed = by_step(temporal_rows(path, E.SPEED, "Scalars:scalars"))
    for step, pose in truth.pose.items():
        np.testing.assert_allclose(body[step][0], pose[:2], atol=1e-5)
        assert speed[step][0] == pytest.approx(truth.speed[step])


def test_chosen_trajectory_starts_at_the_pose_the_planner_saw(recorded):
    """Robot-frame debug is drawn in the world frame, stamped at the step it was planned on."""
    path, truth = recorded
    chosen = by_step(temporal_rows(path, f"{E.PLANNER}/chosen", "LineStrips2D:strips"))
    planned = [s for s, had in truth.debug_steps.items() if had]
    assert len(planned) > 20
    for step in planned:
        (strip,) = chosen[step]
        np.testing.assert_allclose(strip[0], truth.pose[step][:2], atol=1e-4)
        assert len(strip) == 26  # 50 points thinned to every 2nd, end point kept


def test_a_step_without_debug_clears_the_layers(recorded):
    path, truth = recorded
    samples = by_step(temporal_rows(path, f"{E.PLANNER}/samples", "LineStrips2D:strips"))
    bare = [s for s, had in truth.debug_steps.items() if not had]
    assert len(bare) >= truth.last_step // truth.no_debug_every - 2
    for step in bare:
        assert samples[step] == []
    full = [s for s, had in truth.debug_steps.items() if had]
    assert all(len(samples[s]) == 9 for s in full)


def test_trial_events_and_success_so_far(recorded):
    path, truth = recorded
    texts = [v[0] if isinstance(v, list) else v for _, _, v in
             temporal_rows(path, E.EVENTS, "TextLog:text")]  # fmt: skip
    starts = [t for t in texts if ": start (" in t]
    ends = [t for t in texts if t.startswith("trial ") and ": start" not in t]
    assert len(starts) == len(ends) == len(truth.records) == 2
    for i, record in enumerate(truth.records):
        assert ends[i].startswith(f"trial {i}: {record['outcome']}")
    rate = temporal_rows(path, E.SUCCESS_RATE, "Scalars:scalars")
    expected = np.cumsum([r["success"] for r in truth.records]) / np.arange(1, 3)
    np.testing.assert_allclose([v[0] for _, _, v in rate], expected)


def test_rerun_rrd_verify_accepts_the_file(recorded):
    path, _ = recorded
    done = subprocess.run(
        [*viewer_command(), "rrd", "verify", str(path)], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr[-2000:]


def record_contacts(path):
    """People who ignore the robot walk into it parked (trial 0), then it drives straight on
    into them (trial 1, which its own collision ends)."""
    env = CrowdNavEnv("lobby", num_pedestrians=55, time_limit=40.0,
                      sim_config={"crowd": {"robot_reaction": "invisible"}})  # fmt: skip
    route = env.world.route
    seen = {"robot": 0, "pedestrian": 0}
    most = {"robot": 0, "pedestrian": 0}  # the most of each cause in one trial
    with Recorder(path) as rec:
        obs, info = env.reset(seed=0, options={"start": (*route[0], 0.0), "goal": route[1]})
        rec.begin_run(env, {"run_id": "contacts"})
        for trial, speed in enumerate((0.0, 1.0)):
            if trial:
                obs, info = env.reset(options={"goal": route[2], "keep_crowd": True})
            rec.trial_start(env, trial)
            in_trial = {"robot": 0, "pedestrian": 0}
            done = False
            while not done:
                obs, _, terminated, truncated, info = env.step((speed, 0.0))
                rec.log_step(env, obs, info)
                for c in info["contacts"]:
                    seen[c["cause"]] += 1
                    in_trial[c["cause"]] += 1
                done = terminated or truncated
            most = {k: max(v, in_trial[k]) for k, v in most.items()}
            rec.trial_end(trial, {"outcome": info["outcome"], "time": info["trial_time"]})
    return seen, most, info["outcome"]


def test_contacts_are_marked_by_cause(tmp_path):
    path = tmp_path / "contacts.rrd"
    seen, most, last_outcome = record_contacts(path)
    assert seen["pedestrian"] >= 1 and seen["robot"] == 1 and last_outcome == "pedestrian_collision"
    for cause, count in most.items():
        rows = temporal_rows(path, f"{E.CONTACTS}/{cause}", "Points2D:positions")
        assert max(len(v) for _, _, v in rows) == count  # a trial's markers accumulate
        colours = temporal_rows(path, f"{E.CONTACTS}/{cause}", "Points2D:colors")
        assert colours, cause
    texts = [v[0] for _, _, v in temporal_rows(path, E.EVENTS, "TextLog:text")]
    assert sum("pedestrian-caused" in t for t in texts) == seen["pedestrian"]
    assert sum("robot-caused" in t for t in texts) == 1
