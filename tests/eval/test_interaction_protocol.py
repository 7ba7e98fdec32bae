"""The interaction suite's protocol (docs/interaction_suite.md): short trials, each from the
scenario's start to its one goal in a fresh crowd seeded by (run seed, trial), and
`crowdnav-eval --world <scenario>`."""

import json

import numpy as np
import pytest
from cli_helpers import fails_with

from crowdnav_bench.eval import RunSpec, iter_run
from crowdnav_bench.eval.cli import DEFAULTS, main, validate
from crowdnav_bench.eval.protocol import crowd_seed, trial_seed
from crowdnav_bench.world.loader import SUITE_SCENARIOS, load_world


class Watcher:
    """Drives straight at ``speed``; keeps the first observation of every trial."""

    name = "watcher"
    control_period = 0.1

    def __init__(self, speed: float):
        self.speed, self.first, self.seeds, self._new = speed, [], [], False

    def reset(self, env_info):
        self.seeds.append(env_info["seed"])
        self._new = True

    def act(self, obs):
        if self._new:
            self.first.append({k: v.copy() for k, v in obs.items()})
            self._new = False
        return self.speed, 0.0


def trials(spec, planner=None):
    return [r for r in iter_run(spec, planner) if r["type"] == "trial"]


def deterministic_view(record):
    """A trial record without its wall-clock compute times."""
    return {k: v for k, v in record.items() if k != "compute_us"}


def test_every_trial_starts_afresh_at_the_scenario_start_with_its_goal():
    spec = RunSpec("pure_pursuit", "doorway", peds=3, seed=5, goals=3)
    world = load_world("doorway")
    got = trials(spec)
    assert [r["trial"] for r in got] == [0, 1, 2]
    start = world.robot_start
    for record in got:
        assert record["start"] == [start.x, start.y, start.yaw]
        assert record["goal"] == list(world.route[0])
        assert record["time_limit"] == world.interaction.time_limit
    # the three trials met three different crowds: not one record repeats another
    assert len({json.dumps(deterministic_view(r), sort_keys=True) for r in got}) == 3


def test_a_trial_is_the_same_whoever_drives_and_however_many_trials_run():
    """Trial i's crowd comes from (seed, i) alone: every planner meets it, in a run of any
    length; the planner's own seed is the protocol's per-trial seed."""
    still, moving = Watcher(0.0), Watcher(1.0)
    trials(RunSpec("watcher", "crossing_flow", peds=8, seed=2, goals=2), still)
    trials(RunSpec("watcher", "crossing_flow", peds=8, seed=2, goals=3), moving)
    for a, b in zip(still.first, moving.first[:2], strict=True):
        for key in a:
            assert np.array_equal(a[key], b[key]), key
    assert not np.array_equal(moving.first[0]["pedestrians"], moving.first[1]["pedestrians"])
    assert moving.seeds == [trial_seed(2, i) for i in range(3)]
    assert crowd_seed(2, 0) not in moving.seeds  # the crowd's stream is not the planner's


def test_same_spec_same_records_bit_for_bit():
    spec = RunSpec("dwa", "narrow_corridor", peds=2, seed=1, goals=2)
    first, again = trials(spec), trials(spec)
    assert [deterministic_view(r) for r in first] == [deterministic_view(r) for r in again]
    longer = trials(RunSpec("dwa", "narrow_corridor", peds=2, seed=1, goals=3))
    assert [deterministic_view(r) for r in longer[:2]] == [deterministic_view(r) for r in first]


def test_crowdnav_eval_runs_a_suite_scenario(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["--world", "standing_group", "--planner", "blind,pure_pursuit", "--peds", "3",
            "--goals", "2", "--no-progress", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "standing_group" in printed and "pure_pursuit" in printed
    records = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]
    runs = [r for r in records if r["type"] == "run"]
    ids = sorted(r["run_id"] for r in runs)
    assert ids == [f"{p}/standing_group/p3/global/s0" for p in ("blind", "pure_pursuit")]
    assert all(r["config"]["env"]["id"] == "CrowdNav-Suite-StandingGroup-v0" for r in runs)
    assert sum(r["type"] == "trial" for r in records) == 4
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and len(summary["groups"]) == 2


def test_suite_expands_to_every_scenario_and_bad_input_is_refused(capsys, tmp_path):
    options = validate({**DEFAULTS, "world": ["suite"], "peds": [1], "planner": ["blind"]}, 1)
    assert options["world"] == list(SUITE_SCENARIOS)
    out = str(tmp_path / "out")
    fails_with(capsys, ["--world", "doorway", "--out", out], "--peds 35", "doorway",
               "at most 6", "1, 3, 6")  # fmt: skip
    fails_with(capsys, ["--world", "doorway", "--peds", "3", "--goals", "0", "--out", out],
               "--goals 0", "trials")  # fmt: skip
    fails_with(capsys, ["--world", "dorway", "--out", out], "unknown world 'dorway'", "doorway")
    assert not (tmp_path / "out").exists()


def test_a_recording_puts_the_trials_one_after_another(tmp_path):
    pytest.importorskip("rerun")
    from rerun.chunk import RrdReader

    from crowdnav_bench.recorder import Recorder
    from crowdnav_bench.recorder import entities as E

    spec = RunSpec("pure_pursuit", "blind_corner", peds=1, seed=0, goals=2, time_limit=3.0)
    records = list(iter_run(spec, recorder=Recorder(tmp_path / "x.rrd")))
    steps = []
    for chunk in RrdReader(tmp_path / "x.rrd").stream().filter(content=f"/{E.ROBOT}",
                                                              is_static=False):  # fmt: skip
        batch = chunk.to_record_batch()
        if "Points2D:positions" in batch.schema.names:
            steps += batch.column(E.STEP).to_pylist()
    done = [r["steps"] for r in records if r["type"] == "trial"]
    assert done == [30, 30]
    # each trial's start state and its 30 steps; the second trial's start one step after the
    # first's end (both restart the simulator's clock at 0)
    assert sorted(set(steps)) == list(range(62))
