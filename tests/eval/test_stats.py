"""Intervals and paired verdicts of crowdnav_bench.eval.stats on constructed runs."""

import json

import numpy as np
import pytest

from crowdnav_bench.eval import stats


def run(planner, seed, outcomes, world="lobby", **metrics):
    """A run record and its trial records: ``outcomes`` is one bool (own success) per trial."""
    run_id = f"{planner}/{world}/p35/global/s{seed}"
    trials = {
        i: {"type": "trial", "run_id": run_id, "trial": i, "success": bool(ok),
            "paper_success": bool(ok) and i % 4 != 0}
        for i, ok in enumerate(outcomes)
    }  # fmt: skip
    k = sum(map(bool, outcomes))
    paper = sum(t["paper_success"] for t in trials.values())
    record = {
        "run_id": run_id,
        "spec": {"planner": planner, "world": world, "peds": 35, "seed": seed, "goals": 20,
                 "global_plan": True, "changed_map": False, "sim_overrides": "{}"},
        "metrics": {"trials": len(outcomes), "successes": k, "success_rate": k / len(outcomes),
                    "paper_successes": paper, "paper_success_rate": paper / len(outcomes),
                    **metrics},
        "timing": {"compute_median_ms": 1.0 + seed},
    }  # fmt: skip
    return record, trials


def planner_runs(planner, successes_per_seed, n=20, **kw):
    runs, trials = [], {}
    for seed, k in enumerate(successes_per_seed):
        r, t = run(planner, seed, [i < k for i in range(n)], **kw)
        runs.append(r)
        trials[r["run_id"]] = t
    return runs, trials


@pytest.mark.parametrize(
    ("k", "lo", "hi"),
    [(0, 0.0, 0.16113), (10, 0.29930, 0.70070), (20, 0.83887, 1.0), (1, 0.00889, 0.23612)],
)
def test_wilson_known_values_for_20_trials(k, lo, hi):
    got = stats.wilson(k, 20)
    assert got == pytest.approx((lo, hi), abs=5e-5)
    assert (got[0] == 0.0) == (k == 0) and (got[1] == 1.0) == (k == 20)


def test_wilson_refuses_impossible_counts():
    with pytest.raises(ValueError, match="successes must be 0..20, got 21"):
        stats.wilson(21, 20)
    with pytest.raises(ValueError, match="trials must be > 0"):
        stats.wilson(0, 0)


def test_rate_interval_is_wilson_with_one_seed_and_never_narrower_than_it():
    one = stats.rate_interval([7], [20])
    assert (one["lo"], one["hi"]) == stats.wilson(7, 20) and one["bootstrap"] is None
    same = stats.rate_interval([10] * 5, [20] * 5)  # seeds agree: the bootstrap collapses
    assert same["bootstrap"] == (0.5, 0.5)
    assert (same["lo"], same["hi"]) == stats.wilson(50, 100)
    spread = stats.rate_interval([2, 18, 5, 15, 10], [20] * 5)  # seeds disagree: wider
    assert spread["rate"] == 0.5
    assert spread["lo"] < stats.wilson(50, 100)[0] and spread["hi"] > stats.wilson(50, 100)[1]
    assert (spread["lo"], spread["hi"]) == spread["bootstrap"]


def test_bootstrap_is_deterministic_and_depends_on_the_data():
    a = stats.cluster_bootstrap_rate([3, 9, 14, 6, 11], [20] * 5)
    assert a == stats.cluster_bootstrap_rate([3, 9, 14, 6, 11], [20] * 5)
    assert a != stats.cluster_bootstrap_rate([3, 9, 14, 6, 12], [20] * 5)
    assert a[0] < 43 / 100 < a[1]


def test_aggregate_pools_rates_and_keeps_the_summary_shape():
    runs, _ = planner_runs("x", [4, 8, 12], avg_time=None)
    runs[1]["metrics"]["avg_time"] = 12.5
    runs[2]["metrics"]["avg_time"] = 14.5
    got = stats.aggregate(runs)
    assert got["seeds"] == [0, 1, 2]
    rate = got["metrics"]["success_rate"]
    assert rate["mean"] == 24 / 60 and (rate["successes"], rate["trials"], rate["n"]) == (24, 60, 3)
    assert rate["lo"] < rate["mean"] < rate["hi"]
    assert rate["ci95"] == max(rate["mean"] - rate["lo"], rate["hi"] - rate["mean"])
    paper = got["metrics"]["paper_success_rate"]
    assert paper["successes"] == sum(r["metrics"]["paper_successes"] for r in runs)
    count = got["metrics"]["successes"]  # a count per run: mean over runs, t-interval
    assert count["mean"] == 8 and count["ci95"] == pytest.approx(4.303 * 4 / 3**0.5, rel=1e-3)
    time = got["metrics"]["avg_time"]  # a run without a value is left out
    assert (time["mean"], time["n"]) == (13.5, 2)
    assert got["timing"]["compute_median_ms"]["mean"] == 2.0
    json.dumps(got, allow_nan=False)  # goes into summary.json as it is
    assert stats.aggregate(runs) == got


def test_aggregate_of_one_run_has_no_interval_except_for_rates():
    got = stats.aggregate(planner_runs("x", [20])[0])
    assert got["metrics"]["successes"]["ci95"] is None
    assert (got["metrics"]["success_rate"]["lo"], got["metrics"]["success_rate"]["hi"]) == (
        stats.wilson(20, 20)
    )


def test_mcnemar_exact_values():
    pairs = [(True, False)] * 6 + [(True, True)] * 94
    got = stats.mcnemar(pairs)
    assert (got["a_only"], got["b_only"], got["p"]) == (6, 0, 0.03125)
    assert 0 < got["lo"] < 0.06 == got["hi"]
    five = stats.mcnemar([(True, False)] * 5 + [(False, False)] * 95)
    assert five["p"] == 0.0625 and five["lo"] < 0 < five["hi"]  # 5 of 5 is not enough at 95 %
    same = stats.mcnemar([(True, True), (False, False)] * 10)
    assert same["p"] == 1.0 and (same["lo"], same["hi"]) == (-stats.wilson(0, 20)[1], same["hi"])
    assert same["hi"] == stats.wilson(0, 20)[1]


def test_paired_verdicts_ahead_level_behind():
    strong, ts = planner_runs("a", [16, 15, 17, 14, 16])
    weak, tw = planner_runs("b", [8, 10, 6, 9, 7])
    ahead = stats.paired_comparison(strong, weak, ts, tw)
    assert ahead["verdict"] == "ahead" and ahead["difference"] == pytest.approx(0.38)
    assert 0 < ahead["lo"] < 0.38 < ahead["hi"] and ahead["mcnemar"]["p"] < 1e-6
    behind = stats.paired_comparison(weak, strong, tw, ts)
    assert behind["verdict"] == "behind"
    assert (behind["lo"], behind["hi"]) == pytest.approx((-ahead["hi"], -ahead["lo"]))
    close, tc = planner_runs("c", [9, 9, 6, 10, 7])  # 3 trials more than b over 100
    level = stats.paired_comparison(close, weak, tc, tw)
    assert level["verdict"] == "level" and level["lo"] < 0 < level["hi"]


def test_paired_verdict_needs_mcnemar_where_the_bootstrap_collapses():
    # Every seed one trial apart: the seed bootstrap is a point at +0.05, McNemar's 5 of 5 is not
    # significant, so the pair is level; without trial records the bootstrap alone says ahead.
    a, ta = planner_runs("a", [11] * 5)
    b, tb = planner_runs("b", [10] * 5)
    with_trials = stats.paired_comparison(a, b, ta, tb)
    assert with_trials["bootstrap"] == (0.05, 0.05) and with_trials["verdict"] == "level"
    assert stats.paired_comparison(a, b)["verdict"] == "ahead"


def test_paired_comparison_of_the_paper_rate_and_of_other_metrics():
    a, ta = planner_runs("a", [16, 15, 17, 14, 16])
    b, tb = planner_runs("b", [8, 10, 6, 9, 7])
    paper = stats.paired_comparison(a, b, ta, tb, metric="paper_success_rate")
    assert paper["a"] == sum(r["metrics"]["paper_successes"] for r in a) / 100
    for r, v in zip(a, [0.1, 0.2, 0.1, 0.3, 0.2], strict=True):
        r["metrics"]["pedestrian_contacts_per_trial"] = v
    for r, v in zip(b, [0.9, 1.1, 0.8, 1.0, 1.2], strict=True):
        r["metrics"]["pedestrian_contacts_per_trial"] = v
    contacts = stats.paired_comparison(
        a, b, metric="pedestrian_contacts_per_trial", higher_is_better=False
    )
    assert contacts["difference"] == pytest.approx(-0.82) and contacts["verdict"] == "ahead"
    one = stats.paired_comparison(a[:1], b[:1], metric="pedestrian_contacts_per_trial")
    assert one["verdict"] is None  # one seed: no interval for a run-level figure


def test_one_seed_compares_a_trial_figure_trial_by_trial():
    (a,), ta = planner_runs("a", [20], n=8)
    (b,), tb = planner_runs("b", [20], n=8)
    spl_a, spl_b = (
        [1.0, 0.9, 1.0, 0.95, 1.0, 0.9, 1.0, 0.98],
        [0.7, 0.6, 0.8, 0.7, 0.75, 0.6, 0.8, 0.7],
    )
    zone_a, zone_b = [0.0, 0.5, 0.0, 1.0, 0.0, 0.5, 0.0, 0.5], [0.0] * 8
    for trials, spl, zone in ((ta[a["run_id"]], spl_a, zone_a), (tb[b["run_id"]], spl_b, zone_b)):
        for i, record in trials.items():
            record.update(spl=spl[i], intimate_zone_time=zone[i], min_time_to_collision=None)
    a["metrics"].update(spl=float(np.mean(spl_a)), intimate_zone_time=sum(zone_a))
    b["metrics"].update(spl=float(np.mean(spl_b)), intimate_zone_time=0.0)
    got = stats.paired_comparison([a], [b], ta, tb, metric="spl")
    d = np.subtract(spl_a, spl_b)
    half = 2.3646 * d.std(ddof=1) / np.sqrt(8)  # t(0.975, 7 degrees of freedom)
    assert got["trial_pairs"] == 8 and got["verdict"] == "ahead"
    assert got["difference"] == pytest.approx(d.mean())
    assert (got["lo"], got["hi"]) == pytest.approx((d.mean() - half, d.mean() + half), rel=1e-4)
    # a total over the trials (seconds in the intimate zone) scales with the trial count
    zone = stats.paired_comparison([a], [b], ta, tb, metric="intimate_zone_time",
                                   higher_is_better=False)  # fmt: skip
    assert (zone["a"], zone["b"], zone["difference"]) == pytest.approx((2.5, 0.0, 2.5))
    assert zone["verdict"] == "behind" and zone["lo"] > 0
    # no trial has a value for both: no trial pairing, no verdict
    a["metrics"]["mean_min_time_to_collision"] = b["metrics"]["mean_min_time_to_collision"] = 1.0
    ttc = stats.paired_comparison([a], [b], ta, tb, metric="mean_min_time_to_collision")
    assert ttc["verdict"] is None and "trial_pairs" not in ttc


def test_paired_comparison_refuses_what_is_not_a_pair():
    a, ta = planner_runs("a", [10, 11, 12])
    b, tb = planner_runs("b", [10, 11])
    with pytest.raises(ValueError, match=r"seed sets differ: a has \[0, 1, 2\], b has \[0, 1\]"):
        stats.paired_comparison(a, b, ta, tb)
    c, tc = planner_runs("c", [10, 11, 12], world="square")
    with pytest.raises(ValueError, match="seed 0: spec field world differs: 'lobby' vs 'square'"):
        stats.paired_comparison(a, c, ta, tc)
    d, td = planner_runs("d", [10, 11, 12], n=19)
    with pytest.raises(ValueError, match="seed 0: 20 vs 19 trials"):
        stats.paired_comparison(a, d, ta, td)
    b3, tb3 = planner_runs("b", [10, 11, 12])
    with pytest.raises(ValueError, match="trials_b lacks trials of b/lobby/p35/global/s2"):
        stats.paired_comparison(a, b3, ta, {k: v for k, v in tb3.items() if "s2" not in k})
    del next(iter(tb3.values()))[3]["success"]
    with pytest.raises(ValueError, match="trial 3 of b/lobby/p35/global/s0 .* boolean 'success'"):
        stats.paired_comparison(a, b3, ta, tb3)


def test_bootstrap_resamples_are_fixed():
    first = stats._resamples(5)
    assert first.shape == (stats.BOOTSTRAP_RESAMPLES, 5)
    assert np.array_equal(first, stats._resamples(5))


def timed(planner, times_per_seed, fail=()):
    """Runs whose trial i of seed s takes times_per_seed[s][i] s; (seed, trial) in ``fail``
    fails (own success False)."""
    runs, trials = [], {}
    for seed, times in enumerate(times_per_seed):
        r, t = run(planner, seed, [(seed, i) not in fail for i in range(len(times))])
        for i, tm in enumerate(times):
            t[i]["time"] = tm
        runs.append(r)
        trials[r["run_id"]] = t
    return runs, trials


def test_paired_time_to_goal_counts_only_trials_both_complete():
    fast, tf = timed("a", [[10.0, 12.0, 11.0, 30.0], [9.0, 10.0, 12.0, 11.0]], fail={(0, 3)})
    slow, ts = timed("b", [[13.0, 15.0, 13.0, 14.0], [12.0, 14.0, 14.0, 15.0]], fail={(1, 0)})
    got = stats.paired_time_to_goal(fast, slow, tf, ts)
    # pairs: seed 0 trials 0-2 (-3, -3, -2), seed 1 trials 1-3 (-4, -2, -4): mean -3
    assert got["pairs"] == 6 and got["difference"] == pytest.approx(-3.0)
    assert got["verdict"] == "faster" and got["hi"] < 0
    back = stats.paired_time_to_goal(slow, fast, ts, tf)
    assert back["verdict"] == "slower" and back["difference"] == pytest.approx(3.0)
    same = stats.paired_time_to_goal(fast, fast, tf, tf)
    assert same["difference"] == 0.0 and same["verdict"] == "level"


def test_paired_time_to_goal_without_common_successes_has_no_verdict():
    a, ta = timed("a", [[10.0, 11.0]], fail={(0, 0)})
    b, tb = timed("b", [[10.0, 11.0]], fail={(0, 1)})
    got = stats.paired_time_to_goal(a, b, ta, tb)
    assert got["pairs"] == 0 and got["difference"] is None and got["verdict"] is None


def test_runs_of_different_env_versions_are_no_pair():
    a, ta = planner_runs("a", [10, 11])
    b, tb = planner_runs("b", [10, 11])
    for r in b:
        r["spec"]["env_version"] = 0  # a's specs carry none: stored before versions, so v1
    with pytest.raises(ValueError, match="spec field env_version differs: 1 vs 0"):
        stats.paired_comparison(a, b, ta, tb)
    for r in b:
        r["spec"]["env_version"] = 1
    assert stats.paired_comparison(a, b, ta, tb)["verdict"] == "level"


def test_runs_of_different_latencies_pair_only_when_the_latency_is_what_is_compared():
    a, ta = planner_runs("a", [10, 11])
    b, tb = planner_runs("b", [14, 15])
    for r in b:
        r["spec"]["latency"] = "fixed:0.3"  # a's specs carry none: lock-step
    with pytest.raises(ValueError, match="spec field latency differs: 'none' vs 'fixed:0.3'"):
        stats.paired_comparison(a, b, ta, tb)
    got = stats.paired_comparison(b, a, tb, ta, vary=("latency",))
    assert got["difference"] == pytest.approx(8 / 40)
    for r in a:
        r["spec"]["latency"] = "none"  # written out or left out: the same lock-step run
    with pytest.raises(ValueError, match="latency differs"):
        stats.paired_comparison(a, b, ta, tb)
    for r in b:
        r["spec"]["latency"] = "none"
    assert stats.paired_comparison(a, b, ta, tb)["difference"] == pytest.approx(-8 / 40)
