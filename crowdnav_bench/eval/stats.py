"""Intervals and paired comparisons that use every trial, not a t-interval over a few seed means.

A run is 20 trials on one seed. Its trials are not independent: they share one crowd, which
carries on from goal to goal, so a crowd that is dense where the route runs hurts every trial of
that seed. Two planners run on the same seed meet the same initial crowd, so they can be
compared seed by seed (and trial by trial).

* **Success rates** (`rate_interval`): the pooled rate over all trials of a group, with the
  hull (the union) of two 95 % intervals, the one the tables print:

  - the Wilson score interval over all trials, right if trials were independent and well
    behaved at 0 and 1, but blind to the crowd a seed's trials share;
  - a seed-clustered percentile bootstrap (resample seeds with replacement, pool their trials),
    which carries the between-seed spread but, with 5 or 10 seeds, runs narrow and collapses to
    a point when the seeds happen to agree (or the rate is 0 or 1).

  Taking the wider of a clustered and a conventional interval is the usual hedge when clusters
  are few (Angrist and Pischke, *Mostly Harmless Econometrics*, 8.2). With one seed there is
  nothing to resample: Wilson alone.
* **Other run-level figures** (`mean_interval`): the mean over runs with a Student-t interval
  (n - 1 degrees of freedom). The run is the unit of these figures (averages over its
  successful trials, counts per run), and with few runs the t-interval is the honest width; a
  bootstrap of 5 values would be narrower than the data allow.
* **Two planners on the same seeds** (`paired_comparison`): see its docstring.

Every bootstrap draws from `BOOTSTRAP_SEED`, so tables rebuild bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy import stats as sps

from crowdnav_bench.envs.versions import UNRECORDED_VERSION

LEVEL = 0.95
BOOTSTRAP_SEED = 18  # fixed: the same runs give the same intervals on every rebuild
BOOTSTRAP_RESAMPLES = 10_000
# Rate keys of a run's metrics -> (their count key, the trial record's boolean field).
RATES = {
    "success_rate": ("successes", "success"),
    "paper_success_rate": ("paper_successes", "paper_success"),
}
# Run-level figures that one seed's runs can compare trial by trial: run key -> (the trial
# record's key, whether the run figure totals its trials; otherwise it is the mean over the
# trials with a value), as `crowdnav_bench.eval.metrics.run_summary` makes them.
TRIAL_FIGURES = {
    "spl": ("spl", False), "mean_min_time_to_collision": ("min_time_to_collision", False),
    "mean_min_pedestrian_distance": ("min_pedestrian_distance", False),
    "mean_acceleration": ("mean_acceleration", False), "mean_jerk": ("mean_jerk", False),
    "mean_static_clearance": ("mean_static_clearance", False),
    "personal_space_time": ("personal_space_time", True), "stalled_time": ("stalled_time", True),
    "progress_failures": ("progress_failures", True),
    "intimate_zone_time": ("intimate_zone_time", True),
    "personal_zone_time": ("personal_zone_time", True),
    "social_zone_time": ("social_zone_time", True),
    "pedestrian_delay": ("pedestrian_delay", True),
}  # fmt: skip
# Spec fields two runs must share to be a pair (everything that shapes the task, not the planner).
PAIRED_FIELDS = ("world", "peds", "global_plan", "changed_map", "goals", "goal_tolerance",
                 "time_limit", "sim_overrides", "env_version", "latency")  # fmt: skip


# ----------------------------------------------------------------------------- intervals
def _z(level: float) -> float:
    return float(sps.norm.ppf(0.5 + level / 2))


def wilson(successes: int, trials: int, level: float = LEVEL) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (exactly 0 / 1 at the ends)."""
    if trials <= 0:
        raise ValueError(f"wilson: trials must be > 0, got {trials}")
    if not 0 <= successes <= trials:
        raise ValueError(f"wilson: successes must be 0..{trials}, got {successes}")
    z2 = _z(level) ** 2
    p = successes / trials
    centre = (p + z2 / (2 * trials)) / (1 + z2 / trials)
    half = math.sqrt(p * (1 - p) / trials + z2 / (4 * trials**2)) * math.sqrt(z2)
    half /= 1 + z2 / trials
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == trials else min(1.0, centre + half)
    return lo, hi


def _resamples(clusters: int) -> np.ndarray:
    """(BOOTSTRAP_RESAMPLES, clusters) cluster indices drawn with replacement, always the same."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    return rng.integers(0, clusters, size=(BOOTSTRAP_RESAMPLES, clusters))


def _percentiles(values: np.ndarray, level: float) -> tuple[float, float]:
    lo, hi = np.quantile(values, [0.5 - level / 2, 0.5 + level / 2])
    return float(lo), float(hi)


def cluster_bootstrap_rate(
    successes: Sequence[int], trials: Sequence[int], level: float = LEVEL
) -> tuple[float, float]:
    """Percentile interval of the pooled rate, resampling seeds (one entry per seed)."""
    k, n = np.asarray(successes, float), np.asarray(trials, float)
    if len(k) < 2:
        raise ValueError("cluster_bootstrap_rate: needs at least 2 seeds")
    idx = _resamples(len(k))
    return _percentiles(k[idx].sum(axis=1) / n[idx].sum(axis=1), level)


def rate_interval(
    successes: Sequence[int], trials: Sequence[int], level: float = LEVEL
) -> dict[str, Any]:
    """Pooled rate of a group's runs (one entry per seed) and the interval the tables print.

    ``lo``/``hi`` are the hull of Wilson and the seed-clustered bootstrap (Wilson alone with one
    seed); both parts are returned too.
    """
    if len(successes) != len(trials) or not len(trials):
        raise ValueError("rate_interval: needs one successes and one trials count per seed")
    total, n = int(sum(successes)), int(sum(trials))
    lo, hi = w = wilson(total, n, level)
    boot = None
    if len(trials) > 1:
        boot = cluster_bootstrap_rate(successes, trials, level)
        lo, hi = min(lo, boot[0]), max(hi, boot[1])
    return {"rate": total / n, "lo": lo, "hi": hi, "successes": total, "trials": n,
            "wilson": w, "bootstrap": boot}  # fmt: skip


def t_interval(values: Sequence[float], level: float = LEVEL) -> tuple[float, float | None]:
    """Mean and half-width of the Student-t interval (None with fewer than two values)."""
    arr = np.asarray(values, dtype=float)
    mean = float(arr.mean())
    if len(arr) < 2:
        return mean, None
    half = sps.t.ppf(0.5 + level / 2, len(arr) - 1) * arr.std(ddof=1) / math.sqrt(len(arr))
    return mean, float(half)


def mean_interval(values: Sequence[float], level: float = LEVEL) -> dict[str, Any]:
    """Mean over runs of a run-level figure with its t-interval (lo/hi None with one run)."""
    mean, half = t_interval(values, level)
    lo, hi = (None, None) if half is None else (mean - half, mean + half)
    return {"mean": mean, "ci95": half, "lo": lo, "hi": hi, "n": len(values)}


# ----------------------------------------------------------------------------- aggregate
def _count(metrics: Mapping[str, Any], key: str) -> int | None:
    """A run's count behind a rate: its count key, or rate x trials where that is missing."""
    count_key = RATES.get(key, (None,))[0]
    if count_key in metrics:
        return int(metrics[count_key])
    value = metrics[key] * metrics["trials"]
    if abs(value - round(value)) > 1e-6:
        raise ValueError(f"metric {key}={metrics[key]!r} is not a count over {metrics['trials']}")
    return round(value)


def aggregate(runs: Sequence[Mapping[str, Any]], level: float = LEVEL) -> dict[str, Any]:
    """Every run-level figure of a group of runs (one per seed): {seeds, metrics, timing}.

    Each figure is ``{"mean", "ci95", "lo", "hi", "n"}`` (``n``: runs with a value). A rate over
    trials (a ``*_rate`` key beside ``trials``) gets its pooled rate over all trials as
    ``mean``, the `rate_interval` as ``lo``/``hi``, ``ci95`` as the larger distance from the
    mean to either end (a symmetric summary; rate intervals are not symmetric), and the pooled
    ``successes`` and ``trials``. Everything else: `mean_interval`.
    """
    if not runs:
        raise ValueError("aggregate: no runs")
    out: dict[str, Any] = {"seeds": [r["spec"]["seed"] for r in runs]}
    for part in ("metrics", "timing"):
        fields = {}
        for key in runs[0][part]:
            have = [r[part] for r in runs if r[part].get(key) is not None]
            if not have:
                fields[key] = {"mean": None, "ci95": None, "lo": None, "hi": None, "n": 0}
            elif part == "metrics" and key.endswith("_rate") and "trials" in have[0]:
                got = rate_interval([_count(m, key) for m in have], [m["trials"] for m in have])
                mean = got["rate"]
                fields[key] = {"mean": mean, "ci95": max(mean - got["lo"], got["hi"] - mean),
                               "lo": got["lo"], "hi": got["hi"], "n": len(have),
                               "successes": got["successes"], "trials": got["trials"]}  # fmt: skip
            else:
                fields[key] = mean_interval([m[key] for m in have], level)
        out[part] = fields
    return out


# ----------------------------------------------------------------------------- paired
def mcnemar(pairs: Sequence[tuple[bool, bool]], level: float = LEVEL) -> dict[str, Any]:
    """Exact McNemar test on trial pairs (a's outcome, b's outcome).

    Only discordant pairs count: ``a_only`` (a succeeded, b failed) and ``b_only``. Under "no
    difference" a_only ~ Binomial(a_only + b_only, 1/2); ``p`` is the two-sided p-value
    (twice the smaller tail, at most 1). ``lo``/``hi``: the interval for the difference in
    success rate that goes with it, (discordant / trials) x (2 pi - 1) over the Clopper-Pearson
    interval of pi, so it excludes 0 exactly when p < 1 - level. With no discordant pair it
    is +-(the Wilson upper bound of a share 0 of n), not a point.
    """
    n = len(pairs)
    if not n:
        raise ValueError("mcnemar: no trial pairs")
    a_only = sum(1 for a, b in pairs if a and not b)
    b_only = sum(1 for a, b in pairs if b and not a)
    m = a_only + b_only
    if m == 0:  # no discordant pair: the share that could differ is below Wilson's bound
        bound = wilson(0, n, level)[1]
        return {"a_only": 0, "b_only": 0, "p": 1.0, "lo": -bound, "hi": bound}
    tail = min(sps.binom.cdf(a_only, m, 0.5), sps.binom.sf(a_only - 1, m, 0.5))
    alpha = 1 - level
    pi_lo = 0.0 if a_only == 0 else float(sps.beta.ppf(alpha / 2, a_only, m - a_only + 1))
    pi_hi = 1.0 if a_only == m else float(sps.beta.ppf(1 - alpha / 2, a_only + 1, m - a_only))
    return {"a_only": a_only, "b_only": b_only, "p": float(min(1.0, 2 * tail)),
            "lo": m / n * (2 * pi_lo - 1), "hi": m / n * (2 * pi_hi - 1)}  # fmt: skip


def _by_seed(runs: Sequence[Mapping[str, Any]], side: str) -> dict[int, Mapping[str, Any]]:
    seeds: dict[int, Mapping[str, Any]] = {}
    for run in runs:
        seed = run["spec"]["seed"]
        if seed in seeds:
            raise ValueError(f"paired_comparison: runs_{side} has seed {seed} twice")
        seeds[seed] = run
    return seeds


def _check_pairing(a: dict[int, Mapping], b: dict[int, Mapping], vary=()) -> list[int]:
    if set(a) != set(b):
        raise ValueError(
            f"paired_comparison: seed sets differ: a has {sorted(a)}, b has {sorted(b)}"
        )
    if not a:
        raise ValueError("paired_comparison: no runs")
    for seed in sorted(a):
        sa, sb = a[seed]["spec"], b[seed]["spec"]
        for key in (k for k in PAIRED_FIELDS if k not in vary):
            va, vb = _spec_field(sa, key), _spec_field(sb, key)
            if va != vb:
                raise ValueError(f"paired_comparison: seed {seed}: spec field {key} differs: "
                                 f"{va!r} vs {vb!r}")  # fmt: skip
        ta, tb = a[seed]["metrics"]["trials"], b[seed]["metrics"]["trials"]
        if ta != tb:
            raise ValueError(f"paired_comparison: seed {seed}: {ta} vs {tb} trials")
    return sorted(a)


def _spec_field(spec: Mapping[str, Any], key: str) -> Any:
    if key == "env_version":  # specs stored before they carried one ran the same env
        return spec.get(key, UNRECORDED_VERSION)
    if key == "latency":  # lock-step specs leave it out
        return spec.get(key, "none")
    return spec.get(key)


def _matched_trials(runs_a, runs_b, trials_a, trials_b, seeds):
    """(seed, a's record, b's record) for every trial, seeds in order, trials by index."""
    for seed in seeds:
        ids = runs_a[seed]["run_id"], runs_b[seed]["run_id"]
        got = [trials.get(run_id) for trials, run_id in zip((trials_a, trials_b), ids, strict=True)]
        for side, run_id, records in zip("ab", ids, got, strict=True):
            if not records or len(records) != runs_a[seed]["metrics"]["trials"]:
                raise ValueError(f"paired_comparison: trials_{side} lacks trials of {run_id}")
        ra, rb = ({int(k): v for k, v in g.items()} for g in got)
        if set(ra) != set(rb):
            raise ValueError(f"paired_comparison: seed {seed}: trial indices differ")
        for i in sorted(ra):
            yield seed, ra[i], rb[i]


def _trial_pairs(runs_a, runs_b, trials_a, trials_b, seeds, field: str) -> list[tuple]:
    pairs = []
    for _, rec_a, rec_b in _matched_trials(runs_a, runs_b, trials_a, trials_b, seeds):
        for side, rec in (("a", rec_a), ("b", rec_b)):
            if not isinstance(rec.get(field), bool):
                raise ValueError(f"paired_comparison: trial {rec.get('trial')} of "
                                 f"{rec.get('run_id')} (runs_{side}) has no boolean "
                                 f"{field!r}")  # fmt: skip
        pairs.append((rec_a[field], rec_b[field]))
    return pairs


def _verdict(lo: float | None, hi: float | None, higher_is_better: bool) -> str | None:
    if lo is None:
        return None
    if lo > 0:
        return "ahead" if higher_is_better else "behind"
    if hi < 0:
        return "behind" if higher_is_better else "ahead"
    return "level"


def paired_comparison(
    runs_a: Sequence[Mapping[str, Any]],
    runs_b: Sequence[Mapping[str, Any]],
    trials_a: Mapping[str, Mapping[int, Mapping]] | None = None,
    trials_b: Mapping[str, Mapping[int, Mapping]] | None = None,
    metric: str = "success_rate",
    higher_is_better: bool = True,
    level: float = LEVEL,
    vary: Sequence[str] = (),
) -> dict[str, Any]:
    """Planner a minus planner b on the same seeds (same crowds), with a verdict for a.

    ``runs_*``: run records (``spec``, ``run_id``, ``metrics``), one per seed; the seed sets, the
    trial counts and the task (`PAIRED_FIELDS` of the spec) must match, or ValueError says
    where; ``vary`` names the fields that may differ, where the comparison is of one planner
    under two conditions (``("sim_overrides", "latency")``: experiments/robustness.py).
    ``trials_*``: run_id -> {trial index: trial record}, as `ResultsStore.load` returns.

    For a rate (`RATES`) the difference is pooled over all trials, and its interval is the hull
    of two 95 % intervals:

    * a paired seed-clustered bootstrap: resample seeds with replacement, the same resample for
      both planners, and pool each one's trials. It keeps the crowd a seed's trials share, but
      with few seeds it runs narrow, down to a point when every seed differs by the same count;
    * the exact McNemar interval on trial pairs matched by (seed, trial) (`mcnemar`, needs
      ``trials_*``), which counts every trial but takes them as independent.

    The verdict comes from that hull: "ahead" iff it lies wholly above 0 ("behind" wholly
    below, else "level"), so a's lead must pass both the clustered bootstrap and McNemar. With
    one seed there is no bootstrap and McNemar decides alone; without trials the bootstrap
    decides alone (``mcnemar`` is None then).

    For any other run-level figure: the mean over seeds of the per-seed difference, with the
    hull of the paired bootstrap and a paired t-interval; ``higher_is_better=False`` turns the
    verdict round for figures where less is better. With one seed (the interaction suite's
    protocol, whose trials each meet a fresh crowd) a figure of `TRIAL_FIGURES` is compared
    trial by trial instead: a paired t-interval over the trials where both planners have a
    value, taken as independent as McNemar takes them for a rate (``trial_pairs`` says how
    many; a, b and the difference are then over those trials). Other figures get no verdict
    with one seed.
    """
    a, b = _by_seed(runs_a, "a"), _by_seed(runs_b, "b")
    seeds = _check_pairing(a, b, vary)
    idx = _resamples(len(seeds)) if len(seeds) > 1 else None
    out: dict[str, Any] = {"metric": metric, "seeds": seeds, "mcnemar": None, "bootstrap": None}
    if metric in RATES:
        ka = np.array([_count(a[s]["metrics"], metric) for s in seeds], float)
        kb = np.array([_count(b[s]["metrics"], metric) for s in seeds], float)
        n = np.array([a[s]["metrics"]["trials"] for s in seeds], float)
        out.update(a=float(ka.sum() / n.sum()), b=float(kb.sum() / n.sum()), trials=int(n.sum()))
        out["difference"] = float((ka.sum() - kb.sum()) / n.sum())
        bounds = []
        if idx is not None:
            d = ka - kb
            out["bootstrap"] = _percentiles(d[idx].sum(axis=1) / n[idx].sum(axis=1), level)
            bounds.append(out["bootstrap"])
        if trials_a is not None and trials_b is not None:
            pairs = _trial_pairs(a, b, trials_a, trials_b, seeds, RATES[metric][1])
            out["mcnemar"] = mcnemar(pairs, level)
            bounds.append((out["mcnemar"]["lo"], out["mcnemar"]["hi"]))
        lo = min(x[0] for x in bounds) if bounds else None
        hi = max(x[1] for x in bounds) if bounds else None
    elif len(seeds) == 1 and (by_trial := _trial_figure(a, b, trials_a, trials_b, seeds, metric,
                                                        level)):  # fmt: skip
        out.update(by_trial)
        lo, hi = by_trial["lo"], by_trial["hi"]
    else:
        keep = [s for s in seeds if a[s]["metrics"].get(metric) is not None
                and b[s]["metrics"].get(metric) is not None]  # fmt: skip
        va = np.array([a[s]["metrics"][metric] for s in keep], float)
        vb = np.array([b[s]["metrics"][metric] for s in keep], float)
        if not keep:
            raise ValueError(f"paired_comparison: no seed has {metric!r} for both planners")
        d = va - vb
        out.update(a=float(va.mean()), b=float(vb.mean()), difference=float(d.mean()))
        out["seeds"] = keep
        mean, half = t_interval(d, level)
        lo = hi = None
        if half is not None:
            boot = _percentiles(d[_resamples(len(d))].mean(axis=1), level)
            out["bootstrap"] = boot
            lo, hi = min(boot[0], mean - half), max(boot[1], mean + half)
    out.update(lo=lo, hi=hi, verdict=_verdict(lo, hi, higher_is_better))
    return out


def _trial_figure(a, b, trials_a, trials_b, seeds, metric: str, level: float) -> dict | None:
    """One seed's `TRIAL_FIGURES` figure, a minus b trial by trial; None where the figure is
    not one of them, no trials are given or no trial has a value for both."""
    if metric not in TRIAL_FIGURES or trials_a is None or trials_b is None:
        return None
    key, total = TRIAL_FIGURES[metric]
    pairs = np.array([(ra[key], rb[key]) for _, ra, rb in _matched_trials(
        a, b, trials_a, trials_b, seeds) if ra.get(key) is not None and rb.get(key) is not None],
        float).reshape(-1, 2)  # fmt: skip
    if not len(pairs):
        return None
    scale = len(pairs) if total else 1  # a total over the trials: n times their mean
    mean, half = t_interval(pairs[:, 0] - pairs[:, 1], level)
    va, vb = (float(pairs[:, i].sum() if total else pairs[:, i].mean()) for i in (0, 1))
    got = {"a": va, "b": vb, "difference": scale * mean, "trial_pairs": len(pairs),
           "lo": None, "hi": None}  # fmt: skip
    if half is not None:
        got.update(lo=scale * (mean - half), hi=scale * (mean + half))
    return got


def paired_time_to_goal(
    runs_a: Sequence[Mapping[str, Any]],
    runs_b: Sequence[Mapping[str, Any]],
    trials_a: Mapping[str, Mapping[int, Mapping]],
    trials_b: Mapping[str, Mapping[int, Mapping]],
    level: float = LEVEL,
) -> dict[str, Any]:
    """Planner a's time to goal minus b's over the trials both complete (own success), paired
    by (seed, trial): the same leg of the route in the same seed's crowd, so planners level on
    success are still ranked by how fast they get there.

    The difference is the mean over those trial pairs; its interval the hull of a paired
    seed-clustered bootstrap (resample seeds, pool their pairs) and a t-interval over the
    pairs. Verdict for a: "faster" / "slower" when the whole interval is below / above 0,
    "level" otherwise, None with fewer than two pairs (or one seed and no spread).
    """
    a, b = _by_seed(runs_a, "a"), _by_seed(runs_b, "b")
    seeds = _check_pairing(a, b)
    _trial_pairs(a, b, trials_a, trials_b, seeds, "success")  # checks every record has one
    per_seed: dict[int, list[float]] = {s: [] for s in seeds}
    for seed, rec_a, rec_b in _matched_trials(a, b, trials_a, trials_b, seeds):
        if rec_a["success"] and rec_b["success"]:
            per_seed[seed].append(float(rec_a["time"]) - float(rec_b["time"]))
    d = np.array([x for s in seeds for x in per_seed[s]])
    out: dict[str, Any] = {"metric": "time_to_goal", "seeds": seeds, "pairs": len(d),
                           "difference": None, "lo": None, "hi": None, "verdict": None}  # fmt: skip
    if len(d) == 0:
        return out
    out["difference"] = float(d.mean())
    bounds = []
    mean, half = t_interval(d, level)
    if half is not None:
        bounds.append((mean - half, mean + half))
    if len(seeds) > 1:
        sums = np.array([sum(per_seed[s]) for s in seeds])
        counts = np.array([len(per_seed[s]) for s in seeds], float)
        idx = _resamples(len(seeds))
        n = counts[idx].sum(axis=1)
        boot = sums[idx].sum(axis=1)[n > 0] / n[n > 0]
        bounds.append(_percentiles(boot, level))
    if bounds:
        lo, hi = min(x[0] for x in bounds), max(x[1] for x in bounds)
        verdict = {"ahead": "faster", "behind": "slower", "level": "level"}
        out.update(lo=float(lo), hi=float(hi), verdict=verdict[_verdict(lo, hi, False)])
    return out
