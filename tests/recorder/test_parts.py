"""Recorder pieces on their own: recording paths, debug layers, call order."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rerun")

from crowdnav_bench.recorder import Recorder, RecorderError, recording_path, recording_paths  # noqa: E402
from crowdnav_bench.recorder.debug import DebugConfig, debug_layers, robot_frame_layers  # noqa: E402
from crowdnav_bench.recorder.paths import run_slug  # noqa: E402


def test_one_run_records_to_the_path_given(tmp_path):
    assert recording_path(tmp_path / "x.rrd", "dwa/lobby/p35/global/s0", 1) == tmp_path / "x.rrd"


def test_a_sweep_gets_one_file_per_run_beside_the_path():
    ids = ["dwa/lobby/p35/global/s0", "dwa/lobby/p35/global/s1", "dwa/worlds/my.yaml/p5/global/s0"]
    paths = recording_paths("runs/x.rrd", ids)
    assert str(paths[ids[0]]) == "runs/x.dwa.lobby.p35.global.s0.rrd"
    assert str(paths[ids[2]]) == "runs/x.dwa.worlds.my_yaml.p5.global.s0.rrd"
    assert len(set(paths.values())) == 3


def test_run_slug_keeps_distinct_ids_apart():
    assert run_slug("a/b c/d") == "a.b_c.d"
    assert run_slug("a/b/../c") == "a.b.c"


def test_record_path_must_be_an_rrd_file(tmp_path):
    with pytest.raises(ValueError, match="must end in .rrd"):
        recording_path(tmp_path / "x.json", "r", 1)
    (tmp_path / "d.rrd").mkdir()
    with pytest.raises(ValueError, match="is a directory"):
        recording_path(tmp_path / "d.rrd", "r", 1)


def test_debug_to_world_rotates_and_translates():
    chosen = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    pose = (2.0, 3.0, math.pi / 2)
    (strip,) = debug_layers({"chosen": chosen}, pose, DebugConfig(time_stride=1))["chosen"]
    np.testing.assert_allclose(strip, [[2.0, 3.0], [2.0, 4.0], [1.0, 4.0]], atol=1e-6)


def test_thinning_bounds_the_layer_and_keeps_end_points():
    samples = np.random.default_rng(0).normal(size=(110, 50, 2))
    layers = debug_layers({"samples": samples}, (0.0, 0.0, 0.0), DebugConfig(24, 3))
    strips = layers["samples"]
    assert strips.shape == (24, 18, 2)  # points 0, 3, ..., 48 and the end point 49
    np.testing.assert_allclose(strips[0, -1], samples[0, -1], atol=1e-6)
    np.testing.assert_allclose(strips[-1, 0], samples[-1, 0], atol=1e-6)


def test_dwa_rollouts_draw_grey_with_the_best_one_red():
    rollouts = np.zeros((5, 10, 2))
    rollouts[3, :, 0] = np.arange(10)
    layers = robot_frame_layers({"rollouts": rollouts, "best": 3})
    assert layers["samples"][1].shape == (5, 10, 2)
    np.testing.assert_array_equal(layers["chosen"][1][0], rollouts[3])
    assert "chosen" not in robot_frame_layers({"rollouts": rollouts, "best": -1})


def test_unknown_or_malformed_debug_is_ignored():
    debug = {"costs": np.ones(10), "samples": "nope", "chosen": np.ones((5, 3)), "subgoal": None}
    assert debug_layers(debug, (0.0, 0.0, 0.0), DebugConfig()) == {}


def test_calls_out_of_order_are_refused(tmp_path):
    rec = Recorder(tmp_path / "x.rrd")
    with pytest.raises(RecorderError, match="begin_run"):
        rec.log_step(None, None)
    rec.end_run()  # nothing begun: nothing to close, no file written
    assert not (tmp_path / "x.rrd").exists()


def test_bad_config_is_refused():
    from crowdnav_bench.recorder import RecorderConfig

    with pytest.raises(ValueError):
        RecorderConfig(lidar_stride=0)
    with pytest.raises(ValueError):
        DebugConfig(max_trajectories=0)


def test_changed_map_without_crowd(tmp_path):
    """A world file with box, disc and unmapped obstacles, no pedestrians: the map layers are
    there, the crowd rows are empty and nothing plots a gap to nobody."""
    from pathlib import Path

    from rerun.chunk import RrdReader

    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
    from crowdnav_bench.recorder import entities as E
    from crowdnav_bench.recorder.drive import drive

    world = Path(__file__).parents[1] / "fixtures" / "small_world.yaml"
    env = CrowdNavEnv(str(world), num_pedestrians=0, changed_map=True, time_limit=1.0)

    class Still:
        control_period = 0.1
        debug: dict = {}

        def reset(self, env_info):
            pass

        def act(self, obs):
            return 0.0, 0.0

    drive(env, Still(), 1, Recorder(tmp_path / "c.rrd"))
    paths, rows = set(), {}
    for chunk in RrdReader(tmp_path / "c.rrd").stream():
        paths.add(chunk.entity_path.lstrip("/"))
        if chunk.entity_path == f"/{E.PEDESTRIANS}" and not chunk.is_static:
            rows.update(zip(chunk.to_record_batch().column(E.STEP).to_pylist(),
                            chunk.to_record_batch().column("Points2D:positions").to_pylist(),
                            strict=True))  # fmt: skip
    assert {E.WALLS, E.OBSTACLES, f"{E.OBSTACLES}_discs", f"{E.UNMAPPED}_discs"} <= paths
    assert E.MIN_PED_DISTANCE not in paths
    assert set(rows) == set(range(11)) and all(v == [] for v in rows.values())


@pytest.mark.parametrize("record", [{"metrics": {"success_rate": 0.25}}, {"success_rate": 0.25}])
def test_run_end_event_reads_the_evaluators_run_record(tmp_path, record):
    from rerun.chunk import RrdReader

    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
    from crowdnav_bench.recorder import entities as E

    env = CrowdNavEnv("lobby", num_pedestrians=2)
    env.reset(seed=0)
    with Recorder(tmp_path / "e.rrd") as rec:
        rec.begin_run(env, {"run_id": "r"})
        rec.end_run(record)
    events = RrdReader(tmp_path / "e.rrd").stream().filter(content=f"/{E.EVENTS}")
    texts = [row[0] for chunk in events
             for row in chunk.to_record_batch().column("TextLog:text").to_pylist()]  # fmt: skip
    assert texts == ["run r begins", "run ends: success rate 25%"]
