"""Results on disk: the sweep's configuration, one JSON line per trial, summaries.

An output folder holds

* ``sweep.json``: format version, the versions of everything that decides results, the
  platform fingerprint of the machine that started it (`crowdnav_bench.eval.platform`), the
  command line and every run's full spec; written once when the sweep starts.
* ``trials.jsonl``: one record per finished trial and one per finished run, appended, flushed
  and fsynced as they happen, so a killed sweep loses at most the trial in progress.
* ``summary.json`` and ``summary.csv``: per-run figures (each naming the platform it ran on)
  and per-group figures with 95% intervals (`crowdnav_bench.eval.stats`), rewritten
  (atomically) after every finished run.

Reading back checks everything: a last line cut off mid-write (a kill) is dropped with a note;
anything else that does not parse or does not fit the sweep is a `ResultsError` naming the
file, the line and the problem, and nothing on disk is touched.
"""

from __future__ import annotations

import csv
import importlib.metadata
import io
import json
import os
import platform
import subprocess
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from crowdnav_bench.eval.platform import fingerprint_id
from crowdnav_bench.eval.spec import RunSpec
from crowdnav_bench.eval.stats import aggregate

FORMAT = "crowdnav_bench.results/1"
SWEEP, TRIALS, SUMMARY_JSON, SUMMARY_CSV = (
    "sweep.json",
    "trials.jsonl",
    "summary.json",
    "summary.csv",
)
TRIAL_KEYS = ("run_id", "trial", "outcome", "success", "time", "path_length", "compute_us")
RUN_KEYS = ("run_id", "spec", "metrics", "timing")
VERSIONED = ("crowdnav-bench", "numpy", "scipy", "numba", "pymunk", "gymnasium", "torch")


class ResultsError(ValueError):
    """Unusable output folder or results file; the message is one line."""


def versions() -> dict[str, str | None]:
    """Versions that decide results, read from installed metadata (nothing is imported)."""
    found: dict[str, str | None] = {"python": platform.python_version()}
    for dist in VERSIONED:
        try:
            found[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            found[dist] = None
    found["platform"] = platform.platform()
    found["git_commit"] = _git("rev-parse", "HEAD")
    # "-dirty" when the checkout had uncommitted changes: the commit alone does not say the code
    found["git_describe"] = _git("describe", "--always", "--dirty")
    return found


def weights_differ(runs: Sequence[Mapping[str, Any]]) -> str | None:
    """None when the runs (one cell's) that record their weight files all loaded the same
    ones, else what differs. Runs recorded before records carried weights are not checked."""
    first: dict[str, tuple[str, Any]] = {}
    for run in runs:
        weights = run.get("config", {}).get("planner", {}).get("weights")
        if weights is not None:
            first.setdefault(json.dumps(weights, sort_keys=True), (run["run_id"], weights))
    if len(first) < 2:
        return None
    return "runs loaded different weights: " + "; ".join(
        f"{run_id}: {weights}" for run_id, weights in first.values()
    )


def _git(*args: str) -> str | None:
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", *args], cwd=here, capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


@dataclass
class Stored:
    """What an output folder already holds."""

    trials: dict[str, dict[int, dict]] = field(default_factory=dict)
    runs: dict[str, dict] = field(default_factory=dict)
    repaired_tail: bool = False


class ResultsStore:
    def __init__(self, out: str | os.PathLike):
        self.out = Path(out)

    @property
    def trials_path(self) -> Path:
        return self.out / TRIALS

    def has_results(self) -> bool:
        return (self.out / SWEEP).exists() or self.trials_path.exists()

    # ----------------------------------------------------------------- creating
    def check_writable(self) -> None:
        try:
            self.out.mkdir(parents=True, exist_ok=True)
            probe = self.out / ".write-test"
            probe.write_text("ok")
            probe.unlink()
        except OSError as exc:
            raise ResultsError(f"cannot write to --out {self.out}: {exc.strerror or exc}") from exc

    def start(self, sweep: Mapping[str, Any]) -> None:
        """A new sweep: write its configuration; refuse to mix with results already there."""
        self.check_writable()
        if self.has_results():
            raise ResultsError(
                f"{self.out} already holds results; pass --resume to finish them or choose "
                f"another --out"
            )
        _atomic_write(self.out / SWEEP, json.dumps({"format": FORMAT, **sweep}, indent=2))
        self.trials_path.touch()

    def read_sweep(self) -> dict[str, Any]:
        path = self.out / SWEEP
        if not path.exists():
            what = (
                "holds trials.jsonl but no sweep.json"
                if self.trials_path.exists()
                else "has no results"
            )
            raise ResultsError(f"cannot resume: {self.out} {what}")
        try:
            sweep = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise ResultsError(f"corrupt results file {path}: {_first_line(exc)}") from exc
        if not isinstance(sweep, dict) or sweep.get("format") != FORMAT or "runs" not in sweep:
            raise ResultsError(f"corrupt results file {path}: not a {FORMAT} sweep")
        return sweep

    # ----------------------------------------------------------------- reading
    def load(self, specs: Sequence[RunSpec]) -> Stored:
        """Parse and check trials.jsonl against the sweep's specs; repair a cut-off last line."""
        goals = {s.run_id: s.goals for s in specs}
        stored = Stored()
        if not self.trials_path.exists():
            return stored
        data = self.trials_path.read_bytes()
        lines = data.split(b"\n")
        tail = lines.pop()  # b"" when the file ends with a newline
        keep = len(data)
        for number, raw in enumerate(lines, 1):
            record = self._parse(raw, number)
            self._add(stored, record, goals, number)
        if tail:
            try:
                self._add(stored, self._parse(tail, len(lines) + 1), goals, len(lines) + 1)
            except ResultsError:
                keep = len(data) - len(tail)  # a write cut off by a kill: the trial reruns
                stored.repaired_tail = True
        for run_id in stored.runs:
            if len(stored.trials.get(run_id, {})) != goals[run_id]:
                raise ResultsError(
                    f"corrupt results file {self.trials_path}: run {run_id} is marked finished "
                    f"but has {len(stored.trials.get(run_id, {}))} of {goals[run_id]} trials"
                )
        if stored.repaired_tail:
            with open(self.trials_path, "r+b") as f:
                f.truncate(keep)
        return stored

    def _parse(self, raw: bytes, number: int) -> dict:
        try:
            record = json.loads(raw)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise ResultsError(
                f"corrupt results file {self.trials_path} line {number}: {_first_line(exc)}"
            ) from exc
        if not isinstance(record, dict):
            raise ResultsError(
                f"corrupt results file {self.trials_path} line {number}: not an object"
            )
        return record

    def _add(self, stored: Stored, record: dict, goals: dict[str, int], number: int) -> None:
        where = f"corrupt results file {self.trials_path} line {number}"
        kind = record.get("type")
        keys = TRIAL_KEYS if kind == "trial" else RUN_KEYS if kind == "run" else None
        if keys is None:
            raise ResultsError(f"{where}: unknown record type {kind!r}")
        missing = [k for k in keys if k not in record]
        if missing:
            raise ResultsError(f"{where}: {kind} record lacks {', '.join(missing)}")
        run_id = record["run_id"]
        if run_id not in goals:
            raise ResultsError(f"{where}: run {run_id!r} is not part of this sweep")
        if kind == "run":
            if run_id in stored.runs:
                raise ResultsError(f"{where}: run {run_id} recorded twice")
            stored.runs[run_id] = record
            return
        index = record["trial"]
        if not isinstance(index, int) or not 0 <= index < goals[run_id]:
            raise ResultsError(f"{where}: trial index {index!r} out of range")
        trials = stored.trials.setdefault(run_id, {})
        if index in trials:
            raise ResultsError(f"{where}: trial {index} of run {run_id} recorded twice")
        trials[index] = record

    # ----------------------------------------------------------------- writing
    def append(self, record: Mapping[str, Any]) -> None:
        line = json.dumps(record, sort_keys=True, allow_nan=False) + "\n"
        with open(self.trials_path, "a", encoding="utf-8") as f:
            f.write(line)
            f.flush()
            os.fsync(f.fileno())

    def write_summary(
        self, sweep: Mapping[str, Any], specs: Sequence[RunSpec], runs: Mapping[str, dict]
    ) -> dict:
        summary = build_summary(sweep, specs, runs)
        _atomic_write(self.out / SUMMARY_JSON, json.dumps(summary, indent=2, sort_keys=True))
        _atomic_write(self.out / SUMMARY_CSV, summary_csv(summary))
        return summary


def build_summary(
    sweep: Mapping[str, Any], specs: Sequence[RunSpec], runs: Mapping[str, dict]
) -> dict:
    """Per-run figures in sweep order and per-group (all but the seed) means over seeds."""
    done = [runs[s.run_id] for s in specs if s.run_id in runs]
    groups: dict[tuple, list] = {}
    for spec in specs:
        if spec.run_id in runs:
            groups.setdefault(spec.group, []).append(runs[spec.run_id])
    return {
        "format": FORMAT,
        "complete": len(done) == len(specs),
        "pending": [s.run_id for s in specs if s.run_id not in runs],
        "versions": sweep.get("versions"),
        "fingerprint": sweep.get("fingerprint"),
        "platforms": {
            fingerprint_id(r["platform"]): r["platform"] for r in done if "platform" in r
        },
        "options": sweep.get("options"),
        "runs": [
            {k: r[k] for k in ("run_id", "spec", "metrics", "timing", "config") if k in r}
            | ({"platform": fingerprint_id(r["platform"])} if "platform" in r else {})
            for r in done
        ],
        "groups": [
            {"planner": g[0], "world": g[1], "peds": g[2], "mode": g[3], **aggregate(members)}
            for g, members in groups.items()
        ],
    }


def deterministic_view(summary: Mapping[str, Any]) -> dict:
    """The summary without wall-clock measurements: equal across executors and reruns."""
    runs = [{k: r[k] for k in ("run_id", "spec", "metrics")} for r in summary["runs"]]
    groups = [{k: v for k, v in g.items() if k != "timing"} for g in summary["groups"]]
    return {"runs": runs, "groups": groups, "pending": summary["pending"]}


def summary_csv(summary: Mapping[str, Any]) -> str:
    """One row per run, then a mean and a ci95 row per group; config and versions as JSON."""
    buf = io.StringIO()
    rows = []
    for run in summary["runs"]:
        spec = run["spec"]
        # Sorted: runs read back from trials.jsonl have sorted keys, fresh ones do not, and the
        # file must not depend on whether the sweep was resumed.
        rows.append({"kind": "run", **_spec_columns(spec), **dict(sorted(run["metrics"].items())),
                     **dict(sorted(run["timing"].items())),
                     "config": json.dumps(run.get("config"), sort_keys=True)})  # fmt: skip
    for group in summary["groups"]:
        base = {"planner": group["planner"], "world": group["world"], "peds": group["peds"],
                "mode": group["mode"], "seed": " ".join(map(str, group["seeds"]))}  # fmt: skip
        for kind in ("mean", "ci95"):
            values = {k: v[kind] for part in ("metrics", "timing") for k, v in group[part].items()}
            rows.append({"kind": kind, **base, **values})
    versions = json.dumps(summary.get("versions"), sort_keys=True)
    columns: list[str] = []
    for row in rows:
        row["versions"] = versions
        columns += [c for c in row if c not in columns]
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


def _spec_columns(spec: Mapping[str, Any]) -> dict:
    mode = ("global" if spec["global_plan"] else "noglobal") + (
        "-changed" if spec["changed_map"] else ""
    )
    return {"planner": spec["planner"], "world": spec["world"], "peds": spec["peds"], "mode": mode,
            "seed": spec["seed"], "goals": spec["goals"], "time_limit": spec["time_limit"],
            "planner_settings": spec["planner_settings"]}  # fmt: skip


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text if text.endswith("\n") else text + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _first_line(exc: BaseException) -> str:
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def command_line() -> list[str]:
    return list(sys.argv)
