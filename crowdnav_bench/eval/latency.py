"""Where a run's compute latencies come from: its setting, or the records of an earlier run.

A run with a latency (`RunSpec.latency`, crowdnav_bench.envs.latency) stores every planner
call's latency, in whole microseconds, in its trial records (``latency_us``). A ``measured``
run cannot repeat by itself (the latencies are wall-clock times); `replay_specs` turns the runs
of a finished results folder into specs that take exactly those latencies
(``crowdnav-eval --replay-latency RESULTS``), and the sweep driver does the same for the
stored trials of a ``measured`` run it resumes, so both reproduce the stored records bit for
bit.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from crowdnav_bench.envs.latency import Latency, parse_latency
from crowdnav_bench.eval.results import ResultsError, ResultsStore
from crowdnav_bench.eval.spec import RunSpec, canonical_json


class ReplayError(RuntimeError):
    """A replayed run called its planner other than the recorded run did."""


class TrialLatency:
    """The latencies of one trial's planner calls, in order."""

    def __init__(self, latency: Latency, trial: int, replayed: list[int] | None):
        self.latency, self.trial, self.replayed = latency, trial, replayed
        self.used: list[int] = []

    def next(self, wall_seconds: float) -> int:
        """The latency of the call just made (``wall_seconds`` of wall time)."""
        if self.replayed is None:
            value = self.latency.latency_us(wall_seconds)
        elif len(self.used) < len(self.replayed):
            value = int(self.replayed[len(self.used)])
        else:
            raise ReplayError(
                f"trial {self.trial} calls its planner more than the {len(self.replayed)} times "
                "recorded: the replayed run differs from the recorded one"
            )
        self.used.append(value)
        return value

    def finish(self) -> list[int]:
        """The latencies used; a replay must have used every recorded one."""
        if self.replayed is not None and len(self.used) != len(self.replayed):
            raise ReplayError(
                f"trial {self.trial} called its planner {len(self.used)} times, the recorded "
                f"run {len(self.replayed)}: the replayed run differs from the recorded one"
            )
        return self.used


class LatencyPlan:
    """A run's latencies, trial after trial (the protocols run trials in index order)."""

    def __init__(self, latency: Latency, replay: str = ""):
        self.latency = latency
        self.replay: dict[int, list[int]] = (
            {int(k): v for k, v in json.loads(replay).items()} if replay else {}
        )
        self.trials = 0

    @classmethod
    def of(cls, spec: RunSpec) -> LatencyPlan:
        return cls(parse_latency(spec.latency), spec.replay_latency)

    def next_trial(self) -> TrialLatency:
        i, self.trials = self.trials, self.trials + 1
        return TrialLatency(self.latency, i, self.replay.get(i))

    def provenance(self) -> dict[str, Any]:
        """What the run record says of its latencies."""
        replayed = sorted(self.replay)
        return {
            "setting": self.latency.text,
            "replayed_trials": replayed,
            # a measured run repeats only where its latencies were replayed from records
            "repeatable": self.latency.repeatable or len(replayed) >= self.trials,
        }


def replay_of(trials: Mapping[int, Mapping[str, Any]]) -> str:
    """``RunSpec.replay_latency`` of stored trial records (trial index -> record)."""
    latencies = {}
    for i, record in sorted(trials.items()):
        if "latency_us" not in record:
            raise ValueError(f"trial {i} of run {record.get('run_id')} records no latencies")
        latencies[str(i)] = [int(v) for v in record["latency_us"]]
    return canonical_json(latencies)


def replay_specs(results: str | Path) -> tuple[list[RunSpec], dict[str, Any]]:
    """The runs of the finished sweep in ``results``, each to take its recorded latencies, and
    that sweep's stored options. A `ResultsError` (one line) when there is nothing to replay."""
    store = ResultsStore(results)
    sweep = store.read_sweep()
    specs = [RunSpec.from_dict(r) for r in sweep["runs"]]
    stored = store.load(specs)
    out = []
    for spec in specs:
        if parse_latency(spec.latency).kind == "none":
            raise ResultsError(
                f"--replay-latency {results}: run {spec.run_id} ran lock-step (latency none), "
                "it has no latencies to replay"
            )
        if spec.run_id not in stored.runs:
            raise ResultsError(f"--replay-latency {results}: run {spec.run_id} is not finished")
        try:
            out.append(replace(spec, replay_latency=replay_of(stored.trials[spec.run_id])))
        except ValueError as exc:
            raise ResultsError(f"--replay-latency {results}: {exc}") from exc
    return out, dict(sweep.get("options") or {})
