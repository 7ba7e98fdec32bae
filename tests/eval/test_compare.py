"""`python -m crowdnav_bench.eval.compare`: two real (tiny) result folders, paired by seed."""

import pytest

from crowdnav_bench.eval import compare
from crowdnav_bench.eval.cli import main as evaluate

FAST = ["--goals", "2", "--peds", "2", "--time-limit", "20", "--no-progress"]


@pytest.fixture(scope="module")
def folders(crowd_world, tmp_path_factory):
    root = tmp_path_factory.mktemp("compare")
    for planner, seeds in (("dwa", "2"), ("pure_pursuit", "2"), ("social_force", "1")):
        argv = ["--world", crowd_world, *FAST, "--seeds", seeds, "--planner", planner]
        assert evaluate([*argv, "--out", str(root / planner)]) == 0
    return root


def test_paired_report_of_two_folders(folders, capsys):
    capsys.readouterr()
    assert compare.main([str(folders / "dwa"), str(folders / "pure_pursuit")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[2].startswith("A minus B")
    cell = [x for x in lines if "(2 seeds)" in x]
    assert len(cell) == 1 and "crowd_room" in cell[0] and "/2/global" in cell[0], lines
    assert "own " in cell[0] and cell[0].rstrip().endswith(("ahead", "level", "behind"))


def test_refuses_folders_on_other_seeds(folders, capsys):
    assert compare.main([str(folders / "dwa"), str(folders / "social_force")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "seed sets differ: a has [0, 1], b has [0]" in err, err


def test_refuses_a_folder_without_results(folders, tmp_path, capsys):
    assert compare.main([str(folders / "dwa"), str(tmp_path)]) == 2
    assert "has no results" in capsys.readouterr().err
