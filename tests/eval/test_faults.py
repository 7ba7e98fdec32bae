"""Faults: planners that hang, raise or answer garbage, and worker processes that die.

Each fault must fail only what it touches (a trial, or the one run a dead worker held), with the
reason recorded, while the sweep goes on; ``--resume`` then completes it with the results an
unbroken sweep gives. The broken planners are loaded the way a third-party package plugs in:
through the ``crowdnav_bench.planners`` entry point of an installed distribution, so spawned
worker processes find them too.
"""

import json
import math
import os
import signal
import sys
import threading
import time

import numpy as np
import pytest

from crowdnav_bench.eval import RunSpec, deterministic_view, iter_run
from crowdnav_bench.eval.cli import main
from crowdnav_bench.eval.executors import ray_available
from crowdnav_bench.planning import discover, unregister_planner

FAULT_PLANNERS = '''
"""Planners that break on purpose in their first trial, then drive straight at the goal."""
import math
import os
import signal
import time
from pathlib import Path


class _Breaks:
    control_period = 0.1

    def __init__(self):
        self.trial, self.debug = -1, {}

    def reset(self, env_info):
        self.trial += 1

    def act(self, obs):
        if self.trial == 0:
            return self.fault()
        heading = math.atan2(obs["goal"][1], obs["goal"][0])
        return (max(0.0, math.cos(heading)) ** 4, 2.0 * heading)


class Hangs(_Breaks):
    name = "hangs"

    def fault(self):
        while True:  # and swallows every ordinary exception on the way
            try:
                time.sleep(3600)
            except Exception:
                pass


class Raises(_Breaks):
    name = "raises"

    def fault(self):
        raise RuntimeError("sensor unplugged")


class Garbage(_Breaks):
    name = "garbage"

    def fault(self):
        return "full speed"


class DiesOnce(_Breaks):
    """Kills its own process at its second trial while the file $FAULT_MARKER exists (once)."""

    name = "dies_once"

    def reset(self, env_info):
        super().reset(env_info)
        if self.trial == 1 and os.environ.get("FAULT_MARKER"):
            try:
                Path(os.environ["FAULT_MARKER"]).unlink()
            except FileNotFoundError:
                return
            os.kill(os.getpid(), signal.SIGKILL)

    def fault(self):
        return (0.5, 0.0)
'''
ENTRY_POINTS = {"hangs": "Hangs", "raises": "Raises", "garbage": "Garbage", "dies_once": "DiesOnce"}


@pytest.fixture(scope="module")
def fault_plugin(tmp_path_factory):
    """An installed distribution whose entry points register the broken planners."""
    site = tmp_path_factory.mktemp("site")
    (site / "fault_planners.py").write_text(FAULT_PLANNERS)
    info = site / "fault_planners-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fault-planners\nVersion: 0.1\n")
    lines = [f"{n} = fault_planners:{c}" for n, c in ENTRY_POINTS.items()]
    (info / "entry_points.txt").write_text("[crowdnav_bench.planners]\n" + "\n".join(lines) + "\n")
    # Spawned workers inherit sys.path; Ray workers read PYTHONPATH.
    sys.path.insert(0, str(site))
    old_pythonpath = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(site), old_pythonpath]))
    assert not discover(force=True).get("fault_planners"), "the plug-in failed to load"
    yield site
    sys.path.remove(str(site))
    if old_pythonpath is None:
        del os.environ["PYTHONPATH"]
    else:
        os.environ["PYTHONPATH"] = old_pythonpath
    for name in ENTRY_POINTS:
        unregister_planner(name)


def read_trials(out):
    return [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]


def sweep_argv(world, out, planners, *extra):
    return ["--planner", planners, "--world", world, "--peds", "2", "--goals", "2",
            "--time-limit", "30", "--no-progress", "--out", str(out), *extra]  # fmt: skip


@pytest.mark.parametrize("executor", ["local", "ray"])
def test_broken_planners_fail_only_their_trial_and_the_sweep_goes_on(
    fault_plugin, crowd_world, tmp_path, executor
):
    if executor == "ray" and not ray_available():
        pytest.skip("ray is not installed (pip install crowdnav-bench[ray])")
    out = tmp_path / "faults"
    argv = sweep_argv(crowd_world, out, "hangs,raises,garbage,dwa", "--step-deadline", "0.5",
                      "--workers", "2", "--executor", executor)  # fmt: skip
    assert main(argv) == 0  # planner errors are results, not crashed runs
    trials = {(t["run_id"].split("/")[0], t["trial"]): t for t in read_trials(out) if "trial" in t}
    assert len(trials) == 4 * 2  # every trial of every planner ran
    reasons = {
        "hangs": "act ran past the 0.5 s step deadline",
        "raises": "act raised RuntimeError: sensor unplugged",
        "garbage": "act returned 'full speed' (<U10 values), not two numbers",
    }
    for planner, reason in reasons.items():
        assert trials[planner, 0]["outcome"] == "planner_error"
        assert trials[planner, 0]["reason"].startswith(reason), trials[planner, 0]["reason"]
        assert trials[planner, 1]["outcome"] != "planner_error"  # the next trial drives on
    summary = json.loads((out / "summary.json").read_text())
    errors = {r["spec"]["planner"]: r["metrics"]["planner_errors"] for r in summary["runs"]}
    assert errors == {"hangs": 1, "raises": 1, "garbage": 1, "dwa": 0}
    # The healthy planner's run is exactly what it gives in a sweep of its own.
    alone = tmp_path / "dwa_alone"
    assert main(sweep_argv(crowd_world, alone, "dwa", "--step-deadline", "0.5")) == 0
    dwa = [r for r in deterministic_view(summary)["runs"] if r["spec"]["planner"] == "dwa"]
    assert dwa == deterministic_view(json.loads((alone / "summary.json").read_text()))["runs"]


def test_a_killed_worker_loses_only_its_run_and_resume_completes_the_sweep(
    fault_plugin, crowd_world, tmp_path, monkeypatch
):
    marker = tmp_path / "kill_once"
    marker.touch()
    monkeypatch.setenv("FAULT_MARKER", str(marker))  # read by the spawned workers
    out = tmp_path / "killed"
    argv = sweep_argv(crowd_world, out, "dies_once,dwa", "--seeds", "2", "--workers", "2")
    assert main(argv) == 1  # one run crashed; the others are kept
    assert not marker.exists()  # the fault really fired
    records = read_trials(out)
    finished = {r["run_id"] for r in records if r["type"] == "run"}
    assert len(finished) == 3  # the other three runs, the other worker's in-flight one included
    lost = {"dies_once/" + r["run_id"].split("/", 1)[1] for r in records if "trial" in r} - finished
    assert len(lost) == 1
    (lost_id,) = lost
    # What the dead run recorded before it died is kept: its first trial.
    assert [r["trial"] for r in records if r["run_id"] == lost_id] == [0]
    assert main(["--resume", "--out", str(out), "--no-progress"]) == 0
    resumed = json.loads((out / "summary.json").read_text())
    whole = tmp_path / "whole"  # the marker is gone: nothing dies this time
    assert main(sweep_argv(crowd_world, whole, "dies_once,dwa", "--seeds", "2")) == 0
    assert deterministic_view(resumed) == deterministic_view(
        json.loads((whole / "summary.json").read_text())
    )
    keys = [(r["run_id"], r.get("trial")) for r in read_trials(out)]
    assert len(keys) == len(set(keys)) == 4 * 2 + 4  # every trial and run exactly once


# ----------------------------------------------------------------------------- in one process
class Scripted:
    name = "scripted"
    control_period = 0.1

    def __init__(self, act, reset=None):
        self._act, self._reset, self.trial, self.debug = act, reset, -1, {}

    def reset(self, env_info):
        self.trial += 1
        if self._reset is not None:
            self._reset(self.trial)

    def act(self, obs):
        return self._act(self.trial, obs)


def go_to_goal(obs):
    heading = math.atan2(obs["goal"][1], obs["goal"][0])
    return (max(0.0, math.cos(heading)) ** 4, 2.0 * heading)


def busy_loop():
    while True:
        pass


def run(world, planner, deadline=0.3):
    spec = RunSpec(planner="scripted", world=world, peds=0, seed=0, goals=2, step_deadline=deadline)
    return list(iter_run(spec, planner=planner))[:-1]


def test_a_busy_loop_in_act_is_interrupted_and_the_alarm_left_as_found(empty_world):
    before = signal.getsignal(signal.SIGALRM)
    planner = Scripted(lambda i, obs: busy_loop() if i == 0 else go_to_goal(obs))
    t0 = time.perf_counter()
    trials = run(empty_world, planner)
    assert time.perf_counter() - t0 < 30  # one deadline, not a hang
    assert trials[0]["outcome"] == "planner_error"
    assert trials[0]["reason"] == "act ran past the 0.3 s step deadline"
    assert trials[1]["outcome"] == "success"
    assert signal.getsignal(signal.SIGALRM) is before
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_a_hang_in_reset_fails_that_trial(empty_world):
    planner = Scripted(lambda i, obs: go_to_goal(obs), reset=lambda i: i == 0 and busy_loop())
    trials = run(empty_world, planner)
    assert [t["outcome"] for t in trials] == ["planner_error", "success"]
    assert trials[0]["reason"] == "reset ran past the 0.3 s step deadline"


def test_a_slow_answer_is_late_even_where_no_alarm_can_fire(empty_world):
    """Off the main thread signals cannot interrupt; a call that returns late still fails."""

    def slow_once(i, obs):
        if i == 0:
            time.sleep(0.5)
        return go_to_goal(obs)

    result = {}
    worker = threading.Thread(
        target=lambda: result.update(trials=run(empty_world, Scripted(slow_once)))
    )
    worker.start()
    worker.join(60)
    trials = result["trials"]
    assert trials[0]["outcome"] == "planner_error"
    assert trials[0]["reason"] == "act ran past the 0.3 s step deadline"
    assert trials[1]["outcome"] == "success"


def test_no_deadline_lets_a_slow_planner_finish(empty_world):
    def slow_once(i, obs):
        if i == 0 and not hasattr(slow_once, "done"):
            slow_once.done = True
            time.sleep(0.5)
        return go_to_goal(obs)

    trials = run(empty_world, Scripted(slow_once), deadline=None)
    assert [t["outcome"] for t in trials] == ["success", "success"]


class Weird:
    def __array__(self, dtype=None, copy=None):
        raise RuntimeError("no array for you")


GARBAGE = [
    ("fast", "not two numbers"),
    (("0.5", "0.1"), "not two numbers"),  # numbers as text are not numbers
    ((True, False), "not two numbers"),
    (None, "not two numbers"),
    ({"v": 0.5, "omega": 0.0}, "not two numbers"),
    ([[0.5, 0.1], 0.0], "not (v, omega)"),
    ((0.5 + 1j, 0.0), "not two numbers"),
    (np.zeros((2, 2)), "shape (2, 2)"),
    ((x for x in (0.5, 0.1)), "not two numbers"),
    (Weird(), "act raised RuntimeError: no array for you"),
    (list(range(10_000)), "shape (10000,)"),
]


@pytest.mark.parametrize(("answer", "reason"), GARBAGE, ids=lambda v: repr(v)[:30])
def test_a_garbage_command_fails_its_trial_with_a_short_reason(empty_world, answer, reason):
    planner = Scripted(lambda i, obs: answer if i == 0 else go_to_goal(obs))
    trials = run(empty_world, planner)
    assert trials[0]["outcome"] == "planner_error"
    assert reason in trials[0]["reason"]
    assert len(trials[0]["reason"]) < 200  # a huge answer is abbreviated, not dumped
    assert trials[1]["outcome"] == "success"


def test_huge_but_finite_commands_are_clipped_not_refused(empty_world):
    trials = run(
        empty_world, Scripted(lambda i, obs: (1e300, -1e300) if i == 0 else go_to_goal(obs))
    )
    assert trials[0]["outcome"] != "planner_error"
