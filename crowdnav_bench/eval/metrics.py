"""Metrics of one trial and of one run (20 trials); groups of runs are `stats.aggregate`.

Definitions (docs/evaluator.md): two success rates, the robot's own (``success_rate``: goal
reached with no robot-caused or static collision, within the time limit) and the paper's
(``paper_success_rate``: goal reached with no contact at all, whoever caused it), plus the
pedestrian-caused contacts; time, path length and speed average over the robot's own successful
trials (the paper's convention); social metrics cover every trial; compute time is wall-clock
per `act` call, reported apart from everything else because it is the one measurement that
cannot repeat bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from crowdnav_bench.eval.social_metrics import social_summary

PERSONAL_SPACE = 1.2  # m, gap between the robot's and a pedestrian's discs (Hall's zone)
FAILURES = ("pedestrian_collision", "static_collision", "timeout", "planner_error")


class TrialMeter:
    """Accumulates one trial's measurements step by step."""

    def __init__(self, start_pose: Sequence[float], goal: Sequence[float], dt: float, social=None):
        self.social = social  # a social_metrics.SocialMeter, stepped by the protocol, or None
        self.start = np.asarray(start_pose, dtype=float)
        self.goal = np.asarray(goal, dtype=float)
        self.dt = dt
        self.prev = self.start.copy()
        self.path_length = 0.0
        self.rotation = 0.0
        self.min_gap = math.inf
        self.personal_time = 0.0
        self.compute_us: list[int] = []
        self.contacts: list[dict[str, Any]] = []
        self.steps = 0

    def step(
        self, pose: np.ndarray, min_gap: float, compute_s: float | None,
        contacts: Sequence[dict] = (),
    ) -> None:  # fmt: skip
        """One control step: the pose after it, the smallest gap to a pedestrian, the planner's
        wall time (None: a step the planner was not called in, busy under a latency), and the
        contacts that began in it (``info["contacts"]``)."""
        self.contacts.extend(contacts)
        self.path_length += math.hypot(pose[0] - self.prev[0], pose[1] - self.prev[1])
        self.rotation += abs(math.remainder(pose[2] - self.prev[2], 2 * math.pi))
        self.prev = np.asarray(pose, dtype=float).copy()
        self.min_gap = min(self.min_gap, float(min_gap))
        if min_gap < PERSONAL_SPACE:
            self.personal_time += self.dt
        if compute_s is not None:
            self.compute_us.append(round(compute_s * 1e6))
        self.steps += 1

    def path_irregularity(self) -> float | None:
        """Rotation beyond what facing the goal once needs, per metre (Guzzi et al. 2013)."""
        if self.path_length < 1e-6:
            return None
        dx, dy = self.goal - self.start[:2]
        needed = abs(math.remainder(math.atan2(dy, dx) - self.start[2], 2 * math.pi))
        return max(self.rotation - needed, 0.0) / self.path_length

    def record(self, outcome: str, trial_time: float, reason: str | None) -> dict[str, Any]:
        success = outcome == "success"
        pedestrian_caused = sum(c["cause"] == "pedestrian" for c in self.contacts)
        return {
            "outcome": outcome,
            "success": success,
            "paper_success": success and not self.contacts,
            "pedestrian_contacts": pedestrian_caused,
            "contacts": self.contacts,
            "reason": reason,
            "time": trial_time,
            "steps": self.steps,
            "path_length": self.path_length,
            "speed": self.path_length / trial_time if trial_time > 0 else 0.0,
            "min_pedestrian_distance": None if math.isinf(self.min_gap) else self.min_gap,
            "personal_space_time": round(self.personal_time, 9),
            "path_irregularity": self.path_irregularity(),
            "start": self.start.tolist(),
            "goal": self.goal.tolist(),
            "end": self.prev.tolist(),
            "compute_us": self.compute_us,
            **(self.social.record(success, self.path_length) if self.social else {}),
        }


def _mean(values: Sequence[float]) -> float | None:
    return float(np.mean(values)) if len(values) else None


def run_summary(trials: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The paper's per-run figures from its trial records (ordered by trial index)."""
    ok = [t for t in trials if t["success"]]
    outcomes = [t["outcome"] for t in trials]
    gaps = [
        t["min_pedestrian_distance"] for t in trials if t["min_pedestrian_distance"] is not None
    ]
    total_time = sum(t["time"] for t in trials)
    irregular = [t["path_irregularity"] for t in ok if t["path_irregularity"] is not None]
    paper_ok = sum(t["paper_success"] for t in trials)
    contacts = sum(t["pedestrian_contacts"] for t in trials)
    metrics = {
        "trials": len(trials),
        "successes": len(ok),
        "success_rate": len(ok) / len(trials) if trials else None,
        "paper_successes": paper_ok,
        "paper_success_rate": paper_ok / len(trials) if trials else None,
        "pedestrian_caused_contacts": contacts,
        "pedestrian_contacts_per_trial": contacts / len(trials) if trials else None,
        "avg_time": _mean([t["time"] for t in ok]),
        "avg_path_length": _mean([t["path_length"] for t in ok]),
        "avg_speed": _mean([t["speed"] for t in ok]),
        **{f"{name}s": outcomes.count(name) for name in FAILURES},
        "min_pedestrian_distance": min(gaps) if gaps else None,
        "mean_min_pedestrian_distance": _mean(gaps),
        "personal_space_time": round(sum(t["personal_space_time"] for t in trials), 9),
        "personal_space_fraction": (
            sum(t["personal_space_time"] for t in trials) / total_time if total_time else None
        ),
        "path_irregularity": _mean(irregular),
        "sim_time": round(total_time, 9),
        **social_summary(trials),
    }
    steps = np.concatenate([np.asarray(t["compute_us"], float) for t in trials] or [np.zeros(0)])
    timing = {
        "compute_median_ms": float(np.median(steps)) / 1e3 if len(steps) else None,
        "compute_p95_ms": float(np.percentile(steps, 95)) / 1e3 if len(steps) else None,
        "compute_steps": len(steps),
    }
    return {"metrics": metrics, "timing": timing}
