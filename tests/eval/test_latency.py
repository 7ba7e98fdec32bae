"""Compute latency (crowdnav_bench.envs.latency, docs/evaluator.md "Compute latency"): commands
take effect late, the previous one holding; runs repeat (fixed) or replay (measured) bit for bit;
lock-step (the default) is today's protocol."""

import json
import math
import time

import numpy as np
import pytest
from cli_helpers import FAST, fails_with

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.envs.latency import Actuation, parse_latency
from crowdnav_bench.eval import RunSpec, iter_run
from crowdnav_bench.eval.cli import main


class Forward:
    """Drives straight ahead at 1 m/s, after sleeping ``sleep`` seconds in every call."""

    name = "forward"
    control_period = 0.1

    def __init__(self, sleep=0.0):
        self.sleep = sleep
        self.debug = {}

    def reset(self, env_info):
        pass

    def act(self, obs):
        if self.sleep:
            time.sleep(self.sleep)
        return (1.0, 0.0)


class Poses:
    """A recorder stand-in for the test: the robot's pose after every control period."""

    def __init__(self):
        self.poses = []

    def begin_run(self, env, meta):
        pass

    def trial_start(self, env, i):
        pass

    def log_step(self, env, obs, info, debug=None, compute_time=None):
        self.poses.append(np.array(info["pose"]))

    def trial_end(self, i, record):
        pass

    def end_run(self, run=None):
        pass


def records(world, planner, latency="none", goals=2, peds=6, seed=3, time_limit=None, rec=None):
    spec = RunSpec(planner="scripted", world=world, peds=peds, seed=seed, goals=goals,
                   time_limit=time_limit, latency=latency)  # fmt: skip
    out = list(iter_run(spec, planner=planner, recorder=rec))
    return [{k: v for k, v in t.items() if k != "compute_us"} for t in out[:-1]], out[-1]


def dwa():
    from crowdnav_bench.baselines.classical import DWAPlanner

    return DWAPlanner()


def test_quantisation_first_substep_at_or_after_the_latency():
    act = Actuation(substeps=4, physics_dt=0.025)
    assert [act.delay_substeps(us) for us in (0, 1, 25000, 25001, 300000)] == [0, 1, 1, 2, 12]
    act.decide(np.array([1.0, 0.0]), 60000)  # 3 substeps: inside the first period
    cmd, held, switch = act.plan_tick()
    assert cmd.tolist() == [1.0, 0.0] and held.tolist() == [0.0, 0.0] and switch == 3
    assert act.free  # the next tick the planner is called again
    act.decide(np.array([0.5, 0.0]), 300000)  # 12 substeps: three whole periods
    ticks = [act.plan_tick() for _ in range(3)]
    assert [t[0].tolist() for t in ticks] == [[1.0, 0.0]] * 3 and all(t[1] is None for t in ticks)
    assert act.free and act.held.tolist() == [0.5, 0.0]  # took effect at this tick's start


def test_fixed_zero_is_lock_step_bit_for_bit(crowd_world):
    zero = records(crowd_world, dwa(), "fixed:0")[0]
    assert [{k: v for k, v in t.items() if k != "latency_us"} for t in zero] == records(
        crowd_world, dwa(), "none"
    )[0]
    assert all(set(t["latency_us"]) == {0} for t in zero)


def test_lock_step_records_carry_no_latency_fields(crowd_world):
    trials, run = records(crowd_world, dwa(), goals=1)
    assert "latency_us" not in trials[0] and "latency" not in run["config"]
    assert "latency" not in run["spec"] and "replay_latency" not in run["spec"]
    assert RunSpec.from_dict(run["spec"]).latency == "none"


def test_fixed_latency_differs_from_lock_step_and_repeats_bit_for_bit(crowd_world):
    first, run = records(crowd_world, dwa(), "fixed:0.3")
    again, _ = records(crowd_world, dwa(), "fixed:0.3")
    lock, _ = records(crowd_world, dwa(), "none")
    assert first == again
    assert [t["end"] for t in first] != [t["end"] for t in lock]
    # 0.3 s = 12 substeps: a call every third control period
    assert all(set(t["latency_us"]) == {300000} for t in first)
    assert all(len(t["latency_us"]) == math.ceil(t["steps"] / 3) for t in first)
    assert run["config"]["latency"] == {"setting": "fixed:0.3", "replayed_trials": [],
                                        "repeatable": True}  # fmt: skip
    assert run["spec"]["latency"] == "fixed:0.3"


def test_a_planner_slower_than_the_control_period_acts_late(empty_world):
    """Under ``measured`` a planner sleeping 0.25 s a call (longer than the 0.1 s period) has
    its commands take effect at least 10 substeps later: the robot stands still for the first
    two periods, while a fast planner's robot moves in the first; and it is called about every
    third period."""
    slow, fast = Poses(), Poses()
    late, _ = records(empty_world, Forward(0.25), "measured", goals=1, peds=0, time_limit=1.2,
                      rec=slow)  # fmt: skip
    quick, _ = records(empty_world, Forward(), "measured", goals=1, peds=0, time_limit=1.2,
                       rec=fast)  # fmt: skip
    moved = [math.dist(p[:2], late[0]["start"][:2]) > 1e-9 for p in slow.poses]
    quick_moved = [math.dist(p[:2], quick[0]["start"][:2]) > 1e-9 for p in fast.poses]
    assert quick_moved[0] and not moved[0] and not moved[1] and moved[-1]
    assert min(late[0]["latency_us"]) >= 250000
    assert len(late[0]["latency_us"]) <= math.ceil(late[0]["steps"] / 3)
    assert len(quick[0]["latency_us"]) == quick[0]["steps"]
    assert late[0]["path_length"] < quick[0]["path_length"]


def test_the_gym_env_s_step_runs_until_the_agent_is_free():
    env = CrowdNavEnv(world="square", num_pedestrians=0, latency="fixed:0.3")
    env.reset(seed=0)
    _, _, _, _, info = env.step((1.0, 0.0))
    assert info["trial_time"] == pytest.approx(0.3)  # three periods, the last one's obs
    plain = CrowdNavEnv(world="square", num_pedestrians=0)
    zero = CrowdNavEnv(world="square", num_pedestrians=0, latency="fixed:0")
    a, b = plain.reset(seed=4)[0], zero.reset(seed=4)[0]
    for _ in range(5):
        assert all(a[k].tobytes() == b[k].tobytes() for k in a)
        a, b = plain.step((0.8, 0.3))[0], zero.step((0.8, 0.3))[0]


@pytest.mark.parametrize("bad", ["slow", "fixed", "fixed:-0.1", "measured:0", "none:2"])
def test_bad_latency_settings_are_named(bad, capsys, crowd_world):
    with pytest.raises(ValueError, match="latency"):
        parse_latency(bad)
    fails_with(capsys, ["--world", crowd_world, *FAST, "--latency", bad], "--latency", bad)


def trial_records(folder):
    out = {}
    for line in (folder / "trials.jsonl").read_text().splitlines():
        r = json.loads(line)
        if r["type"] == "trial":
            out[(r["run_id"], r["trial"])] = {k: v for k, v in r.items() if k != "compute_us"}
        else:
            out[r["run_id"]] = r["metrics"]
    return out


def test_replay_latency_reproduces_a_measured_run(crowd_world, tmp_path, capsys):
    """DWA at measured:60 takes a few substeps a call, varying with the machine's load; a replay
    of the stored latencies gives the same trial records and metrics bit for bit."""
    measured, replayed = tmp_path / "measured", tmp_path / "replayed"
    argv = ["--world", crowd_world, "--planner", "dwa", *FAST]
    assert main([*argv, "--latency", "measured:60", "--out", str(measured)]) == 0
    first = trial_records(measured)
    delays = {
        -(-us // 25000) for t in first.values() if "latency_us" in t for us in t["latency_us"]
    }
    assert len(delays) > 1  # the latencies do vary: a replay has something to get right
    assert main(["--replay-latency", str(measured), "--out", str(replayed), "--no-progress"]) == 0
    assert trial_records(replayed) == first
    summary = json.loads((replayed / "summary.json").read_text())
    assert summary["runs"][0]["config"]["latency"]["repeatable"] is True
    capsys.readouterr()
    fails_with(capsys, ["--replay-latency", str(measured), "--planner", "dwa"], "drop --planner")
    lock = tmp_path / "lock"
    assert main(["--world", crowd_world, *FAST, "--out", str(lock)]) == 0
    capsys.readouterr()
    fails_with(capsys, ["--replay-latency", str(lock), "--out", str(tmp_path / "x")],
               "lock-step", "no latencies to replay")  # fmt: skip


def test_a_measured_run_cut_off_resumes_by_replaying_its_stored_trials(crowd_world, tmp_path):
    out = tmp_path / "measured"
    argv = ["--world", crowd_world, "--planner", "dwa", *FAST, "--out", str(out)]
    assert main([*argv, "--latency", "measured:60"]) == 0
    lines = (out / "trials.jsonl").read_text().splitlines()
    kept = [line for line in lines if json.loads(line).get("trial") == 0]
    (out / "trials.jsonl").write_text("\n".join(kept) + "\n")  # cut off after trial 0
    assert main(["--resume", "--out", str(out), "--no-progress"]) == 0
    again = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]
    assert json.loads(kept[0]) == again[0]  # trial 0 kept, reproduced by its replay
    run = again[-1]
    assert run["type"] == "run" and run["metrics"]["trials"] == 2
    assert run["config"]["latency"] == {"setting": "measured:60", "replayed_trials": [0],
                                        "repeatable": False}  # fmt: skip
