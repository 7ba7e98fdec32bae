"""Run records say what made them: versions and git state, the env version, weight files."""

import pytest

from crowdnav_bench.artifacts import checksum_path, weight_record
from crowdnav_bench.envs.registration import gym_id
from crowdnav_bench.eval.results import versions, weights_differ


def run(run_id, weights=None):
    planner = {"name": "x", "settings": {}}
    if weights is not None:
        planner["weights"] = weights
    return {"run_id": run_id, "config": {"planner": planner}}


def test_weights_that_differ_within_a_cell_are_named():
    same = [run("a/s0", {"w.pt": "01"}), run("a/s1", {"w.pt": "01"})]
    assert weights_differ(same) is None
    assert weights_differ([*same, run("a/s2")]) is None  # recorded before weights were
    problem = weights_differ([*same, run("a/s3", {"w.pt": "02"})])
    assert problem and "a/s0: {'w.pt': '01'}" in problem and "a/s3: {'w.pt': '02'}" in problem


def test_shipped_weights_are_recorded_by_their_checkout_path_and_checksum():
    from crowdnav_bench.baselines.drl_vo.weights import DEFAULT_WEIGHTS

    recorded = checksum_path(DEFAULT_WEIGHTS).read_text().split()[0]
    assert weight_record(DEFAULT_WEIGHTS) == {"baselines/drl_vo/weights/drl_vo.pt": recorded}


def test_versions_carry_the_git_state_and_gym_ids_their_version():
    found = versions()
    assert "crowdnav-bench" in found and "git_describe" in found
    if found["git_describe"] is not None:  # a checkout (a plain install has no git state)
        assert found["git_describe"].startswith(found["git_commit"][:7])
    assert gym_id("lobby", 0) == "CrowdNav-Lobby-v0" and gym_id("hospital", 1).endswith("-v1")
    assert gym_id("worlds/mine.yaml", 0) is None


@pytest.mark.parametrize("planner", ["drl_vo", "crowdsurfer"])
def test_learned_planners_expose_the_files_they_loaded(planner):
    from crowdnav_bench.planning import make_planner

    made = make_planner(planner)
    ((path, sha),) = made.weight_files.items()
    assert path.endswith(".pt") and len(sha) == 64
