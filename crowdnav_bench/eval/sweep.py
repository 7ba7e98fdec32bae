"""The driver of a sweep: fan runs out, write every record as it arrives, resume.

Records arrive from the executor in whatever order the runs finish; files are keyed by run id
and trial index and summaries are built in the sweep's own order, so the summary is the same
whichever executor and worker count produced it. On ``resume`` finished runs are kept, and a
run that was cut off mid-way is run again from its start (the crowd's state at the cut is not
stored, and re-running is exact): trials already on disk are checked against the rerun's and
only the missing ones are appended.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from crowdnav_bench.envs.latency import parse_latency
from crowdnav_bench.eval import executors
from crowdnav_bench.eval.latency import replay_of
from crowdnav_bench.eval.platform import differences, fingerprint
from crowdnav_bench.eval.results import ResultsError, ResultsStore, Stored
from crowdnav_bench.eval.spec import RunSpec

WALL_CLOCK_FIELDS = ("compute_us",)  # the only trial fields allowed to differ on a rerun


@dataclass
class SweepOutcome:
    summary: dict[str, Any]
    errors: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def events_for(
    specs: Sequence[RunSpec],
    executor: str,
    workers: int,
    ray_address: str | None = None,
    record: Mapping[str, str] | None = None,
) -> Iterator[dict]:
    if not specs:
        return iter(())
    if executor == "ray":
        return executors.run_ray(specs, workers, ray_address, record)
    if workers <= 1:
        return executors.run_inline(specs, record)
    return executors.run_pool(specs, min(workers, len(specs)), record)


def run_sweep(
    specs: Sequence[RunSpec],
    store: ResultsStore,
    sweep: Mapping[str, Any],
    *,
    executor: str = "local",
    workers: int = 1,
    resume: bool = False,
    progress: bool = True,
    ray_address: str | None = None,
    record: Mapping[str, str] | None = None,
    mix_platforms: bool = False,
) -> SweepOutcome:
    """Run every spec not yet finished in ``store``; return the final summary.

    ``record`` maps run ids to rerun recording files (``--record``). The sweep records this
    machine's platform fingerprint when it starts; resuming it with runs still to do on a
    platform with another fingerprint is refused unless ``mix_platforms``.
    """
    outcome = SweepOutcome(summary={})
    if resume:
        stored = store.load(specs)
        started = store.read_sweep()
        started_on = started.get("fingerprint")
        if check_platform(store, specs, stored, mix_platforms):
            outcome.notes.append(f"finishing {store.out} on another platform (--mix-platforms)")
        # The summary names the versions the sweep started with (sweep.json), not the resuming
        # checkout's: runs finished earlier were made with those.
        sweep = {**sweep, "versions": started.get("versions", sweep.get("versions"))}
    else:
        started_on = fingerprint()
        store.start({**sweep, "fingerprint": started_on})
        stored = Stored()
    sweep = {**sweep, "fingerprint": started_on}
    if stored.repaired_tail:
        outcome.notes.append(f"dropped a trial record cut off mid-write in {store.trials_path}")
    runs = dict(stored.runs)
    pending = [_replaying(s, stored.trials.get(s.run_id)) for s in specs if s.run_id not in runs]
    todo = sum(s.goals - len(stored.trials.get(s.run_id, {})) for s in pending)
    bar = _progress(todo, len(specs) - len(pending), len(specs), progress)
    broken: set[str] = set()
    goals = {s.run_id: s.goals for s in specs}
    seen: dict[str, int] = {}
    try:
        for event in events_for(pending, executor, workers, ray_address, record):
            run_id, kind = event["run_id"], event["type"]
            if kind == "trial":
                seen[run_id] = seen.get(run_id, 0) + 1
                known = stored.trials.get(run_id, {}).get(event["trial"])
                if known is None:
                    store.append(event)
                    bar.update(1)
                elif not _reproduces(known, event):
                    broken.add(run_id)
                    outcome.errors.append(
                        f"run {run_id} trial {event['trial']} differs from the stored record "
                        f"(code or dependencies changed since it was written?); run not finished"
                    )
            elif kind == "run" and run_id not in broken:
                store.append(event)
                runs[run_id] = event
                store.write_summary(sweep, specs, runs)
                bar.set_postfix_str(f"runs {len(runs)}/{len(specs)}")
            elif kind == "error":
                outcome.errors.append(f"run {run_id} failed: {event['message']}")
                left = goals[run_id] - max(seen.get(run_id, 0), len(stored.trials.get(run_id, {})))
                bar.update(max(left, 0))
    finally:
        bar.close()
    outcome.summary = store.write_summary(sweep, specs, runs)
    return outcome


def _replaying(spec: RunSpec, trials: Mapping[int, Mapping[str, Any]] | None) -> RunSpec:
    """A ``measured``-latency run cut off mid-way cannot repeat its stored trials by itself
    (wall-clock latencies): it reruns them with their recorded latencies, then measures on."""
    if not trials or spec.replay_latency or parse_latency(spec.latency).repeatable:
        return spec
    return replace(spec, replay_latency=replay_of(trials))


def _reproduces(stored: Mapping[str, Any], fresh: Mapping[str, Any]) -> bool:
    """Whether a rerun trial gives every figure of the stored record (wall-clock ones aside).
    Figures the code added since the record was written may be new; none may be missing."""
    kept = [k for k in stored if k not in WALL_CLOCK_FIELDS]
    if any(k not in fresh for k in kept):
        return False
    return json.dumps({k: stored[k] for k in kept}, sort_keys=True) == json.dumps(
        {k: fresh[k] for k in kept}, sort_keys=True
    )


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def set_postfix_str(self, s: str) -> None:
        pass

    def close(self) -> None:
        pass


def _progress(total: int, done_runs: int, runs: int, enabled: bool):
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    bar = tqdm(total=total, unit="trial", desc="trials", file=sys.stderr, dynamic_ncols=True)
    bar.set_postfix_str(f"runs {done_runs}/{runs}")
    return bar


def check_platform(
    store: ResultsStore, specs: Sequence[RunSpec], stored: Stored, mix_platforms: bool
) -> bool:
    """Whether resuming would add runs from a platform other than the one that started the
    sweep; a `ResultsError` (one line naming what differs) unless ``mix_platforms``. A sweep
    with nothing left to run rereads anywhere."""
    if all(s.run_id in stored.runs for s in specs):
        return False
    started_on, here = store.read_sweep().get("fingerprint"), fingerprint()
    if started_on == here:
        return False
    if not mix_platforms:
        if started_on is None:
            what = "records no platform fingerprint (it predates them)"
        else:
            what = f"was started on another platform ({'; '.join(differences(started_on, here))})"
        raise ResultsError(f"{store.out} {what}; pass --mix-platforms to finish it here anyway")
    return True
